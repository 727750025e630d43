// swarmex: swarm-robot exploration studies from the command line.

#include <hdf5.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>

#include "engine/cli/commands.h"
#include "engine/error.h"

namespace swarmex::cli {
namespace {
std::string g_command_line;
}

const std::string& command_line() { return g_command_line; }

void set_command_line(int argc, char** argv) {
  g_command_line = "swarmex";
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    const bool plain = !arg.empty() && arg.find_first_of(" \t\n'\"\\$`*?[]{}()<>|&;") == std::string::npos;
    std::string quoted = "'";
    for (char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    g_command_line += " " + (plain ? arg : quoted + "'");
  }
}

}  // namespace swarmex::cli

int main(int argc, char** argv) {
  using namespace swarmex::cli;
  set_command_line(argc, argv);
  // swarmex reports HDF5 failures itself; the library's own stack dumps only confuse
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  CLI::App app{"swarmex: seeded, reproducible swarm-robot exploration studies"};
  app.require_subcommand(1);
  std::map<std::string, Action> actions;
  actions["run"] = add_run_command(app);
  actions["info"] = add_info_command(app);
  actions["map"] = add_map_command(app);
  actions["study"] = add_study_command(app);
  actions["merge"] = add_merge_command(app);
  actions["replay"] = add_replay_command(app);
  actions["report"] = add_report_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  try {
    for (auto& [name, action] : actions) {
      if (app.got_subcommand(name)) return action();
    }
  } catch (const swarmex::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << std::endl;
    // after a failed write the HDF5 library's own shutdown can crash: leave
    // without it (the journal and everything else is already written)
    std::fflush(nullptr);
    std::_Exit(kExitInternal);
  }
  return kExitInternal;
}
