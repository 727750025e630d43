// swarmex info: what a results file holds.

#include <spdlog/fmt/fmt.h>

#include <cmath>
#include <filesystem>
#include <optional>

#include "engine/cli/commands.h"
#include "engine/error.h"
#include "engine/hdf5_io.h"
#include "engine/journal.h"
#include "engine/text.h"
#include "engine/study_file.h"

namespace swarmex::cli {
namespace {

std::string json_number(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : std::string("null");
}

std::string json_string(const std::string& s) { return quote_text(s); }

int study_info(const std::string& path, bool json) {
  // while a study runs, or after it was killed, the journal is the truth
  std::optional<JournalContents> journal;
  try {
    journal = read_journal(journal_path(path));
  } catch (const std::exception& e) {
    throw InputError(journal_path(path), 0, "", e.what());
  }
  StudyPlan plan;
  std::vector<TrialRecord> records;
  if (journal) {
    plan = journal->plan;
    records = std::move(journal->records);
  } else {
    StudyData d;
    try {
      d = read_study_file(path);
    } catch (const std::exception& e) {
      throw InputError(path, 0, "", e.what());
    }
    plan = d.plan;
    records = std::move(d.records);
  }
  // statistics in trial order, whatever order the trials finished in
  std::sort(records.begin(), records.end(), [](const TrialRecord& a, const TrialRecord& b) {
    return a.config != b.config ? a.config < b.config : a.trial < b.trial;
  });
  std::vector<std::vector<const TrialRecord*>> by_config(plan.configs.size());
  for (const TrialRecord& r : records) by_config.at(r.config).push_back(&r);
  int planned = 0;
  for (const PlannedConfig& c : plan.configs) planned += plan.planned_in_shard(c.id);
  const int done = static_cast<int>(records.size());
  if (json) {
    std::string out = fmt::format(
        "{{\"kind\": \"study\", \"file\": {}, \"engine_version\": {}, \"study_seed\": {}, "
        "\"trials_per_config\": {}, \"shard\": {}, \"trials_done\": {}, \"trials_planned\": {}, "
        "\"complete\": {}, \"from_journal\": {}, \"configs\": [",
        json_string(path), json_string(plan.engine_version), plan.study_seed, plan.trials,
        json_string(plan.shard.text()), done, planned, done == planned ? "true" : "false",
        journal ? "true" : "false");
    for (const PlannedConfig& c : plan.configs) {
      const ConfigStats st = config_stats(by_config[c.id]);
      out += fmt::format(
          "{}{{\"id\": {}, \"label\": {}, \"trials_done\": {}, \"trials_planned\": {}, "
          "\"mean_final_coverage\": {}, \"ci95_final_coverage\": {}, \"mean_t90\": {}, "
          "\"ci95_t90\": {}, \"t90_reached\": {}, \"mean_rate40\": {}}}",
          c.id ? ", " : "", c.id, json_string(c.label), by_config[c.id].size(),
          plan.planned_in_shard(c.id), json_number(st.final_coverage.mean),
          json_number(st.final_coverage.half_width), json_number(st.t90_s.mean),
          json_number(st.t90_s.half_width), st.t90_s.n, json_number(st.rate40.mean));
    }
    fmt::print("{}]}}\n", out);
    return kExitOk;
  }
  fmt::print("study      {} ({} configurations x {} trials, seed {}, engine {})\n", path,
             plan.configs.size(), plan.trials, plan.study_seed, plan.engine_version);
  if (plan.shard.count > 1) fmt::print("shard      {}\n", plan.shard.text());
  fmt::print("trials     {} of {} done{}\n", done, planned,
             journal ? " (from the journal: the study is running or was interrupted; --resume finishes it)" : "");
  const std::size_t width = plan.label_width(40);
  fmt::print("{:>4}  {:<{}} {:>9}  {:>16}  {:>18}  {:>8}\n", "id", "label", width, "trials", "coverage (95% CI)",
             "t90 s (95% CI)", "rate40");
  auto ci = [](const stats::MeanCI& m, double scale, int digits) {
    if (m.n == 0) return std::string("-");
    const std::string hw = std::isfinite(m.half_width) ? fmt::format("{:.{}f}", scale * m.half_width, digits) : "?";
    return fmt::format("{:.{}f} +- {}", scale * m.mean, digits, hw);
  };
  for (const PlannedConfig& c : plan.configs) {
    const ConfigStats st = config_stats(by_config[c.id]);
    fmt::print("{:>4}  {:<{}} {:>4}/{:<4}  {:>16}  {:>18}  {:>8}\n", c.id, c.label, width, by_config[c.id].size(),
               plan.planned_in_shard(c.id), ci(st.final_coverage, 100, 1), ci(st.t90_s, 1, 1),
               st.rate40.n ? fmt::format("{:.3f}", st.rate40.mean) : "-");
  }
  return kExitOk;
}

int info(const std::string& path, bool json) {
  if (!std::filesystem::exists(path) && !std::filesystem::exists(journal_path(path))) {
    throw InputError(path, 0, "", "no such file");
  }
  if (std::filesystem::exists(journal_path(path))) return study_info(path, json);
  std::string format;
  try {
    format = file_format(path);
  } catch (const std::exception&) {
    throw InputError(path, 0, "", "not an HDF5 file");
  }
  if (format == "swarmex-study") return study_info(path, json);
  if (format != "swarmex-trial") {
    throw InputError(path, 0, "", "not a swarmex results file (format '" + format + "')");
  }
  const TrialInfo t = read_trial_info(path);
  const TrialSummary& s = t.summary;
  if (json) {
    std::string counts;  // every count of the summary, by its stored name
    for (const SummaryCount& f : kSummaryCounts) counts += fmt::format("\"{}\": {}, ", f.name, s.*f.field);
    fmt::print(
        "{{\"kind\": \"trial\", \"seed\": {}, \"digest\": {}, \"map\": {}, \"robots\": {}, "
        "\"controller\": {}, \"sharing\": {}, \"final_coverage\": {}, \"t50\": {}, \"t90\": {}, "
        "\"t99\": {}, \"rate40\": {}, \"settle_time\": {}, \"stop_time\": {}, \"stop_reason\": {}, "
        "{}\"wall_seconds\": {}, \"real_time_factor\": {}, \"engine_version\": {}}}\n",
        t.seed, json_string(t.digest), json_string(t.map), t.robots, json_string(t.controller),
        json_string(t.sharing), json_number(s.final_coverage), json_number(s.t50_s),
        json_number(s.t90_s), json_number(s.t99_s), json_number(s.rate40),
        json_number(s.settle_time_s), json_number(s.stop_time_s), json_string(t.stop_reason),
        counts, json_number(t.wall_seconds), json_number(t.real_time_factor), json_string(t.engine_version));
    return kExitOk;
  }
  auto secs = [](double v) { return std::isfinite(v) ? fmt::format("{:.1f} s", v) : std::string("never"); };
  fmt::print("trial      {} robots on {}, {}, sharing {}\n", t.robots, t.map, t.controller, t.sharing);
  fmt::print("seed       {}\ndigest     {}\n", t.seed, t.digest);
  fmt::print("coverage   {:.2f}% final;  t50 {}  t90 {}  t99 {}\n", 100 * s.final_coverage,
             secs(s.t50_s), secs(s.t90_s), secs(s.t99_s));
  fmt::print("rate40     {:.3f} percentage points per second\n", s.rate40);
  fmt::print("stop       {} at {:.1f} s (settled: {})\n", t.stop_reason, s.stop_time_s, secs(s.settle_time_s));
  fmt::print("collisions {} stalled moves ({} contacts)\n", s.collisions, s.bumps);
  fmt::print("sharing    {} messages, {} bytes\n", s.messages, s.bytes);
  if (s.doorways > 0) {
    fmt::print("doorways   {}: {} robot-ticks at them ({} stalled), {} passages through {} (half through {})\n",
               s.doorways, s.door_ticks, s.door_stalls, s.door_crossings, s.doorways_passed, s.doorways_half);
  }
  fmt::print("wall       {:.3f} s ({}x real time), engine {}\n", t.wall_seconds,
             real_time_text(t.real_time_factor), t.engine_version);
  return kExitOk;
}

}  // namespace

Action add_info_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("info", "summarise a results file");
  cmd->add_option("file", *path, "a .h5 file written by swarmex")->required();
  cmd->add_flag("--json", *json, "one JSON object, for scripts");
  return [path, json] { return info(*path, *json); };
}

}  // namespace swarmex::cli
