// swarmex: swarm-robot exploration studies from the command line.

#include <iostream>
#include <map>

#include "engine/cli/commands.h"
#include "engine/error.h"

int main(int argc, char** argv) {
  using namespace swarmex::cli;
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
    std::cerr << "internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitInternal;
}
