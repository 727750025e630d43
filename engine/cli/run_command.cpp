// swarmex run: one trial of a scenario, with an optional HDF5 record and image.

#include <unistd.h>

#include <spdlog/fmt/fmt.h>

#include <chrono>
#include <cstdio>

#include "engine/cli/commands.h"
#include "engine/cli/trial_output.h"
#include "engine/error.h"
#include "engine/parallel.h"
#include "engine/trial.h"
#include "engine/world.h"

namespace swarmex::cli {
namespace {

struct RunOptions {
  std::string scenario;
  std::vector<std::string> sets;
  std::string seed;
  int threads = 0;
  std::string out;
  std::string png;
  bool quiet = false;
  bool profile = false;
};

int run(const RunOptions& o) {
  Spec spec = load_scenario(o.scenario, o.sets);
  if (!o.seed.empty()) {
    apply_setting(spec, "seed", o.seed, {"--seed " + o.seed, 0});
    validate_scenario(spec);
  }
  check_output(o.out, "--out");
  check_output(o.png, "--png");
  const int threads = thread_count(o.threads);
  const World world = prepare_world(spec);

  TrialOptions options;
  options.trace = !o.out.empty() || !o.png.empty();
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  if (!o.quiet) {
    options.progress_interval_s = tty ? 5.0 : 60.0;
    options.progress = [tty](double t, double coverage) {
      std::fprintf(stderr, tty ? "\r  t = %7.1f s   coverage %5.1f%%" : "  t = %7.1f s   coverage %5.1f%%\n",
                   t, 100.0 * coverage);
      std::fflush(stderr);
    };
  }
  const auto start = std::chrono::steady_clock::now();
  const TrialResult result = with_threads(threads, [&] {
    return run_trial(world, static_cast<std::uint64_t>(spec.seed), options);
  });
  if (!o.quiet && tty) std::fprintf(stderr, "\r%50s\r", "");

  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_trial_outputs(world, static_cast<std::uint64_t>(spec.seed), result, o.out, o.png, wall,
                      threads, command_line());
  print_summary_line(world, static_cast<std::uint64_t>(spec.seed), result, wall);
  if (o.profile) {
    double total = 0;
    for (double x : result.profile.seconds) total += x;
    for (int p = 0; p < kPhaseCount; ++p) {
      fmt::print("  {:<8} {:8.4f} s  {:5.1f}%\n", phase_name(p), result.profile.seconds[p],
                 total > 0 ? 100.0 * result.profile.seconds[p] / total : 0.0);
    }
  }
  return kExitOk;
}

}  // namespace

Action add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "run one trial of a scenario");
  cmd->add_option("scenario", o->scenario,
                  "scenario TOML (default: the embedded caves, 10 robots, vf-frontier, no sharing)");
  cmd->add_option("--seed", o->seed, "trial seed (overrides the scenario's seed)");
  cmd->add_option("--threads", o->threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  cmd->add_option("--set", o->sets, "override a scenario key: --set key=value (repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--out", o->out, "write the results to this HDF5 file");
  cmd->add_option("--png", o->png, "write an image of the swarm's map and trails");
  cmd->add_flag("--quiet", o->quiet, "no progress line");
  cmd->add_flag("--profile", o->profile, "print the time spent in each phase");
  return [o] { return run(*o); };
}

}  // namespace swarmex::cli
