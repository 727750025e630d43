// Scaling suite (issue 5): the scale-100 / scale-1000 / scale-10000 rows with
// range, global and no sharing, on 1 and 2 threads. Each run is a child
// process, so its peak memory is its own. Prints a table, a per-phase
// profile and CSV rows (prefix "csv,").
//
//   build/bench/scaling [--seconds S] [--rows 100,1000,10000] [--sharing range,global,none]
//                       [--threads 1,2] [--ceiling] [--set KEY=VALUE ...]
//
// --set (repeatable) changes a scenario key of every row, as `swarmex run
// --set` does (`--set sharing.max_partners=2`, `--set forces.frontier_far_m=4`).
// floor_s is the floor for the row: every grid cell the beams
// entered at 2 ns, spread over the threads. --ceiling also runs, for each
// thread count T above 1, T copies of the row's trial at once (one thread
// each, one world): wholly independent work, so T x the one-trial time
// over their wall time is the most any parallel trial could gain on this
// machine, against which the trial's own speed-up is printed (--threads
// must list 1 first).

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "engine/error.h"
#include "engine/parallel.h"
#include "engine/trial.h"

using namespace swarmex;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, ',');) out.push_back(part);
  return out;
}

struct Row {
  int robots;
  double world_m;
};

struct Measured {
  double trial = 0;  // the trial (or the independent trials) alone, without building the world
  double wall = 0, rtf = 0, scans_per_s = 0, cells_per_s = 0, rss_mib = 0;
  Profile profile;
  bool ok = false;
};

// the row's scenario, with the user's settings last
Spec row_spec(const Row& row, const std::string& sharing, double seconds, const std::vector<std::string>& sets) {
  std::vector<std::string> all = {"map=caves", "controller=vf-frontier", "robots=" + std::to_string(row.robots),
                                  "world_size_m=" + std::to_string(row.world_m), "sharing.mode=" + sharing,
                                  "sharing.range_m=3", "time_limit_s=" + std::to_string(seconds),
                                  "stop.when_explored=false", "stop.when_settled=false"};
  all.insert(all.end(), sets.begin(), sets.end());
  return parse_scenario("", "scaling", all);
}

// runs one configuration in a child process; the child reports on a pipe.
// `independent`: `threads` copies of the trial at once, one thread each,
// instead of one trial on `threads` threads
Measured measure(const Row& row, const std::string& sharing, int threads, double seconds, bool independent,
                 const std::vector<std::string>& sets) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    const Spec spec = row_spec(row, sharing, seconds, sets);
    const auto t0 = std::chrono::steady_clock::now();
    const World world = prepare_world(spec);
    const auto t1 = std::chrono::steady_clock::now();
    std::vector<TrialResult> r(independent ? threads : 1);
    if (independent) {
      std::vector<std::thread> runs;
      // (each limits TBB to one thread for its trial; the limits stack
      // process-wide, which leaves each run one thread all the same)
      for (int k = 0; k < threads; ++k) {
        runs.emplace_back([&, k] { r[k] = with_threads(1, [&] { return run_trial(world, 1); }); });
      }
      for (std::thread& t : runs) t.join();
    } else {
      r[0] = with_threads(threads, [&] { return run_trial(world, 1); });
    }
    Measured m;
    const auto t2 = std::chrono::steady_clock::now();
    m.trial = std::chrono::duration<double>(t2 - t1).count();
    m.wall = std::chrono::duration<double>(t2 - t0).count();
    m.profile = r[0].profile;
    m.ok = true;
    if (write(fd[1], &m, sizeof m) != static_cast<ssize_t>(sizeof m)) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  Measured m;
  const bool got = read(fd[0], &m, sizeof m) == static_cast<ssize_t>(sizeof m);
  close(fd[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  if (!got || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return {};
  m.rss_mib = ru.ru_maxrss / 1024.0;
  m.rtf = seconds / m.wall;
  m.scans_per_s = m.profile.scans / m.wall;
  m.cells_per_s = m.profile.cells_traversed / m.wall;
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 300;
  std::vector<std::string> rows_arg = {"100", "1000", "10000"};
  std::vector<std::string> sharings = {"range", "global", "none"};
  std::vector<std::string> threads_arg = {"1", "2"};
  constexpr const char* kUsage =
      "usage: scaling [--seconds S] [--rows 100,1000,10000] [--sharing range,global,none] "
      "[--threads 1,2] [--ceiling] [--set KEY=VALUE ...]\n";
  bool ceiling = false;
  std::vector<std::string> sets;
  for (int a = 1; a < argc; a += 2) {
    if (!std::strcmp(argv[a], "--ceiling")) {
      ceiling = true;
      --a;  // a flag: no value follows
      continue;
    }
    const bool known = !std::strcmp(argv[a], "--seconds") || !std::strcmp(argv[a], "--rows") ||
                       !std::strcmp(argv[a], "--sharing") || !std::strcmp(argv[a], "--threads") ||
                       !std::strcmp(argv[a], "--set");
    if (!known || a + 1 >= argc) {
      // the full suite runs for most of an hour: never start it by mistake
      std::fputs(kUsage, !std::strcmp(argv[a], "--help") ? stdout : stderr);
      return !std::strcmp(argv[a], "--help") ? 0 : 2;
    }
    if (!std::strcmp(argv[a], "--seconds")) {
      seconds = std::atof(argv[a + 1]);
      if (!(seconds > 0)) {
        std::fprintf(stderr, "--seconds: a positive number of simulated seconds, not '%s'\n", argv[a + 1]);
        return 2;
      }
    }
    if (!std::strcmp(argv[a], "--rows")) rows_arg = split(argv[a + 1]);
    if (!std::strcmp(argv[a], "--sharing")) sharings = split(argv[a + 1]);
    if (!std::strcmp(argv[a], "--threads")) threads_arg = split(argv[a + 1]);
    if (!std::strcmp(argv[a], "--set")) sets.emplace_back(argv[a + 1]);
  }
  // a bad setting stops the suite before any row runs, with the scenario's message
  try {
    for (const std::string& sharing : sharings) row_spec({100, 30}, sharing, seconds, sets);
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  for (const std::string& set : sets) std::printf("every row with --set %s\n", set.c_str());
  if (ceiling && (threads_arg.empty() || threads_arg.front() != "1")) {
    std::fputs("--ceiling compares with one thread: --threads must list 1 first\n", stderr);
    return 2;
  }
  const std::vector<Row> all = {{100, 30}, {1000, 100}, {10000, 300}};
  std::printf("%7s %6s %7s %7s %9s %9s %9s %12s %14s %9s   %s\n", "robots", "world", "sharing", "threads",
              "wall_s", "floor_s", "rtf", "scans_per_s", "cells_per_s", "rss_mib", "profile (s): sense map share control move observe");
  std::vector<std::string> csv, speedups;
  for (const Row& row : all) {
    if (std::find(rows_arg.begin(), rows_arg.end(), std::to_string(row.robots)) == rows_arg.end()) continue;
    for (const std::string& sharing : sharings) {
      double one_thread_trial = 0;
      for (const std::string& t : threads_arg) {
        const int threads = std::atoi(t.c_str());
        const Measured m = measure(row, sharing, threads, seconds, false, sets);
        if (!m.ok) {
          std::printf("%7d %4.0f m %7s %7d   failed\n", row.robots, row.world_m, sharing.c_str(), threads);
          continue;
        }
        const auto& p = m.profile.seconds;
        const double floor_s = 2e-9 * static_cast<double>(m.profile.cells_traversed) / threads;
        std::printf("%7d %4.0f m %7s %7d %9.2f %9.2f %9.1f %12.0f %14.3e %9.0f   %.2f %.2f %.2f %.2f %.2f %.2f\n",
                    row.robots, row.world_m, sharing.c_str(), threads, m.wall, floor_s, m.rtf, m.scans_per_s,
                    m.cells_per_s, m.rss_mib, p[kSense], p[kMap], p[kShare], p[kControl], p[kMove],
                    p[kObserve]);
        std::printf("%41s bytes per robot: maps %.0f, scan %.0f, state %.0f; world %.0f MiB\n", "",
                    m.profile.map_bytes_per_robot, m.profile.scan_bytes_per_robot,
                    m.profile.state_bytes_per_robot, m.profile.world_bytes / (1024.0 * 1024));
        std::fflush(stdout);
        char line[512];
        std::snprintf(line, sizeof line, "csv,%d,%.0f,%s,%d,%.3f,%.3f,%.2f,%.0f,%.0f,%.1f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.0f,%.0f,%.0f",
                      row.robots, row.world_m, sharing.c_str(), threads, m.wall, floor_s, m.rtf, m.scans_per_s,
                      m.cells_per_s, m.rss_mib, p[kSense], p[kMap], p[kShare], p[kControl], p[kMove],
                      p[kObserve], m.profile.map_bytes_per_robot, m.profile.scan_bytes_per_robot,
                      m.profile.state_bytes_per_robot);
        csv.emplace_back(line);
        if (threads == 1) one_thread_trial = m.trial;
        if (ceiling && threads > 1 && one_thread_trial > 0) {
          const Measured c = measure(row, sharing, threads, seconds, true, sets);
          if (!c.ok) continue;
          std::snprintf(line, sizeof line,
                        "%7d %4.0f m %7s %7d %13.2f %13.2f %13.2f %9.0f%%", row.robots, row.world_m,
                        sharing.c_str(), threads, one_thread_trial / m.trial,
                        threads * one_thread_trial / c.trial, c.trial,
                        100 * (one_thread_trial / m.trial) / (threads * one_thread_trial / c.trial));
          speedups.emplace_back(line);
        }
      }
    }
  }
  if (!speedups.empty()) {
    std::printf("\nspeed-up over one thread (trial time, world building left out); ceiling: as many\n"
                "independent trials at once as threads, each on one thread\n");
    std::printf("%7s %6s %7s %7s %13s %13s %13s %10s\n", "robots", "world", "sharing", "threads", "speedup",
                "ceiling", "ceiling_s", "of_ceiling");
    for (const auto& l : speedups) std::printf("%s\n", l.c_str());
  }
  std::printf("\ncsv,robots,world_m,sharing,threads,wall_s,floor_s,rtf,scans_per_s,cells_per_s,peak_rss_mib,"
              "sense_s,map_s,share_s,control_s,move_s,observe_s,map_bytes_per_robot,scan_bytes_per_robot,"
              "state_bytes_per_robot\n");
  for (const auto& l : csv) std::printf("%s\n", l.c_str());
  return 0;
}
