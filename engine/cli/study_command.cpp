// swarmex study: run a Monte Carlo study; swarmex merge: join its shards.

#include <spdlog/fmt/fmt.h>

#include <filesystem>
#include <set>

#include "engine/atomic_file.h"
#include "engine/cli/commands.h"
#include "engine/error.h"
#include "engine/study_file.h"
#include "engine/study_runner.h"

namespace swarmex::cli {
namespace {

void check_output_dir(const std::string& path) {
  if (path.empty()) throw InputError("--out", 0, "", "needs a file name");
  if (std::filesystem::is_directory(path)) {
    throw InputError("--out " + path, 0, "", "is a directory: give a file name");
  }
  const auto dir = std::filesystem::absolute(path).parent_path();
  if (!std::filesystem::is_directory(dir)) {
    throw InputError("--out " + path, 0, "", "directory " + dir.string() + " does not exist");
  }
}

}  // namespace

Action add_study_command(CLI::App& app) {
  struct Options {
    std::string file, out, shard = "0/1";
    int trials = 0, threads = 0;
    bool resume = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("study", "run a Monte Carlo study (every configuration x trials)");
  cmd->add_option("study", o->file, "study TOML")->required();
  cmd->add_option("--out", o->out, "study results (HDF5); a journal beside it keeps every finished trial")->required();
  cmd->add_option("--trials", o->trials, "trials per configuration (overrides the file)")->check(CLI::Range(1, 10000000));
  cmd->add_option("--threads", o->threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  cmd->add_flag("--resume", o->resume, "finish an interrupted study: run only the missing trials");
  cmd->add_option("--shard", o->shard, "run only slice i of N (cluster job arrays), e.g. 2/8");
  cmd->add_flag("--quiet", o->quiet, "no progress bar or per-configuration lines");
  return [o] {
    const Study study = load_study(o->file, o->trials);
    check_output_dir(o->out);
    StudyRunOptions opt;
    opt.threads = o->threads;
    opt.resume = o->resume;
    opt.shard = parse_shard(o->shard);
    opt.quiet = o->quiet;
    opt.command = command_line();
    const StudyRunReport r = run_study(study, o->out, opt);
    fmt::print("{}: {} configurations, {}/{} trials done ({} run now) in {:.1f} s{}\n", o->out,
               study.configs.size(), r.trials_done, r.trials_planned, r.trials_run, r.wall_seconds,
               opt.shard.count > 1 ? " (shard " + opt.shard.text() + ")" : "");
    return kExitOk;
  };
}

Action add_merge_command(CLI::App& app) {
  struct Options {
    std::vector<std::string> inputs;
    std::string out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("merge", "join the shards of a study into one file");
  cmd->add_option("shards", o->inputs, "shard files (swarmex study --shard i/N)")->required();
  cmd->add_option("--out", o->out, "merged study file")->required();
  return [o] {
    check_output_dir(o->out);
    if (std::filesystem::exists(o->out) || std::filesystem::exists(o->out + ".journal")) {
      throw InputError("--out " + o->out, 0, "", "exists (or has a study journal beside it): choose another name");
    }
    std::vector<StudyData> shards;
    for (const std::string& in : o->inputs) {
      if (!std::filesystem::exists(in)) throw InputError(in, 0, "", "no such file");
      if (std::filesystem::exists(in + ".journal")) {
        throw InputError(in, 0, "", "this shard was interrupted: finish it with swarmex study --resume first");
      }
      try {
        shards.push_back(read_study_file(in));
      } catch (const std::exception& e) {
        throw InputError(in, 0, "", e.what());
      }
      if (!shards.back().plan.same_study(shards.front().plan)) {
        throw InputError(in, 0, "", "is a shard of a different study than " + o->inputs.front() +
                                        " (study file, trial count or engine version differ)");
      }
    }
    // every trial exactly once
    const StudyPlan& plan = shards.front().plan;
    std::vector<std::vector<int>> owner(plan.configs.size(), std::vector<int>(plan.trials, -1));
    std::vector<TrialRecord> all;
    for (std::size_t s = 0; s < shards.size(); ++s) {
      for (TrialRecord& r : shards[s].records) {
        int& who = owner[r.config][r.trial];
        if (who >= 0) {
          throw InputError(o->inputs[s], 0, "",
                           fmt::format("overlaps {}: both hold configuration {} trial {}",
                                       o->inputs[who], r.config, r.trial));
        }
        who = static_cast<int>(s);
        all.push_back(std::move(r));
      }
    }
    int missing = 0;
    std::string first_missing;
    for (std::size_t c = 0; c < owner.size(); ++c) {
      for (int t = 0; t < plan.trials; ++t) {
        if (owner[c][t] >= 0) continue;
        if (missing++ == 0) first_missing = fmt::format("configuration {} trial {}", c, t);
      }
    }
    if (missing > 0) {
      throw InputError(o->out, 0, "", fmt::format("{} trials are in none of the shards (first: {}): a shard is missing",
                                                  missing, first_missing));
    }
    StudyPlan merged = plan;
    merged.shard = Shard{};
    std::vector<OccupancyGrid> grids;
    for (const PlannedConfig& c : plan.configs) grids.push_back(read_study_map(o->inputs.front(), c.id));
    std::vector<const OccupancyGrid*> maps;
    for (const OccupancyGrid& g : grids) maps.push_back(&g);
    AtomicFile file(o->out);
    {
      StudyFileWriter w(file.temp_path(), merged, maps, make_provenance(0.0, 1, command_line()));
      for (const TrialRecord& r : all) w.write(r);
      w.close(0.0);
    }
    file.commit();
    fmt::print("{}: {} shards, {} configurations, {} trials\n", o->out, shards.size(),
               plan.configs.size(), all.size());
    return kExitOk;
  };
}

}  // namespace swarmex::cli
