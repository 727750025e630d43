#pragma once
// Paths the tests read: the source tree and the shared Stage maps beside it.

#include <filesystem>
#include <string>

namespace swarmex::test {

inline std::string source_dir() { return SWARMEX_SOURCE_DIR; }
inline std::string swarmex_bin() { return SWARMEX_BIN; }

/// ../shared/maps/stage beside the checkout, or "" where it is absent.
inline std::string stage_maps_dir() {
  const std::filesystem::path p = std::filesystem::path(source_dir()) / ".." / "shared" / "maps" / "stage";
  return std::filesystem::is_directory(p) ? p.lexically_normal().string() : std::string();
}

/// A fresh empty directory under the system temp dir.
inline std::string temp_dir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("swarmex-test-" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace swarmex::test
