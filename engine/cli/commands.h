#pragma once
// The sub-commands of the swarmex command line. Each registers its options
// on the app and returns the action to run when it is chosen.

#include <CLI/CLI.hpp>
#include <functional>

namespace swarmex::cli {

/// Exit codes: 0 success, 1 internal error, 2 bad input.
constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;

using Action = std::function<int()>;

/// The command line this process was started with, as a shell would take it
/// (for the provenance of the files it writes).
[[nodiscard]] const std::string& command_line();
void set_command_line(int argc, char** argv);

Action add_run_command(CLI::App& app);
Action add_info_command(CLI::App& app);
Action add_map_command(CLI::App& app);
Action add_study_command(CLI::App& app);
Action add_merge_command(CLI::App& app);
Action add_replay_command(CLI::App& app);
Action add_report_command(CLI::App& app);

}  // namespace swarmex::cli
