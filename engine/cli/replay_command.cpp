// swarmex replay: re-run one trial of a study from its stored scenario and
// map, with the full trace, and prove it reproduced: the digests must match.

#include <spdlog/fmt/fmt.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "engine/cli/commands.h"
#include "engine/cli/trial_output.h"
#include "engine/error.h"
#include "engine/hdf5_io.h"
#include "engine/journal.h"
#include "engine/parallel.h"
#include "engine/study_file.h"

namespace swarmex::cli {

Action add_replay_command(CLI::App& app) {
  struct Options {
    std::string study, config, out, png;
    int trial = -1;
    int threads = 0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("replay", "re-run one trial of a study and verify its digest");
  cmd->add_option("study", o->study, "study results (HDF5)")->required();
  cmd->add_option("--config", o->config, "configuration id or label")->required();
  cmd->add_option("--trial", o->trial, "trial index (from 0)")->required()->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", o->out, "write the trial, with its full trace, to this HDF5 file");
  cmd->add_option("--png", o->png, "write an image of the trial");
  cmd->add_option("--threads", o->threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  return [o] {
    check_output(o->out, "--out");
    check_output(o->png, "--png");
    // a study still running (or interrupted) has its plan and finished
    // trials in the journal; the finished file has everything
    const bool running = std::filesystem::exists(journal_path(o->study));
    if (!running && !std::filesystem::exists(o->study)) throw InputError(o->study, 0, "", "no such file");
    StudyData data;
    try {
      if (running) {
        JournalContents j = *read_journal(journal_path(o->study));
        data.plan = std::move(j.plan);
        data.records = std::move(j.records);
      } else {
        data = read_study_file(o->study);
      }
    } catch (const std::exception& e) {
      throw InputError(running ? journal_path(o->study) : o->study, 0, "", e.what());
    }
    const StudyPlan& plan = data.plan;
    const PlannedConfig* config = nullptr;
    for (const PlannedConfig& c : plan.configs) {
      if (c.label == o->config || std::to_string(c.id) == o->config) config = &c;
    }
    if (config == nullptr) {
      throw InputError("--config " + o->config, 0, "",
                       fmt::format("no such configuration: give an id 0..{} or a label such as '{}'",
                                   plan.configs.size() - 1, plan.configs.front().label));
    }
    if (o->trial >= plan.trials) {
      throw InputError("--trial " + std::to_string(o->trial), 0, "",
                       fmt::format("the study has {} trials per configuration", plan.trials));
    }
    const TrialRecord* stored = nullptr;
    for (const TrialRecord& r : data.records) {
      if (r.config == config->id && r.trial == o->trial) stored = &r;
    }
    if (stored == nullptr) {
      throw InputError(o->study, 0, "", fmt::format("trial {} of '{}' has not finished in this file",
                                                    o->trial, config->label));
    }
    Spec spec = parse_scenario(config->scenario, o->study + " " + config->label);
    spec.base_dir = config->base_dir;
    // the stored map when the file is whole; while the study runs, the same
    // map made again from the stored scenario
    const World world = running ? prepare_world(spec)
                                : prepare_world(spec, read_study_map(o->study, config->id), config->map_label);
    TrialOptions options;
    options.trace = true;
    const int threads = thread_count(o->threads);
    const auto start = std::chrono::steady_clock::now();
    const TrialResult result = with_threads(threads, [&] { return run_trial(world, stored->seed, options); });
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (result.summary.digest != stored->summary.digest) {
      std::cerr << "error: digest mismatch for '" << config->label << "' trial " << o->trial
                << ": the study has " << digest_hex(stored->summary.digest) << ", the replay gave "
                << digest_hex(result.summary.digest) << " (engine " << SWARMEX_VERSION
                << ", study made by " << plan.engine_version << ")\n";
      return kExitInternal;
    }
    write_trial_outputs(world, stored->seed, result, o->out, o->png, wall, threads, command_line());
    print_summary_line(world, stored->seed, result, wall);
    fmt::print("replayed '{}' trial {}: digest {} matches the study\n", config->label, o->trial,
               digest_hex(result.summary.digest));
    return kExitOk;
  };
}

}  // namespace swarmex::cli
