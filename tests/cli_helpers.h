#pragma once
// Running the swarmex binary from tests.

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "test_paths.h"

namespace swarmex::test {

struct Outcome {
  int code;
  std::string output;  ///< stdout and stderr together
};

inline Outcome swarmex_cli(const std::string& args) {
  const std::string cmd = swarmex_bin() + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

/// Whether two HDF5 files hold the same datasets and attributes outside /provenance.
inline bool same_outside_provenance(const std::string& a, const std::string& b) {
  const std::string cmd = "h5diff --exclude-path /provenance " + a + " " + b + " > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace swarmex::test
