#pragma once
// Trial result files (docs/hdf5-schema.md).

#include <cstdint>
#include <string>

#include "engine/trial.h"
#include "engine/world.h"

namespace swarmex {

/// What legitimately differs between two runs of the same trial.
struct Provenance {
  double wall_seconds = 0.0;
  int threads = 1;
  std::string host;
  std::string created;  ///< ISO 8601 UTC
  std::string command;
};

[[nodiscard]] Provenance make_provenance(double wall_seconds, int threads,
                                         const std::string& command);

/// "0x" and 16 hex digits.
[[nodiscard]] std::string digest_hex(std::uint64_t digest);

/// Writes a trial file at `path` (the caller makes it atomic).
void write_trial_file(const std::string& path, const World& world, std::uint64_t seed,
                      const TrialResult& result, const Provenance& provenance);

/// What `swarmex info` reports about a trial file.
struct TrialInfo {
  std::uint64_t seed = 0;
  std::string digest;
  std::string map;
  std::int64_t robots = 0;
  std::string controller;
  std::string sharing;
  TrialSummary summary;
  std::string stop_reason;
  double wall_seconds = 0.0;
  double real_time_factor = 0.0;
  std::string engine_version;
};

/// Reads a trial file; throws std::runtime_error if it is not one.
[[nodiscard]] TrialInfo read_trial_info(const std::string& path);

/// The file's "format" attribute ("swarmex-trial", ...), or "" if none.
[[nodiscard]] std::string file_format(const std::string& path);

}  // namespace swarmex
