#include "engine/study_plan.h"

#include <cmath>
#include <filesystem>

#include "engine/error.h"
#include "engine/scenario.h"
#include "scenarios/generators/map_generators.h"

namespace swarmex {

namespace {

// A resolved scenario as this build writes it: a plan saved by an earlier
// build of the same engine version lacks the keys added since, which read
// as their defaults (and an added key at its default changes no result).
// Empty when the text does not parse.
std::string as_this_build_writes(const std::string& scenario) {
  try {
    return to_toml(parse_scenario(scenario, "saved study", {}));
  } catch (const InputError&) {
    return {};
  }
}

}  // namespace

bool StudyPlan::same_study(const StudyPlan& o) const {
  if (study_text != o.study_text || engine_version != o.engine_version ||
      study_seed != o.study_seed || trials != o.trials || configs.size() != o.configs.size()) {
    return false;
  }
  for (std::size_t c = 0; c < configs.size(); ++c) {
    if (configs[c].label != o.configs[c].label) return false;
    if (configs[c].scenario != o.configs[c].scenario) {
      const std::string mine = as_this_build_writes(configs[c].scenario);
      if (mine.empty() || mine != as_this_build_writes(o.configs[c].scenario)) return false;
    }
  }
  return true;
}

StudyPlan make_plan(const Study& study, const Shard& shard) {
  StudyPlan p;
  p.study_text = study.text;
  p.engine_version = SWARMEX_VERSION;
  p.study_seed = study.seed;
  p.trials = study.trials;
  p.shard = shard;
  p.axis_names = study.axis_names;
  for (const StudyConfig& c : study.configs) {
    PlannedConfig pc;
    pc.id = c.id;
    pc.label = c.label;
    pc.scenario = to_toml(c.spec);
    pc.map_label = is_builtin_map(c.spec.map) ? c.spec.map
                                              : std::filesystem::path(c.spec.map).stem().string();
    // (not normalised: "link/.." must stay what the file system makes of it)
    pc.base_dir = (c.spec.base_dir.empty() ? std::filesystem::current_path()
                                           : std::filesystem::absolute(c.spec.base_dir))
                      .string();
    pc.seconds = static_cast<int>(std::floor(c.spec.time_limit_s + 1e-9)) + 1;
    pc.settings = c.settings;
    p.configs.push_back(std::move(pc));
  }
  return p;
}

ConfigStats config_stats(const std::vector<const TrialRecord*>& records) {
  std::vector<double> cov, t90, rate;
  for (const TrialRecord* r : records) {
    cov.push_back(r->summary.final_coverage);
    t90.push_back(r->summary.t90_s);
    rate.push_back(r->summary.rate40);
  }
  return {stats::mean_ci(cov), stats::mean_ci(t90), stats::mean_ci(rate)};
}

TrialRecord make_record(int config, int trial, std::uint64_t seed, const TrialResult& result,
                        int seconds) {
  TrialRecord r;
  r.config = config;
  r.trial = trial;
  r.seed = seed;
  r.summary = result.summary;
  r.wall_seconds = result.wall_seconds;
  r.coverage.resize(static_cast<std::size_t>(seconds));
  const std::size_t last = result.coverage.size() - 1;
  for (int s = 0; s < seconds; ++s) {
    const auto k = static_cast<std::size_t>(std::llround(s / result.tick_s));
    r.coverage[s] = result.coverage[std::min(k, last)];
  }
  return r;
}

}  // namespace swarmex
