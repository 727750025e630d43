#pragma once
// What a study run is (its plan) and what each finished trial leaves (its
// record): the common currency of the runner, the journal and the HDF5 file.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/stats.h"
#include "engine/study.h"
#include "engine/trial.h"

namespace swarmex {

struct PlannedConfig {
  int id = 0;
  std::string label;
  std::string scenario;   ///< resolved scenario TOML
  std::string map_label;  ///< built-in name or PNG stem
  /// The absolute directory a relative map path was resolved against when
  /// the study was planned: this machine's, so not part of the study's
  /// identity (shards planned elsewhere are the same study). Replaying a
  /// trial of a study still running remakes its map from there.
  std::string base_dir;
  int seconds = 0;        ///< samples of the 1 s coverage grid (time limit + 1)
  std::vector<std::pair<std::string, std::string>> settings;  ///< axis key -> TOML value
};

struct StudyPlan {
  std::string study_text;
  std::string engine_version;
  std::uint64_t study_seed = 0;
  int trials = 0;  ///< per configuration
  Shard shard;
  std::vector<std::string> axis_names;
  std::vector<PlannedConfig> configs;

  /// The width of a label column: the longest label, at least `least`.
  [[nodiscard]] std::size_t label_width(std::size_t least) const {
    for (const PlannedConfig& c : configs) least = std::max(least, c.label.size());
    return least;
  }
  /// Trials of configuration c that this shard runs.
  [[nodiscard]] int planned_in_shard(int c) const {
    int n = 0;
    for (int t = 0; t < trials; ++t) n += shard.owns(c, t, trials);
    return n;
  }
  /// Whether two plans describe the same study (shards aside).
  [[nodiscard]] bool same_study(const StudyPlan& o) const;
};

[[nodiscard]] StudyPlan make_plan(const Study& study, const Shard& shard);

/// One finished trial, as stored.
struct TrialRecord {
  std::int32_t config = 0;
  std::int32_t trial = 0;
  std::uint64_t seed = 0;
  TrialSummary summary;          ///< digest included
  std::vector<double> coverage;  ///< (plan seconds) coverage at t = 0, 1, 2, ... s
  double wall_seconds = 0.0;     ///< provenance only
};

/// Summary statistics of a configuration's finished trials.
struct ConfigStats {
  stats::MeanCI final_coverage;
  stats::MeanCI t90_s;  ///< over the trials that reached 90%
  stats::MeanCI rate40;
};
[[nodiscard]] ConfigStats config_stats(const std::vector<const TrialRecord*>& records);

/// The record of a finished trial: coverage resampled on the 1 s grid, held
/// at its final value after the trial stopped.
[[nodiscard]] TrialRecord make_record(int config, int trial, std::uint64_t seed,
                                      const TrialResult& result, int seconds);

}  // namespace swarmex
