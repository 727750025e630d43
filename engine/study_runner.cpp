#include "engine/study_runner.h"

#include <tbb/concurrent_queue.h>
#include <fcntl.h>
#include <unistd.h>

#include <atomic>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <set>
#include <thread>

#include "engine/error.h"
#include "engine/journal.h"
#include "engine/parallel.h"
#include "engine/stats.h"
#include "engine/study_file.h"
#include "engine/world.h"

namespace swarmex {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// one line a configuration when its last trial is in
std::string config_summary(const PlannedConfig& c, const std::vector<TrialRecord>& records, std::size_t width) {
  std::vector<const TrialRecord*> rs;
  for (const TrialRecord& r : records) rs.push_back(&r);
  const ConfigStats st = config_stats(rs);
  // a half-width needs two values
  auto pm = [](double v, double scale) {
    char b[32];
    std::snprintf(b, sizeof b, std::isfinite(v) ? "%.1f" : "?", scale * v);
    return std::string(b);
  };
  char buf[512];
  int n = std::snprintf(buf, sizeof buf, "  [%3d] %-*s %4zu trials  coverage %5.1f%% +- %s", c.id,
                        static_cast<int>(width), c.label.c_str(), records.size(), 100 * st.final_coverage.mean,
                        pm(st.final_coverage.half_width, 100).c_str());
  if (st.t90_s.n > 0) {
    std::snprintf(buf + n, sizeof buf - n, "  t90 %6.1f s +- %s (%zu reached 90%%)", st.t90_s.mean,
                  pm(st.t90_s.half_width, 1).c_str(), st.t90_s.n);
  } else {
    std::snprintf(buf + n, sizeof buf - n, "  t90 never reached");
  }
  return buf;
}

std::string duration_text(double s) {
  if (!std::isfinite(s)) return "--";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, t / 60 % 60);
  else std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  return buf;
}

// prepares every configuration's world; the first failing configuration's
// error is the one reported, whatever order the work ran in
std::vector<World> prepare_worlds(const Study& study) {
  std::vector<std::optional<World>> worlds(study.configs.size());
  std::vector<std::exception_ptr> errors(study.configs.size());
  for_each_index(static_cast<int>(study.configs.size()), 1, [&](int c) {
    try {
      worlds[c] = prepare_world(study.configs[c].spec);
    } catch (...) {
      errors[c] = std::current_exception();
    }
  });
  std::vector<World> out;
  for (std::size_t c = 0; c < worlds.size(); ++c) {
    if (errors[c]) std::rethrow_exception(errors[c]);
    out.push_back(std::move(*worlds[c]));
  }
  return out;
}

// forces a finished file to the disk before the journal that backs it goes
void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot write " + path + " to the disk");
  }
  ::close(fd);
}

}  // namespace

StudyRunReport run_study(const Study& study, const std::string& out_path,
                         const StudyRunOptions& options) {
  const auto start = Clock::now();
  const StudyPlan plan = make_plan(study, options.shard);
  const std::string jpath = journal_path(out_path);
  namespace fs = std::filesystem;

  // what is already done, and whether we may go on from it
  std::vector<TrialRecord> done;
  std::optional<std::uint64_t> journal_bytes;
  if (fs::exists(jpath)) {
    if (!options.resume) {
      throw InputError(out_path, 0, "", "an interrupted study is here: pass --resume to finish it, or remove " + jpath);
    }
    std::optional<JournalContents> j;
    try {
      j = read_journal(jpath);
    } catch (const std::exception& e) {
      throw InputError(jpath, 0, "", e.what());
    }
    if (!j->plan.same_study(plan) || j->plan.shard.index != plan.shard.index ||
        j->plan.shard.count != plan.shard.count) {
      throw InputError(jpath, 0, "", "this journal belongs to a different study, trial count, shard or engine version");
    }
    std::set<std::pair<int, int>> seen;
    for (TrialRecord& r : j->records) {
      if (seen.insert({r.config, r.trial}).second) done.push_back(std::move(r));
    }
    journal_bytes = j->valid_bytes;
  } else if (fs::exists(out_path)) {
    if (!options.resume) {
      throw InputError(out_path, 0, "", "file exists: remove it, choose another --out, or pass --resume");
    }
    StudyData d;
    try {
      d = read_study_file(out_path);
    } catch (const std::exception& e) {
      throw InputError(out_path, 0, "", std::string("cannot resume: ") + e.what());
    }
    if (!d.plan.same_study(plan) || d.plan.shard.index != plan.shard.index ||
        d.plan.shard.count != plan.shard.count) {
      throw InputError(out_path, 0, "",
                       "cannot resume: the file holds a different study, trial count or shard (it is shard " +
                           d.plan.shard.text() + ")");
    }
    StudyRunReport report;
    for (const PlannedConfig& c : plan.configs) report.trials_planned += plan.planned_in_shard(c.id);
    report.trials_done = static_cast<int>(d.records.size());
    if (report.trials_done >= report.trials_planned) return report;  // nothing left to do
    throw InputError(out_path, 0, "", "cannot resume: the file is incomplete and its journal is gone");
  }

  const std::vector<World> worlds = with_threads(options.threads, [&] { return prepare_worlds(study); });
  std::vector<const OccupancyGrid*> maps;
  for (const World& w : worlds) maps.push_back(&w.grid);

  // the plan's trials not yet done, in global order
  std::vector<std::vector<std::uint8_t>> is_done(plan.configs.size(), std::vector<std::uint8_t>(plan.trials, 0));
  std::vector<std::vector<TrialRecord>> per_config(plan.configs.size());
  for (const TrialRecord& r : done) {
    is_done[r.config][r.trial] = 1;
    per_config[r.config].push_back(r);
  }
  std::vector<std::pair<int, int>> pending;
  int planned = 0;
  for (const PlannedConfig& c : plan.configs) {
    for (int t = 0; t < plan.trials; ++t) {
      if (!plan.shard.owns(c.id, t, plan.trials)) continue;
      ++planned;
      if (!is_done[c.id][t]) pending.emplace_back(c.id, t);
    }
  }

  const int threads = thread_count(options.threads);
  // the journal first: from the moment it exists, nothing finished is lost.
  // The HDF5 file is written under a temporary name and moved into place
  // whole, once the study is complete.
  Journal journal = journal_bytes ? Journal::reopen(jpath, *journal_bytes) : Journal::create(jpath, plan);
  const std::string partial = out_path + ".partial";
  StudyFileWriter file(partial, plan, maps, make_provenance(0.0, threads, options.command));
  for (const TrialRecord& r : done) file.write(r);
  file.flush();

  // one writer thread owns the file and the journal; trials queue up for it
  tbb::concurrent_bounded_queue<std::optional<TrialRecord>> queue;
  queue.set_capacity(256);
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const int total = planned;
  int finished = static_cast<int>(done.size());
  std::exception_ptr writer_error;
  std::atomic<bool> stop{false};  // the writer failed: start no more trials
  std::thread writer([&] {
    auto last_flush = Clock::now();
    auto last_print = Clock::now() - std::chrono::hours(1);
    const auto run_start = Clock::now();
    int run_done = 0;
    for (;;) {
      std::optional<TrialRecord> item;
      queue.pop(item);
      if (!item) break;
      if (writer_error) continue;  // drain the queue so no worker blocks
      try {
        journal.append(*item);
        file.write(*item);
      } catch (...) {
        writer_error = std::current_exception();
        stop.store(true);
        continue;
      }
      ++finished;
      ++run_done;
      const int c = item->config;
      per_config[c].push_back(std::move(*item));
      const bool config_done = static_cast<int>(per_config[c].size()) == plan.planned_in_shard(c);
      if (seconds_since(last_flush) > 1.0) {
        file.flush();
        journal.sync();
        last_flush = Clock::now();
      }
      if (options.quiet) continue;
      if (config_done) {
        if (tty) std::fprintf(stderr, "\r%100s\r", "");
        std::printf("%s\n", config_summary(plan.configs[c], per_config[c], plan.label_width(36)).c_str());
        std::fflush(stdout);
      }
      if (seconds_since(last_print) > (tty ? 0.25 : 30.0) || finished == total) {
        const double rate = run_done / std::max(1e-9, seconds_since(run_start));
        const double eta = (total - finished) / std::max(1e-9, rate);
        const int width = 30;
        const int filled = total ? finished * width / total : width;
        std::fprintf(stderr, tty ? "\r[%s%s] %d/%d trials  %.1f trials/s  ETA %s   " : "[%s%s] %d/%d trials  %.1f trials/s  ETA %s\n",
                     std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                     finished, total, rate, duration_text(eta).c_str());
        std::fflush(stderr);
        last_print = Clock::now();
      }
    }
  });

  std::exception_ptr run_error;
  try {
    with_threads(options.threads, [&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pending.size(), 1),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t k = r.begin(); k != r.end(); ++k) {
                            if (stop.load(std::memory_order_relaxed)) return;
                            const auto [c, t] = pending[k];
                            const std::uint64_t seed = trial_seed(plan.study_seed, c, t);
                            const TrialResult res = run_trial(worlds[c], seed);
                            queue.push(make_record(c, t, seed, res, plan.configs[c].seconds));
                          }
                        });
      return 0;
    });
  } catch (...) {
    run_error = std::current_exception();
  }
  queue.push(std::nullopt);
  writer.join();
  if (tty && !options.quiet) std::fprintf(stderr, "\n");
  if (run_error) std::rethrow_exception(run_error);
  if (writer_error) std::rethrow_exception(writer_error);

  StudyRunReport report;
  report.trials_run = static_cast<int>(pending.size());
  report.trials_done = finished;
  report.trials_planned = planned;
  report.wall_seconds = seconds_since(start);
  file.close(report.wall_seconds);
  journal.sync();
  sync_file(partial);
  fs::rename(partial, out_path);
  // the file is whole and in place: the journal has done its job
  fs::remove(jpath);
  return report;
}

}  // namespace swarmex
