// swarmex report: statistics and figures for a study, by the Python tool in
// tools/ (Debian's /usr/bin/python3 with numpy, h5py, matplotlib, scipy).

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <spdlog/fmt/fmt.h>

#include <cstdlib>
#include <filesystem>

#include "engine/cli/commands.h"
#include "engine/error.h"
#include "engine/journal.h"
#include "engine/study_file.h"

extern char** environ;

namespace swarmex::cli {
namespace {

constexpr const char* kPython = "/usr/bin/python3";

std::string tools_dir() {
  if (const char* env = std::getenv("SWARMEX_TOOLS")) return env;
  return SWARMEX_TOOLS_DIR;
}

int run_python(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    throw std::runtime_error(std::string("cannot start ") + kPython + ": run `make deps`");
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : kExitInternal;
}

}  // namespace

Action add_report_command(CLI::App& app) {
  struct Options {
    std::string study, out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("report", "figures and statistical tests for a study");
  cmd->add_option("study", o->study, "study results (HDF5), finished or not")->required();
  cmd->add_option("--out", o->out, "directory for report.md, report.html and the figures")->required();
  return [o] {
    namespace fs = std::filesystem;
    const std::string journal = journal_path(o->study);
    if (!fs::exists(o->study) && !fs::exists(journal)) throw InputError(o->study, 0, "", "no such file");
    if (!fs::exists(kPython)) throw InputError(kPython, 0, "", "not found: run `make deps` to install Debian's python3 packages");
    fs::create_directories(o->out);
    std::string input = o->study;
    std::string snapshot;
    // a study still running (or interrupted): report on its journal's trials
    if (fs::exists(journal)) {
      std::optional<JournalContents> j;
      try {
        j = read_journal(journal);
      } catch (const std::exception& e) {
        throw InputError(journal, 0, "", e.what());
      }
      snapshot = (fs::path(o->out) / ".snapshot.h5").string();
      StudyFileWriter w(snapshot, j->plan, {}, make_provenance(0.0, 1, "swarmex report snapshot"));
      for (const TrialRecord& r : j->records) w.write(r);
      w.close(0.0);
      input = snapshot;
      fmt::print("{}: the study is running or was interrupted; reporting the {} trials in its journal\n",
                 o->study, j->records.size());
    }
    const int rc = run_python({kPython, (fs::path(tools_dir()) / "swarmex_report.py").string(), input,
                               "--out", o->out, "--source", o->study});
    if (!snapshot.empty()) fs::remove(snapshot);
    return rc;
  };
}

}  // namespace swarmex::cli
