// swarmex run: one trial of a scenario, with an optional HDF5 record and image.

#include <unistd.h>

#include <spdlog/fmt/fmt.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "engine/atomic_file.h"
#include "engine/cli/commands.h"
#include "engine/error.h"
#include "engine/hdf5_io.h"
#include "engine/parallel.h"
#include "engine/render.h"
#include "engine/trial.h"
#include "engine/world.h"

namespace swarmex::cli {
namespace {

struct RunOptions {
  std::string scenario;
  std::vector<std::string> sets;
  std::int64_t seed = -1;
  int threads = 0;
  std::string out;
  std::string png;
  bool quiet = false;
  bool profile = false;
};

// an output path must be in a directory that exists, before any work is done
void check_output(const std::string& path, const std::string& option) {
  if (path.empty()) return;
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  if (!std::filesystem::is_directory(dir)) {
    throw InputError(option + " " + path, 0, "", "directory " + dir.string() + " does not exist");
  }
}

std::string seconds_or_dash(double t) {
  return std::isnan(t) ? std::string("-") : fmt::format("{:.1f} s", t);
}

int run(const RunOptions& o, const std::string& command_line) {
  std::vector<std::string> sets = o.sets;
  if (o.seed >= 0) sets.push_back("seed=" + std::to_string(o.seed));
  const Spec spec = load_scenario(o.scenario, sets);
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

  if (!o.out.empty()) {
    AtomicFile file(o.out);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_trial_file(file.temp_path(), world, static_cast<std::uint64_t>(spec.seed), result,
                     make_provenance(wall, threads, command_line));
    file.commit();
  }
  if (!o.png.empty()) {
    AtomicFile file(o.png);
    render_trial_png(file.temp_path(), world, result);
    file.commit();
  }
  const TrialSummary& s = result.summary;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fmt::print(
      "{} {} robots {} sharing={} seed={}: coverage {:.1f}%  t90 {}  rate40 {:.3f} pp/s  "
      "stop {} at {:.1f} s  collisions {}  digest {}  wall {:.3f} s  {:.0f}x real time\n",
      world.map_label, spec.robots, spec.controller, spec.sharing_mode, spec.seed,
      100.0 * s.final_coverage, seconds_or_dash(s.t90_s), s.rate40, to_string(s.stop_reason),
      s.stop_time_s, s.collisions, digest_hex(s.digest), wall,
      wall > 0 ? s.stop_time_s / wall : 0.0);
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
  cmd->add_option("--seed", o->seed, "trial seed (overrides the scenario's seed)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", o->threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--set", o->sets, "override a scenario key: --set key=value (repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--out", o->out, "write the results to this HDF5 file");
  cmd->add_option("--png", o->png, "write an image of the swarm's map and trails");
  cmd->add_flag("--quiet", o->quiet, "no progress line");
  cmd->add_flag("--profile", o->profile, "print the time spent in each phase");
  return [o, &app] {
    std::string line = "swarmex run";
    (void)app;
    if (!o->scenario.empty()) line += " " + o->scenario;
    for (const auto& s : o->sets) line += " --set " + s;
    return run(*o, line);
  };
}

}  // namespace swarmex::cli
