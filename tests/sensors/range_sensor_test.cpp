#include "sensors/range_sensor.h"
#include "test_support.h"

#include <catch2/catch.hpp>
#include <stdexcept>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

using namespace swarmex;
using namespace swarmex::sensors;

namespace {

// a 4 m x 4 m box with walls 0.1 m thick
OccupancyGrid box() {
  OccupancyGrid g(GridGeometry{200, 200, 0.02});
  for (int i = 0; i < 200; ++i) {
    for (int t = 0; t < 5; ++t) {
      g.set_wall(i, t, true);
      g.set_wall(i, 199 - t, true);
      g.set_wall(t, i, true);
      g.set_wall(199 - t, i, true);
    }
  }
  g.refresh_clearance();
  return g;
}

RangeSensorModel model() {
  const double deg = std::numbers::pi / 180;
  return {BeamFan(35, -170 * deg, 10 * deg, 2.0), 0.06, 0.0, 0.0};
}

}  // namespace

TEST_CASE("each beam returns the analytic distance to the box walls", "[sensor]") {
  const OccupancyGrid g = box();
  const RangeSensorModel m = model();
  const Pose pose{0.75, 1.03, 0.4};
  Scan s;
  std::vector<int> scratch;
  const RandomStream r(1, 0, Purpose::range_noise);
  scan(m, g, RobotBodies{}, 0, pose, r, r, 0, s, scratch);
  for (int k = 0; k < 35; ++k) {
    const double a = pose.theta + (-170 + 10 * k) * std::numbers::pi / 180;
    const double c = std::cos(a), sn = std::sin(a);
    // inner faces at 0.1 and 3.9
    double t = 1e9;
    if (c > 0) t = std::min(t, (3.9 - pose.x) / c);
    if (c < 0) t = std::min(t, (0.1 - pose.x) / c);
    if (sn > 0) t = std::min(t, (3.9 - pose.y) / sn);
    if (sn < 0) t = std::min(t, (0.1 - pose.y) / sn);
    INFO("beam " << k);
    if (t <= 2.0) {
      CHECK(s.hit[k] == kHitWall);
      CHECK(s.range_m[k] == Approx(t).epsilon(1e-6));
    } else {
      CHECK(s.hit[k] == kHitNone);
      CHECK(s.range_m[k] == 2.0);
    }
  }
}

TEST_CASE("a beam meets another robot's body at the exact ray-circle distance", "[sensor]") {
  const OccupancyGrid g = box();
  const RangeSensorModel m = model();
  const double x[2] = {1.0, 2.0}, y[2] = {2.0, 2.03};
  SpatialIndex index;
  index.build(x, y, 2, 2.5, 4, 4);
  Scan s;
  std::vector<int> scratch;
  const RandomStream r(1, 0, Purpose::range_noise);
  scan(m, g, RobotBodies{x, y, &index, 0.06}, 0, {1.0, 2.0, 0.0}, r, r, 0, s, scratch);
  const int ahead = 17;  // bearing 0
  CHECK(s.hit[ahead] == kHitRobot);
  CHECK(s.range_m[ahead] == Approx(1.0 - std::sqrt(0.06 * 0.06 - 0.03 * 0.03)).epsilon(1e-12));
  CHECK(s.hit[ahead + 1] != kHitRobot);  // 10 degrees off passes it by
}

TEST_CASE("range noise and dropout are seeded, reproducible and of the set size", "[sensor]") {
  const OccupancyGrid g = box();
  RangeSensorModel m = model();
  m.noise_sigma_m = 0.05;
  m.dropout = 0.2;
  std::vector<int> scratch;
  auto run = [&](std::uint64_t seed, std::uint64_t tick) {
    Scan s;
    const RandomStream noise(seed, 3, Purpose::range_noise), drop(seed, 3, Purpose::beam_dropout);
    scan(m, g, RobotBodies{}, 0, {0.5, 0.5, 0.0}, noise, drop, tick, s, scratch);
    return s;
  };
  CHECK(run(7, 3).range_m == run(7, 3).range_m);
  CHECK(run(7, 3).range_m != run(8, 3).range_m);
  int dropped = 0, total = 0;
  double sum_err = 0, sum_sq = 0;
  int returns = 0;
  const Scan clean = [&] {
    RangeSensorModel c = model();
    Scan s;
    const RandomStream r(1, 0, Purpose::range_noise);
    scan(c, g, RobotBodies{}, 0, {0.5, 0.5, 0.0}, r, r, 0, s, scratch);
    return s;
  }();
  for (std::uint64_t tick = 0; tick < 400; ++tick) {
    const Scan s = run(11, tick);
    for (int k = 0; k < 35; ++k) {
      ++total;
      if (s.hit[k] == kHitDropped) {
        ++dropped;
      } else if (s.hit[k] == kHitWall && clean.range_m[k] < 1.5) {
        const double e = s.range_m[k] - clean.range_m[k];
        sum_err += e;
        sum_sq += e * e;
        ++returns;
      }
    }
  }
  CHECK(static_cast<double>(dropped) / total == Approx(0.2).margin(0.02));
  CHECK(sum_err / returns == Approx(0.0).margin(0.005));
  CHECK(std::sqrt(sum_sq / returns) == Approx(0.05).epsilon(0.1));
}

TEST_CASE("robot hits equal trying every body on every beam, in dense swarms", "[sensor]") {
  OccupancyGrid g(GridGeometry{400, 400, 0.02});
  g.refresh_clearance();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(2.5, 5.5), ang(-std::numbers::pi, std::numbers::pi);
  for (const RangeSensorModel& m : {model(), RangeSensorModel{BeamFan(12, -0.6, 0.1, 2.0), 0.06, 0, 0},
                                    RangeSensorModel{BeamFan(36, 0.0, std::numbers::pi / 18, 2.0), 0.06, 0, 0}}) {
    for (int round = 0; round < 20; ++round) {
      std::vector<double> x, y;
      for (int i = 0; i < 150; ++i) {
        x.push_back(pos(rng));
        y.push_back(pos(rng));
      }
      SpatialIndex index;
      index.build(x.data(), y.data(), 150, 2.1, 8, 8);
      const RandomStream r(1, 0, Purpose::range_noise);
      const Pose pose{x[0], y[0], ang(rng)};
      Scan s;
      std::vector<int> scratch;
      scan(m, g, RobotBodies{x.data(), y.data(), &index, 0.06}, 0, pose, r, r, 0, s, scratch);
      const double ch = std::cos(pose.theta), sh = std::sin(pose.theta);
      for (int k = 0; k < m.fan.size(); ++k) {
        double dx, dy;
        m.fan.direction(ch, sh, k, dx, dy);
        double t = std::numeric_limits<double>::infinity();
        for (int j = 1; j < 150; ++j) t = std::min(t, ray_circle(pose.x, pose.y, dx, dy, x[j], y[j], 0.06));
        bool wall = false;
        const double w = test::cast_to_wall(g, pose.x, pose.y, dx, dy, std::min(2.0, t), wall);
        const double expect = wall ? w : std::min(2.0, t);
        INFO("round " << round << " beam " << k);
        REQUIRE(s.range_m[k] == expect);
        REQUIRE(s.hit[k] == (wall ? kHitWall : (t <= 2.0 ? kHitRobot : kHitNone)));
      }
    }
  }
}

TEST_CASE("a scan refuses a grid whose walls changed after its clearance was made", "[sensor]") {
  OccupancyGrid g = box();
  const RangeSensorModel m = model();
  const RandomStream r(1, 0, Purpose::range_noise);
  Scan s;
  std::vector<int> scratch;
  g.cells()[static_cast<std::size_t>(g.geometry().index(100, 120))] = 1;  // a wall 0.4 m ahead
  CHECK_THROWS_AS(scan(m, g, RobotBodies{}, 0, {2.01, 2.01, 0.0}, r, r, 0, s, scratch), std::logic_error);
  g.set_wall(10, 10, true);
  CHECK_THROWS_AS(scan(m, g, RobotBodies{}, 0, {2.01, 2.01, 0.0}, r, r, 0, s, scratch), std::logic_error);
  g.refresh_clearance();
  scan(m, g, RobotBodies{}, 0, {2.01, 2.41 - 0.4, std::numbers::pi / 2}, r, r, 0, s, scratch);
  const int ahead = 17;  // bearing 0 (beams from -170 degrees at 10)
  CHECK(s.hit[ahead] == kHitWall);
  CHECK(s.range_m[ahead] == Approx(0.39).margin(0.011));
}

TEST_CASE("a wall in a beam's last cell reads at most the maximum range", "[sensor]") {
  // rays (found by search among 20 million) whose last cell, 2 m on, the
  // exact traversal enters at 2 m plus an ulp: a wall there must read 2.0,
  // not past the range (where the wall force and the map tell it apart)
  struct Case {
    double x, y, theta;
    int end_ix, end_iy;
  };
  for (const Case c : {Case{8.5415756244926229, 9.2709879369127179, 3.9771184083818834, 359, 389},
                       Case{14.875377452101556, 5.794029292654403, 2.0803026174370105, 694, 377}}) {
    OccupancyGrid g(GridGeometry{1000, 1000, 0.02});
    g.set_wall(c.end_ix, c.end_iy, true);
    g.refresh_clearance();
    const RangeSensorModel m = model();
    const RandomStream r(1, 0, Purpose::range_noise);
    Scan s;
    std::vector<int> scratch;
    scan(m, g, RobotBodies{}, 0, {c.x, c.y, c.theta}, r, r, 0, s, scratch);
    const int ahead = 17;  // bearing 0
    INFO("end cell " << c.end_ix << ", " << c.end_iy);
    REQUIRE(s.end[ahead].ix == c.end_ix);
    REQUIRE(s.end[ahead].iy == c.end_iy);
    CHECK(s.hit[ahead] == kHitWall);
    CHECK(s.range_m[ahead] <= 2.0);
    CHECK(s.range_m[ahead] > 2.0 - 1e-9);
  }
}
