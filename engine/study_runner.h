#pragma once
// Runs a study: every trial of every configuration (or one shard's slice),
// in parallel, streamed to one HDF5 writer and the journal, resumable.

#include <string>

#include "engine/study.h"

namespace swarmex {

struct StudyRunOptions {
  int threads = 0;      ///< 0: all cores
  bool resume = false;  ///< finish an interrupted study instead of refusing
  Shard shard;
  bool quiet = false;   ///< no progress bar
  std::string command;  ///< for the provenance
};

struct StudyRunReport {
  int trials_run = 0;        ///< trials this call ran
  int trials_done = 0;       ///< done in the file now (this shard)
  int trials_planned = 0;    ///< this shard's trials
  double wall_seconds = 0.0;
};

/// Throws InputError for a bad study, a map that cannot be loaded, or an
/// output that is in the way (an interrupted study without --resume).
StudyRunReport run_study(const Study& study, const std::string& out_path,
                         const StudyRunOptions& options);

}  // namespace swarmex
