#pragma once
// What `swarmex run` and `swarmex replay` both do with a finished trial.

#include <string>

#include "engine/trial.h"
#include "engine/world.h"

namespace swarmex::cli {

/// Writes the trial file and/or image (each atomically) where asked.
void write_trial_outputs(const World& world, std::uint64_t seed, const TrialResult& result,
                         const std::string& out, const std::string& png, double wall_seconds,
                         int threads, const std::string& command);

/// The one-line summary: coverage, t90, rate40, stop reason, digest, wall
/// time and real-time factor.
void print_summary_line(const World& world, std::uint64_t seed, const TrialResult& result,
                        double wall_seconds);

/// Refuses (InputError) an output path whose directory does not exist.
void check_output(const std::string& path, const std::string& option);

}  // namespace swarmex::cli
