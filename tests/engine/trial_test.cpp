#include "engine/trial.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "engine/error.h"
#include "engine/parallel.h"

using namespace swarmex;

namespace {

World world_of(const std::vector<std::string>& sets) {
  return prepare_world(parse_scenario("", "test", sets));
}

// a square enclosure of `inner` metres of free space inside 0.1 m walls
OccupancyGrid enclosure(double world_m, double inner_m) {
  const int n = static_cast<int>(std::lround(world_m / 0.02));
  OccupancyGrid g(GridGeometry{n, n, 0.02});
  const double lo = (world_m - inner_m) / 2, hi = lo + inner_m;
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      const double x = (ix + 0.5) * 0.02, y = (iy + 0.5) * 0.02;
      g.set_wall(ix, iy, x < lo || x > hi || y < lo || y > hi);
    }
  }
  return g;
}

}  // namespace

TEST_CASE("coverage statistics: thresholds and the 40 s exploration rate", "[trial][metrics]") {
  std::vector<double> c;
  for (int k = 0; k <= 2000; ++k) c.push_back(std::min(1.0, 0.01 * k * 0.05));  // 1 pp/s
  TrialSummary s;
  summarise_coverage(c, 0.05, s);
  CHECK(s.rate40 == Approx(1.0).epsilon(1e-9));
  CHECK(s.t50_s == Approx(50.0));
  CHECK(s.t90_s == Approx(90.0));
  CHECK(s.t99_s == Approx(99.0));
  CHECK(s.final_coverage == 1.0);
  std::vector<double> flat(100, 0.2);
  summarise_coverage(flat, 0.05, s);
  CHECK(std::isnan(s.t50_s));
  CHECK(s.rate40 == Approx(0.0).margin(1e-12));
}

TEST_CASE("a trial stops when the map is explored, with its reason", "[trial][stop]") {
  const World w = world_of({"map=square", "world_size_m=3", "robots=2",
                            "stop.explored_fraction=0.9"});
  const TrialResult r = run_trial(w, 1);
  CHECK(r.summary.stop_reason == StopReason::explored);
  CHECK(r.summary.final_coverage >= 0.9);
  CHECK(r.summary.stop_time_s < 600.0);
  CHECK(r.summary.t90_s == Approx(r.summary.stop_time_s));
  // coverage only rises and never passes 100%
  for (std::size_t k = 1; k < r.coverage.size(); ++k) REQUIRE(r.coverage[k] >= r.coverage[k - 1]);
  CHECK(r.coverage.back() <= 1.0);
}

TEST_CASE("a trial stops when every robot has settled", "[trial][stop]") {
  Spec spec = parse_scenario("", "test",
                             {"world_size_m=1", "robots=1", "start.x_m=0.5", "start.y_m=0.5",
                              "start.jitter_m=0", "stop.when_explored=false"});
  const World w = prepare_world(spec, enclosure(1.0, 0.4), "box");
  const TrialResult r = run_trial(w, 3);
  CHECK(r.summary.stop_reason == StopReason::settled);
  CHECK(r.summary.stop_time_s == Approx(20.0));
  CHECK(r.summary.settle_time_s == Approx(20.0));
}

TEST_CASE("a trial stops at its time limit", "[trial][stop]") {
  const World w = world_of({"time_limit_s=5", "stop.when_explored=false", "stop.when_settled=false"});
  const TrialResult r = run_trial(w, 1);
  CHECK(r.summary.stop_reason == StopReason::time_limit);
  CHECK(r.summary.stop_time_s == Approx(5.0));
  CHECK(r.coverage.size() == 101);
  CHECK(std::isnan(r.summary.settle_time_s));
  // each robot took a control step every 0.1 to 0.3 s
  CHECK(r.summary.control_steps >= 10 * 17);
  CHECK(r.summary.control_steps <= 10 * 51);
}

TEST_CASE("a robot that cannot turn stalls at the wall: every stalled move is a collision",
          "[trial][collisions]") {
  Spec spec = parse_scenario("", "test",
                             {"map=square", "world_size_m=3", "robots=1", "robot.k_rot=0",
                              "start.heading_deg=0", "start.jitter_deg=0", "start.x_m=1.5",
                              "start.y_m=1.5", "stop.when_explored=false", "stop.when_settled=false",
                              "time_limit_s=60"});
  const World w = prepare_world(spec);
  const TrialResult r = run_trial(w, 1);
  CHECK(r.summary.bumps == 1);
  CHECK(r.summary.collisions > 100);
  CHECK(r.robot_collisions[0] == r.summary.collisions);
  const Pose p = r.final_poses[0];
  // stopped short of the 0.1 m boundary wall at x = 2.9
  CHECK(p.x <= 2.9 - 0.06);
  CHECK(p.x > 2.9 - 0.06 - 0.0126);
}

TEST_CASE("different seeds give different trials, the same seed the same", "[trial]") {
  const World w = world_of({"time_limit_s=20", "robots=3"});
  const TrialResult a = run_trial(w, 1), b = run_trial(w, 1), c = run_trial(w, 2);
  CHECK(a.summary.digest == b.summary.digest);
  CHECK(a.coverage == b.coverage);
  CHECK(a.summary.digest != c.summary.digest);
}

TEST_CASE("range sharing counts messages and bytes, global sharing one map", "[trial][sharing]") {
  const World none = world_of({"time_limit_s=20", "stop.when_settled=false"});
  const World range = world_of({"time_limit_s=20", "sharing.mode=range", "sharing.range_m=3"});
  const World global = world_of({"time_limit_s=20", "sharing.mode=global"});
  const TrialResult rn = run_trial(none, 1), rr = run_trial(range, 1), rg = run_trial(global, 1);
  CHECK(rn.summary.messages == 0);
  CHECK(rr.summary.messages > 0);
  CHECK(rr.summary.bytes > rr.summary.messages * 8);
  CHECK(rg.summary.messages == rg.summary.control_steps);
  CHECK(rn.summary.digest != rr.summary.digest);
}

TEST_CASE("range sharing's radio: a bound past the swarm changes nothing, total loss is no sharing",
          "[trial][sharing][radio]") {
  const std::vector<std::string> base = {"time_limit_s=30", "robots=10", "stop.when_settled=false",
                                         "start.spacing_m=0.25"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), base.begin(), base.end());
    return run_trial(world_of(extra), 3);
  };
  const TrialResult all = with({"sharing.mode=range"});
  // (9 others: the bound is taken, and keeps everyone)
  const TrialResult bound = with({"sharing.mode=range", "sharing.max_partners=9"});
  CHECK(bound.summary.digest == all.summary.digest);
  CHECK(bound.summary.messages == all.summary.messages);
  const TrialResult none = with({"sharing.mode=none"});
  const TrialResult lost = with({"sharing.mode=range", "sharing.loss=1"});
  CHECK(lost.summary.digest == none.summary.digest);
  CHECK(lost.coverage == none.coverage);
  CHECK(lost.summary.messages == 0);
  // one partner a step: at most one message a control step, fewer bytes
  const TrialResult one = with({"sharing.mode=range", "sharing.max_partners=1"});
  CHECK(one.summary.messages > 0);
  CHECK(one.summary.messages <= one.summary.control_steps);
  CHECK(one.summary.messages < all.summary.messages);
  CHECK(one.summary.bytes < all.summary.bytes);
  CHECK(one.summary.digest != all.summary.digest);
  const TrialResult half = with({"sharing.mode=range", "sharing.loss=0.5"});
  CHECK(half.summary.messages > all.summary.messages / 4);
  CHECK(half.summary.messages < 3 * all.summary.messages / 4);
}

TEST_CASE("the 1, 2, 5 and 10 robot starts are prefixes of one list", "[trial][start]") {
  const World ten = world_of({"robots=10"});
  for (int n : {1, 2, 5}) {
    const World w = world_of({"robots=" + std::to_string(n)});
    REQUIRE(static_cast<int>(w.start.size()) == n);
    for (int i = 0; i < n; ++i) {
      CHECK(w.start[i].x == ten.start[i].x);
      CHECK(w.start[i].y == ten.start[i].y);
    }
  }
  // clustered in the bottom-left corner, clear of each other
  for (const Pose& p : ten.start) {
    CHECK(p.x < 1.5);
    CHECK(p.y < 1.5);
  }
}

TEST_CASE("a scattered start: random points in the start area, clear of walls and each other, "
          "prefixes of one list drawn from map_seed", "[trial][start]") {
  const std::vector<std::string> area = {"map=rooms", "world_size_m=20", "start.mode=scatter", "start.x_m=2",
                                         "start.y_m=3", "start.width_m=12", "start.height_m=8",
                                         "start.spacing_m=0.5"};
  const auto with = [&](std::vector<std::string> more) {
    more.insert(more.begin(), area.begin(), area.end());
    return world_of(more);
  };
  const World w = with({"robots=200"});
  REQUIRE(w.start.size() == 200);
  const double clear = w.spec.robot_radius_m + w.spec.start_jitter_m * std::numbers::sqrt2;
  double min_x = 1e9, max_x = 0, min_y = 1e9, max_y = 0;
  for (std::size_t i = 0; i < w.start.size(); ++i) {
    const Pose& p = w.start[i];
    CHECK_FALSE(w.grid.disc_hits_wall(p.x, p.y, clear));
    CHECK(p.theta == Approx(w.spec.start_heading_deg * std::numbers::pi / 180.0));
    for (std::size_t j = 0; j < i; ++j) CHECK(std::hypot(p.x - w.start[j].x, p.y - w.start[j].y) >= 0.5);
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  // inside the area, and spread over it (not clustered in its corner)
  CHECK(min_x >= 2.0);
  CHECK(max_x <= 14.0);
  CHECK(min_y >= 3.0);
  CHECK(max_y <= 11.0);
  CHECK(max_x - min_x > 10.0);
  CHECK(max_y - min_y > 6.0);
  // fewer robots: a prefix; another map seed: other points (and another map)
  const World fifty = with({"robots=50"});
  REQUIRE(fifty.start.size() == 50);
  for (int i = 0; i < 50; ++i) {
    CHECK(fifty.start[i].x == w.start[i].x);
    CHECK(fifty.start[i].y == w.start[i].y);
  }
  CHECK(with({"robots=50", "map_seed=2"}).start[0].x != fifty.start[0].x);
  // the whole world by default, from the corner
  const World whole = world_of({"map=square", "world_size_m=10", "robots=100", "start.mode=scatter"});
  double far = 0, right = 0, top = 0;
  for (const Pose& p : whole.start) {
    far = std::max(far, std::min(p.x, p.y));
    right = std::max(right, p.x);
    top = std::max(top, p.y);
  }
  CHECK(far > 5.0);
  CHECK(right > 9.0);
  CHECK(top > 9.0);
  // near the densest a random packing reaches: still spacing_m apart, all pairs
  const World dense = world_of({"map=square", "world_size_m=10", "robots=250", "start.mode=scatter",
                                "start.x_m=2", "start.y_m=2", "start.width_m=6", "start.height_m=6"});
  REQUIRE(dense.start.size() == 250);
  int close = 0;
  for (std::size_t i = 0; i < dense.start.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      close += std::hypot(dense.start[i].x - dense.start[j].x, dense.start[i].y - dense.start[j].y) < 0.3;
    }
  }
  CHECK(close == 0);
  // an area too small for the swarm
  CHECK_THROWS_AS(with({"robots=2000"}), InputError);
  // a trial from a scattered start runs, and differs from one from the lattice
  const TrialResult scattered = run_trial(
      world_of({"robots=10", "start.mode=scatter", "time_limit_s=5", "stop.when_explored=false"}), 1);
  const TrialResult lattice = run_trial(world_of({"robots=10", "time_limit_s=5", "stop.when_explored=false"}), 1);
  CHECK(scattered.summary.digest != lattice.summary.digest);
}

TEST_CASE("rate40 holds the final coverage when a trial stops before 40 s", "[trial][metrics]") {
  std::vector<double> c;
  for (int k = 0; k <= 200; ++k) c.push_back(0.001 * k);  // 2 pp/s for 10 s, then it stops
  TrialSummary held, full;
  summarise_coverage(c, 0.05, held);
  while (c.size() <= 800) c.push_back(c.back());
  summarise_coverage(c, 0.05, full);
  CHECK(held.rate40 == Approx(full.rate40).epsilon(1e-12));
  CHECK(held.rate40 < 2.0);
}

TEST_CASE("two robots driving into each other both stall", "[trial][collisions]") {
  Spec spec = parse_scenario("", "test",
                             {"map=square", "world_size_m=3", "robots=2", "robot.k_rot=0",
                              "start.heading_deg=0", "start.jitter_deg=0", "start.jitter_m=0",
                              "start.x_m=1.2", "start.y_m=1.5", "start.spacing_m=0.6",
                              "stop.when_explored=false", "stop.when_settled=false",
                              "time_limit_s=20"});
  World w = prepare_world(spec);
  REQUIRE(w.start[1].x == Approx(1.8));
  w.start[1].theta = std::numbers::pi;  // face each other
  const TrialResult r = run_trial(w, 1);
  CHECK(r.robot_collisions[0] > 0);
  CHECK(r.robot_collisions[1] > 0);
  const double gap = r.final_poses[1].x - r.final_poses[0].x;
  CHECK(gap >= 0.12);         // never overlapping
  CHECK(gap < 0.12 + 0.03);   // stopped on contact
}

TEST_CASE("the profile gives every phase its time, fused loops included, within the trial's wall time",
          "[trial][profile]") {
  for (const char* mode : {"none", "range", "global"}) {
    INFO(mode);
    const World w = world_of({"robots=40", "controller=\"vf-frontier\"", "time_limit_s=10",
                              std::string("sharing.mode=\"") + mode + "\""});
    TrialOptions opt;
    opt.grain = 1;  // force parallel loops
    const TrialResult r = with_threads(2, [&] { return run_trial(w, 1, opt); });
    const auto& s = r.profile.seconds;
    double sum = 0;
    for (double v : s) {
      CHECK(v >= 0.0);
      sum += v;
    }
    // sense, map and control run fused without sharing: each still gets a share
    CHECK(s[kSense] > 0.0);
    CHECK(s[kMap] > 0.0);
    CHECK(s[kControl] > 0.0);
    if (std::string(mode) == "range") CHECK(s[kShare] > 0.0);
    CHECK(sum <= r.wall_seconds * 1.0001 + 1e-6);
    // the world's bytes count a byte of ground truth and one of clearance a
    // cell, a byte of reachability and two of coverage counts
    const double cells = static_cast<double>(w.grid.cells().size());
    CHECK(r.profile.world_bytes >= 5 * cells);
    CHECK(r.profile.world_bytes < 6 * cells);
  }
}

TEST_CASE("the coverage a trial counts step by step is that of its robots' joined map at the end",
          "[trial][metrics]") {
  // with range sharing the merges' new walls are counted only where a noisy
  // sensor can put a wall on a reachable cell; every mode, exact and noisy
  for (const char* mode : {"none", "range", "global"}) {
    for (const char* noise : {"0.0", "0.03"}) {
      INFO("sharing " << mode << ", noise " << noise);
      const World w = world_of({"map=caves", "world_size_m=6", "robots=12", "time_limit_s=40",
                                "stop.when_explored=false", std::string("sharing.mode=") + mode,
                                "sharing.range_m=1.5", std::string("sensor.noise_sigma_m=") + noise});
      const TrialResult r = run_trial(w, 5);
      std::int64_t covered = 0, walls_on_reachable = 0;
      for (std::size_t c = 0; c < r.combined_map.size(); ++c) {
        if (!w.reachable[c]) continue;
        covered += r.combined_map[c] == kFree || r.combined_map[c] == kFrontier;
        walls_on_reachable += r.combined_map[c] == kWall;
      }
      CHECK(std::llround(r.coverage.back() * static_cast<double>(w.reachable_free)) == covered);
      // (noise does put walls on reachable cells, and an exact sensor does not)
      CHECK((walls_on_reachable > 0) == (std::string(noise) != "0.0"));
    }
  }
}
