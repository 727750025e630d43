#pragma once
// Output that appears whole or not at all: written under a temporary name
// beside the target, renamed into place on commit, removed otherwise.

#include <filesystem>
#include <string>
#include <system_error>
#include <unistd.h>

namespace swarmex {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path)
      : path_(std::move(path)), temp_(path_ + ".partial-" + std::to_string(::getpid())) {}
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (!committed_) {
      std::error_code ec;
      std::filesystem::remove(temp_, ec);
    }
  }
  /// Where to write.
  [[nodiscard]] const std::string& temp_path() const { return temp_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  /// Moves the finished file into place.
  void commit() {
    std::filesystem::rename(temp_, path_);
    committed_ = true;
  }

 private:
  std::string path_;
  std::string temp_;
  bool committed_ = false;
};

}  // namespace swarmex
