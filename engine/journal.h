#pragma once
// The study journal: an append-only file beside STUDY.h5 that records the
// plan and every finished trial, each record checksummed. A process killed
// at any moment (kill -9 included) loses at most the record it was writing;
// `--resume` and `swarmex info` read what the journal holds.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/study_plan.h"

namespace swarmex {

[[nodiscard]] inline std::string journal_path(const std::string& study_path) {
  return study_path + ".journal";
}

class Journal {
 public:
  /// Starts a new journal holding `plan` (replacing any file there).
  static Journal create(const std::string& path, const StudyPlan& plan);
  /// Reopens a journal to append after its first `valid_bytes` (a torn last
  /// record beyond them is cut off).
  static Journal reopen(const std::string& path, std::uint64_t valid_bytes);

  Journal(Journal&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  ~Journal();

  /// Appends one record (written through to the operating system at once).
  void append(const TrialRecord& record);
  /// Forces what was appended to the disk.
  void sync();

 private:
  explicit Journal(int fd) : fd_(fd) {}
  int fd_ = -1;
};

struct JournalContents {
  StudyPlan plan;
  std::vector<TrialRecord> records;  ///< in the order they finished
  std::uint64_t valid_bytes = 0;     ///< end of the last whole record
};

/// Reads a journal; nullopt when there is none. Throws std::runtime_error when
/// the file is not a journal or its plan is damaged.
[[nodiscard]] std::optional<JournalContents> read_journal(const std::string& path);

}  // namespace swarmex
