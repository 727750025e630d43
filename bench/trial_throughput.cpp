// Trial throughput for the seed scenarios: 10 robots, 300 simulated seconds,
// no early stop. Prints a table and CSV rows (prefix "csv,"):
//   in-process wall seconds per trial (median of --runs after a warm-up),
//   robot control steps per second, real-time factor, and the whole-process
//   time of `swarmex run` (start-up, map generation and calibration included),
//   on 1 and 2 threads.
//
//   build/bench/trial_throughput [--runs N] [--robots N] [--seconds S]

#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "engine/parallel.h"
#include "engine/trial.h"

using namespace swarmex;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// wall seconds of one whole `swarmex run` process
double process_seconds(const std::string& args) {
  const std::string cmd = std::string(SWARMEX_BIN) + " run --quiet " + args + " > /dev/null";
  const auto t0 = Clock::now();
  const int rc = std::system(cmd.c_str());
  const double s = seconds_since(t0);
  return rc == 0 ? s : -1.0;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  int robots = 10;
  double sim_s = 300.0;
  for (int a = 1; a + 1 < argc; a += 2) {
    if (!std::strcmp(argv[a], "--runs")) runs = std::atoi(argv[a + 1]);
    if (!std::strcmp(argv[a], "--robots")) robots = std::atoi(argv[a + 1]);
    if (!std::strcmp(argv[a], "--seconds")) sim_s = std::atof(argv[a + 1]);
  }
  std::printf("%-8s %-12s %7s %10s %14s %10s %12s %10s\n", "map", "controller", "threads",
              "trial_s", "steps_per_s", "rtf", "process_s", "proc_rtf");
  std::vector<std::string> csv;
  for (const char* map : {"square", "rooms", "caves"}) {
    for (const char* controller : {"vf", "vf-frontier"}) {
      const std::vector<std::string> sets = {
          std::string("map=") + map, std::string("controller=") + controller,
          "robots=" + std::to_string(robots), "time_limit_s=" + std::to_string(sim_s),
          "stop.when_explored=false", "stop.when_settled=false"};
      const World world = prepare_world(parse_scenario("", "bench", sets));
      std::string args;
      for (const auto& s : sets) args += " --set " + s;
      for (int threads : {1, 2}) {
        std::vector<double> wall;
        std::int64_t steps = 0;
        with_threads(threads, [&] {
          (void)run_trial(world, 1);  // warm-up
          for (int r = 0; r < runs; ++r) {
            const auto t0 = Clock::now();
            const TrialResult res = run_trial(world, static_cast<std::uint64_t>(r + 1));
            wall.push_back(seconds_since(t0));
            steps = res.summary.control_steps;
          }
          return 0;
        });
        std::vector<double> proc;
        for (int r = 0; r < runs; ++r) {
          proc.push_back(process_seconds(args + " --threads " + std::to_string(threads)));
        }
        const double t = median(wall), p = median(proc);
        std::printf("%-8s %-12s %7d %10.4f %14.0f %10.0f %12.4f %10.0f\n", map, controller,
                    threads, t, steps / t, sim_s / t, p, sim_s / p);
        char row[256];
        std::snprintf(row, sizeof row, "csv,%s,%s,%d,%d,%.0f,%.5f,%.0f,%.1f,%.5f,%.1f", map,
                      controller, robots, threads, sim_s, t, steps / t, sim_s / t, p, sim_s / p);
        csv.emplace_back(row);
      }
    }
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("\npeak RSS of this benchmark process: %.1f MiB\n", ru.ru_maxrss / 1024.0);
  std::printf("\ncsv,map,controller,robots,threads,sim_s,trial_s,steps_per_s,rtf,process_s,process_rtf\n");
  for (const auto& r : csv) std::printf("%s\n", r.c_str());
  return 0;
}
