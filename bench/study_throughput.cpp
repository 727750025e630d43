// Study throughput: trials per second for the seed scenarios (square, rooms,
// caves x vf, vf-frontier; 10 robots; the default stop rules and 600 s
// limit), run as one study on 1 and 2 threads, with the HDF5 writer and the
// journal in the loop. Prints a table and CSV rows (prefix "csv,").
//
//   build/bench/study_throughput [--trials N]   (per configuration, default 20)

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "engine/study_runner.h"

using namespace swarmex;

int main(int argc, char** argv) {
  int trials = 20;
  for (int a = 1; a + 1 < argc; a += 2) {
    if (!std::strcmp(argv[a], "--trials")) trials = std::atoi(argv[a + 1]);
  }
  const std::string text = "seed = 1\ntrials = " + std::to_string(trials) +
                           "\n[axes]\nmap = [\"square\", \"rooms\", \"caves\"]\n"
                           "controller = [\"vf\", \"vf-frontier\"]\n";
  const Study study = parse_study(text, "bench-study", "");
  const auto dir = std::filesystem::temp_directory_path() / "swarmex-bench-study";
  std::filesystem::create_directories(dir);
  std::printf("%7s %8s %10s %12s\n", "threads", "trials", "wall_s", "trials_per_s");
  std::vector<std::string> csv;
  for (int threads : {1, 2}) {
    const std::string out = (dir / ("study-" + std::to_string(threads) + ".h5")).string();
    std::filesystem::remove(out);
    StudyRunOptions opt;
    opt.threads = threads;
    opt.quiet = true;
    const auto t0 = std::chrono::steady_clock::now();
    const StudyRunReport r = run_study(study, out, opt);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%7d %8d %10.2f %12.2f\n", threads, r.trials_run, wall, r.trials_run / wall);
    char row[128];
    std::snprintf(row, sizeof row, "csv,%d,%d,%.3f,%.3f", threads, r.trials_run, wall, r.trials_run / wall);
    csv.emplace_back(row);
    std::filesystem::remove(out);
  }
  std::printf("\ncsv,threads,trials,wall_s,trials_per_s\n");
  for (const auto& r : csv) std::printf("%s\n", r.c_str());
  return 0;
}
