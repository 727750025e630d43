#pragma once
// Study result files (docs/hdf5-schema.md): one group a configuration, one
// row a trial, at fixed positions, so the file's datasets do not depend on
// the order trials finished in, the thread count or the sharding.

#include <memory>
#include <string>
#include <vector>

#include "engine/grid.h"
#include "engine/hdf5_io.h"
#include "engine/study_plan.h"

namespace swarmex {

class StudyFileWriter {
 public:
  /// Creates the file with every dataset sized for the whole plan; rows not
  /// yet written read as not done (NaN, 0). maps[c] is configuration c's
  /// ground truth (configurations with equal maps share one dataset); with
  /// no maps the file is a snapshot for analysis, not for replays.
  StudyFileWriter(const std::string& path, const StudyPlan& plan,
                  const std::vector<const OccupancyGrid*>& maps, const Provenance& provenance);
  ~StudyFileWriter();
  StudyFileWriter(const StudyFileWriter&) = delete;
  StudyFileWriter& operator=(const StudyFileWriter&) = delete;

  void write(const TrialRecord& record);
  /// Pushes everything written so far to the file.
  void flush();
  /// Writes the provenance (the whole run's wall time, each trial's) and
  /// closes the file.
  void close(double wall_seconds);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Everything a study file holds (maps aside).
struct StudyData {
  StudyPlan plan;
  std::vector<TrialRecord> records;  ///< the done trials, by configuration, then trial
  std::string host, created, command;
};

/// Reads a study file; throws std::runtime_error if it is not one.
[[nodiscard]] StudyData read_study_file(const std::string& path);

/// The stored ground truth of one configuration.
[[nodiscard]] OccupancyGrid read_study_map(const std::string& path, int config);

}  // namespace swarmex
