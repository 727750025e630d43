// Large swarms: determinism at 1,000 robots in every sharing mode (range
// sharing is where tiles are shared between maps across threads), and a
// 10,000-robot smoke run.

#include <catch2/catch.hpp>

#include "engine/parallel.h"
#include "engine/trial.h"

using namespace swarmex;

TEST_CASE("1,000 robots give the same results on 1, 2 and 8 threads", "[scale][determinism]") {
  const std::string mode = GENERATE("range", "none", "global");
  const World w = prepare_world(parse_scenario(
      "", "scale", {"robots=1000", "world_size_m=100", "sharing.mode=" + mode,
                    mode == "range" ? "time_limit_s=1" : "time_limit_s=3", "stop.when_settled=false",
                    "stop.when_explored=false"}));
  TrialOptions opt;
  opt.grain = 16;
  const TrialResult one = with_threads(1, [&] { return run_trial(w, 5, opt); });
  for (int threads : {2, 8}) {
    const TrialResult r = with_threads(threads, [&] { return run_trial(w, 5, opt); });
    INFO(mode << " on " << threads << " threads");
    CHECK(r.summary.digest == one.summary.digest);
    CHECK(r.coverage == one.coverage);
    CHECK(r.combined_map == one.combined_map);
  }
  CHECK(one.summary.control_steps >= 1000 * (mode == "range" ? 4 : 10));
  if (mode == "range") CHECK(one.summary.bytes > 0);
}

TEST_CASE("10,000 robots start, sense, map and move on a 300 m caves map", "[scale][smoke]") {
  const World w = prepare_world(parse_scenario(
      "", "scale", {"robots=10000", "world_size_m=300", "sharing.mode=global", "time_limit_s=1",
                    "stop.when_settled=false", "stop.when_explored=false"}));
  REQUIRE(w.start.size() == 10000);
  const TrialResult r = run_trial(w, 1);
  CHECK(r.summary.stop_reason == StopReason::time_limit);
  CHECK(r.summary.control_steps >= 10000 * 4);
  CHECK(r.summary.final_coverage > 0.0);
  // nobody overlaps anybody at the end
  int overlaps = 0;
  for (std::size_t i = 0; i < r.final_poses.size(); i += 97) {
    for (std::size_t j = 0; j < r.final_poses.size(); ++j) {
      if (i == j) continue;
      const double dx = r.final_poses[i].x - r.final_poses[j].x;
      const double dy = r.final_poses[i].y - r.final_poses[j].y;
      overlaps += dx * dx + dy * dy < 4 * 0.06 * 0.06 - 1e-12;
    }
  }
  CHECK(overlaps == 0);
}
