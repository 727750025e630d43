#pragma once
// Monte Carlo studies: a base scenario, axes to sweep, a trial count and a
// study seed. The cartesian product of the axes gives the configurations.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/scenario.h"

namespace swarmex {

/// One configuration: a point of the axes' product.
struct StudyConfig {
  int id = 0;                ///< position in product order, from 0
  std::string label;         ///< e.g. "caves/10/vf-frontier/range-3m"
  Spec spec;                 ///< the resolved scenario
  /// (key, value as TOML) of every axis setting that made this configuration
  std::vector<std::pair<std::string, std::string>> settings;
};

struct Study {
  std::string path;           ///< the study file ("" for text)
  std::string text;           ///< the study file's text, stored with the results
  std::uint64_t seed = 0;     ///< study seed
  int trials = 0;             ///< trials per configuration
  std::vector<std::string> axis_names;  ///< in file order
  std::vector<StudyConfig> configs;
};

/// Loads and expands a study file; trials_override > 0 replaces `trials`.
/// Bad files raise InputError naming file, line and key.
[[nodiscard]] Study load_study(const std::string& path, int trials_override = 0);
[[nodiscard]] Study parse_study(const std::string& text, const std::string& name,
                                const std::string& base_dir, int trials_override = 0);

/// The documented trial-seed hash: word 0 of Philox4x64-10 with key
/// (study seed, 0x73776d7873747564) and counter (config id, trial index, 0, 0).
[[nodiscard]] std::uint64_t trial_seed(std::uint64_t study_seed, int config_id, int trial);

/// The canonical label of a scenario: map/robots/controller/sharing, then
/// key=value for each other setting an axis made (in axis order).
[[nodiscard]] std::string config_label(const Spec& spec,
                                       const std::vector<std::pair<std::string, std::string>>& extra);

/// A slice of a study for one job of an array: shard `index` of `count`
/// takes the trials whose global index (config id x trials + trial) is
/// congruent to `index` modulo `count`.
struct Shard {
  int index = 0;
  int count = 1;
  [[nodiscard]] bool owns(int config_id, int trial, int trials_per_config) const {
    return (static_cast<std::int64_t>(config_id) * trials_per_config + trial) % count == index;
  }
  [[nodiscard]] std::string text() const {
    return std::to_string(index) + "/" + std::to_string(count);
  }
};
/// Parses "i/N" (0 <= i < N); raises InputError otherwise.
[[nodiscard]] Shard parse_shard(const std::string& text);

}  // namespace swarmex
