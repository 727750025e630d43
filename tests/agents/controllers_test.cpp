#include "agents/controllers.h"

#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <utility>

#include "agents/pull_terms.h"

using namespace swarmex;
using namespace swarmex::agents;

namespace {

// `count` random cells of `map` made `value(k)` for the k-th (one join)
template <class Value>
void scatter(LocalMap& map, unsigned seed, int count, Value value) {
  const GridGeometry& g = map.geometry();
  std::mt19937 rng(seed);
  std::vector<CellUpdate> ups;
  for (int k = 0; k < count; ++k) {
    const int ix = static_cast<int>(rng() % g.width);  // drawn in this order (not as arguments)
    const int iy = static_cast<int>(rng() % g.height);
    ups.push_back({g.index(ix, iy), value(k)});
  }
  map.apply(ups.data(), ups.size(), nullptr);
}

}  // namespace

TEST_CASE("the motion law maps the force direction to (v, w)", "[controllers]") {
  const MotionParams m;
  const Command none = motion_law(Eigen::Vector2d::Zero(), 0.3, m);
  CHECK(none.v == Approx(0.15));
  CHECK(none.w == 0.0);
  const Command ahead = motion_law({2.0, 0.0}, 0.0, m);
  CHECK(ahead.v == Approx(0.25));
  CHECK(ahead.w == Approx(0.0).margin(1e-15));
  const Command behind = motion_law({-5.0, 0.0}, 0.0, m);
  CHECK(behind.v == Approx(0.05));  // slows, never reverses
  const Command left = motion_law({0.0, 1.0}, 0.0, m);
  CHECK(left.v == Approx(0.15));
  CHECK(left.w == Approx(0.5 * std::numbers::pi));
  // the robot frame follows the heading: facing +y, a force along +x is to the right
  const Command right = motion_law({1.0, 0.0}, std::numbers::pi / 2, m);
  CHECK(right.w == Approx(-0.5 * std::numbers::pi));
  CHECK(right.v == Approx(0.15));
}

TEST_CASE("inverse-square forces: magnitude Q/d^2, clamped at the body radius", "[controllers]") {
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  add_inverse_square(0, 0, 2, 0, 1.0, 0.06, f);  // repelled from (2, 0)
  CHECK(f.x() == Approx(-0.25));
  CHECK(f.y() == Approx(0.0).margin(1e-15));
  f.setZero();
  add_inverse_square(0, 0, 0, 0.01, 1.0, 0.06, f);  // closer than the radius
  CHECK(f.norm() == Approx(1.0 / (0.06 * 0.06)));
  f.setZero();
  add_inverse_square(0, 0, 0, 1, -3.0, 0.06, f);  // attraction
  CHECK(f.y() == Approx(3.0));
}

TEST_CASE("walls repel, robots repel, frontiers attract", "[controllers]") {
  const BeamFan fan(3, -0.5, 0.5, 2.0);  // bearings -0.5, 0, 0.5
  const double range[3] = {2.0, 0.5, 2.0};
  const std::uint8_t hit[3] = {kHitNone, kHitWall, kHitNone};
  ControlInput in;
  in.pose = {1, 1, 0};
  in.fan = &fan;
  in.range_m = range;
  in.hit = hit;
  ForceParams p;
  const Eigen::Vector2d w = wall_force(in, p);
  CHECK(w.x() == Approx(-4.0));  // 1 / 0.5^2, pointing back
  const double nx[1] = {1.0}, ny[1] = {2.0};
  in.neighbour_x = nx;
  in.neighbour_y = ny;
  in.neighbours = 1;
  CHECK(robot_force(in, p).y() == Approx(-1.0));
  LocalMap map(GridGeometry{100, 100, 0.02});
  const CellUpdate u{map.geometry().index(80, 50), kFrontier};  // at (1.61, 1.01)
  map.apply(&u, 1, nullptr);
  in.map = &map;
  const Eigen::Vector2d fr = frontier_force(in, p);
  CHECK(fr.x() > 0.0);
  CHECK(fr.norm() == Approx(1.0 / (0.61 * 0.61 + 0.01 * 0.01)).epsilon(1e-9));
  // vf-frontier turns towards a frontier on its left; vf ignores it
  const CellUpdate left{map.geometry().index(50, 95), kFrontier};
  LocalMap m2(GridGeometry{100, 100, 0.02});
  m2.apply(&left, 1, nullptr);
  in.map = &m2;
  in.neighbours = 0;
  const double open[3] = {2.0, 2.0, 2.0};
  const std::uint8_t none[3] = {kHitNone, kHitNone, kHitNone};
  in.range_m = open;
  in.hit = none;
  CHECK(FrontierForces(p, MotionParams{}).control(in).w > 0.0);
  CHECK(VirtualForces(p, MotionParams{}).control(in).w == 0.0);
}

TEST_CASE("far frontier tiles pull as their centroid; near ones and the default stay exact",
          "[controllers][frontier]") {
  // frontier cells scattered over a 20 m x 20 m map, seen from its middle
  const GridGeometry geo{1000, 1000, 0.02};
  LocalMap map(geo);
  scatter(map, 11, 20000, [](int) { return kFrontier; });
  ControlInput in;
  in.pose = {10.01, 9.37, 0.0};
  in.map = &map;
  ForceParams exact;
  const Eigen::Vector2d fe = frontier_force(in, exact);
  // a threshold beyond the map changes nothing, bit for bit
  ForceParams huge = exact;
  huge.frontier_far_m = 100.0;
  CHECK(frontier_force(in, huge) == fe);
  // the error falls as the threshold grows
  double last = 1.0;
  for (double far : {1.0, 2.0, 4.0, 8.0}) {
    ForceParams p = exact;
    p.frontier_far_m = far;
    const double rel = (frontier_force(in, p) - fe).norm() / fe.norm();
    INFO("far_m " << far << ": relative error " << rel);
    CHECK(rel < (far < 2 ? 0.05 : 2e-3));
    CHECK(rel < last);
    last = rel;
  }
  // one far tile of two cells pulls exactly as two cells at their centroid
  LocalMap two(geo);
  const CellUpdate pair[] = {{geo.index(900, 900), kFrontier}, {geo.index(903, 910), kFrontier}};
  two.apply(pair, 2, nullptr);
  in.map = &two;
  ForceParams p = exact;
  p.frontier_far_m = 1.0;
  Eigen::Vector2d want = Eigen::Vector2d::Zero();
  add_inverse_square(in.pose.x, in.pose.y, (901.5 + 0.5) * 0.02, (905 + 0.5) * 0.02, -2 * p.q_frontier,
                     p.radius_m, want);
  const Eigen::Vector2d got = frontier_force(in, p);
  CHECK(got.x() == Approx(want.x()).epsilon(1e-12));
  CHECK(got.y() == Approx(want.y()).epsilon(1e-12));
}

TEST_CASE("the frontier force, listed or walked, equals adding each cell's pull in turn, bit for bit",
          "[controllers]") {
  const GridGeometry g{300, 200, 0.02};
  LocalMap map(g);
  scatter(map, 8, 3000, [](int k) { return static_cast<std::uint8_t>(k % 3 == 0 ? kFree : kFrontier); });
  // and one frontier cell under a robot's centre: it pulls nowhere
  const CellUpdate under{g.index(100, 50), kFrontier};
  if (map.at(under.cell) == kUnknown) map.apply(&under, 1, nullptr);
  REQUIRE(map.at(under.cell) == kFrontier);
  FrontierCentres centres;
  centres.collect(map);
  REQUIRE(static_cast<std::int64_t>(centres.x.size()) == map.frontier_count());
  const ForceParams p;
  for (const Pose pose : {Pose{1.0, 1.0, 0.0}, Pose{5.5, 3.2, 1.0}, Pose{0.01, 3.99, -2.0},
                          Pose{g.center_x(100), g.center_y(50), 0.5}}) {
    ControlInput walked;
    walked.pose = pose;
    walked.map = &map;
    ControlInput listed = walked;
    listed.frontiers = &centres;
    const Eigen::Vector2d a = frontier_force(walked, p), b = frontier_force(listed, p);
    // both batch their terms (built for the machine); the reference adds
    // each cell's term as the walk meets it, in scalar code
    Eigen::Vector2d want = Eigen::Vector2d::Zero();
    map.for_each_frontier([&](double cx, double cy) {
      add_inverse_square(pose.x, pose.y, cx, cy, -p.q_frontier, p.radius_m, want);
    });
    for (const Eigen::Vector2d& got : {a, b}) {
      CHECK(got.x() == want.x());
      CHECK(got.y() == want.y());
      CHECK(std::signbit(got.x()) == std::signbit(want.x()));
      CHECK(std::signbit(got.y()) == std::signbit(want.y()));
    }
    CHECK(a.norm() > 0.0);
  }
}

TEST_CASE("the inverse-square terms built for AVX2 and for the baseline give the same bits",
          "[controllers]") {
  if (!detail::have_avx2()) {
    WARN("this processor has no AVX2: only the baseline build of the terms can run here");
    return;
  }
  // points at every scale around the robot: on it, at a subnormal squared
  // distance (from the origin, where such offsets are representable),
  // inside the body radius, at the sensor's scale, far off; both signs of
  // q; and batch lengths that leave each build's scalar tail to run
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const auto& [x, y] : {std::pair{0.0, 0.0}, std::pair{3.21, -0.87}}) {
    std::vector<double> cx, cy;
    for (const double scale : {0.0, 1e-160, 1e-9, 0.01, 0.06, 0.5, 2.0, 40.0, 1e6}) {
      for (int k = 0; k < 64; ++k) {
        cx.push_back(x + scale * unit(rng));
        cy.push_back(y + scale * unit(rng));
      }
    }
    cx.push_back(std::nextafter(x, 10.0));  // one ulp off in x only
    cy.push_back(y);
    for (const double q : {-1.0, 0.37, -2.5e-3}) {
      for (const std::size_t n : {std::size_t{1}, std::size_t{3}, std::size_t{5}, std::size_t{7}, std::size_t{255},
                                  cx.size()}) {
        std::vector<double> bx(n), by(n), ax(n), ay(n);
        detail::pull_terms_baseline(x, y, cx.data(), cy.data(), n, q, 0.06, bx.data(), by.data());
        detail::pull_terms_avx2(x, y, cx.data(), cy.data(), n, q, 0.06, ax.data(), ay.data());
        std::size_t differ = 0;
        for (std::size_t j = 0; j < n; ++j) {
          differ += std::bit_cast<std::uint64_t>(ax[j]) != std::bit_cast<std::uint64_t>(bx[j]);
          differ += std::bit_cast<std::uint64_t>(ay[j]) != std::bit_cast<std::uint64_t>(by[j]);
        }
        CHECK(differ == 0);
      }
    }
  }
  // (the cases are not trivial: the subnormal ones give finite non-zero
  // terms, and the points on the robot give +0.0)
  const double tiny[] = {1e-160}, zero[] = {0.0};
  double tx = 0.0, ty = 0.0;
  detail::pull_terms_baseline(0.0, 0.0, tiny, tiny, 1, -1.0, 0.06, &tx, &ty);
  CHECK(std::isfinite(tx));
  CHECK(tx != 0.0);
  detail::pull_terms_baseline(0.0, 0.0, zero, zero, 1, -1.0, 0.06, &tx, &ty);
  CHECK(std::bit_cast<std::uint64_t>(tx) == 0);
}
