#include "engine/raycast.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <array>
#include <numbers>
#include <random>
#include <vector>

#include "sensors/range_sensor.h"
#include "test_support.h"

using namespace swarmex;

namespace {

// a 4 m x 4 m arena at 0.02 m with walls beyond x >= 3 m
OccupancyGrid wall_at_x3() {
  OccupancyGrid g(GridGeometry{200, 200, 0.02});
  for (int iy = 0; iy < 200; ++iy) {
    for (int ix = 150; ix < 200; ++ix) g.set_wall(ix, iy, true);
  }
  return g;
}

}  // namespace

TEST_CASE("traverse_ray visits a 4-connected chain of cells in order", "[raycast]") {
  const GridGeometry g{50, 50, 0.1};
  std::vector<std::int32_t> cells;
  std::vector<double> ts;
  test::traverse_ray(g, 0.05, 0.05, std::cos(0.3), std::sin(0.3), 2.0, [&](std::int32_t c, double t) {
    cells.push_back(c);
    ts.push_back(t);
    return true;
  });
  REQUIRE(cells.front() == 0);
  REQUIRE(ts.front() == 0.0);
  for (std::size_t k = 1; k < cells.size(); ++k) {
    const int dx = std::abs(cells[k] % 50 - cells[k - 1] % 50);
    const int dy = std::abs(cells[k] / 50 - cells[k - 1] / 50);
    CHECK(dx + dy == 1);
    CHECK(ts[k] >= ts[k - 1]);
  }
  CHECK(ts.back() <= 2.0);
  // entry distances match the analytic crossings of the cell boundaries, to
  // the rounding of the ray's direction (GridRay::kDirBits)
  for (std::size_t k = 1; k < cells.size(); ++k) {
    const bool x_step = cells[k] % 50 != cells[k - 1] % 50;
    const double expect = x_step ? ((cells[k] % 50) * 0.1 - 0.05) / std::cos(0.3)
                                 : ((cells[k] / 50) * 0.1 - 0.05) / std::sin(0.3);
    CHECK(ts[k] == Approx(expect).epsilon(1e-6));
  }
}

TEST_CASE("a beam stops at the first wall cell at the analytic distance", "[raycast]") {
  const OccupancyGrid grid = wall_at_x3();
  const double ox = 1.01, oy = 2.01;
  for (double deg : {0.0, 10.0, 25.0, -40.0, 30.0, -35.0}) {
    const double a = deg * std::numbers::pi / 180;
    bool hit = false;
    const double d = test::cast_to_wall(grid, ox, oy, std::cos(a), std::sin(a), 10.0, hit);
    REQUIRE(hit);
    CHECK(d == Approx((3.0 - ox) / std::cos(a)).epsilon(1e-6));
  }
  bool hit = true;
  const double d = test::cast_to_wall(grid, ox, oy, std::cos(0.2), std::sin(0.2), 1.0, hit);
  CHECK_FALSE(hit);
  CHECK(d == 1.0);
}

TEST_CASE("outside the grid counts as wall", "[raycast]") {
  const OccupancyGrid grid(GridGeometry{100, 100, 0.02});
  bool hit = false;
  const double d = test::cast_to_wall(grid, 0.5, 1.0, -1.0, 0.0, 5.0, hit);
  CHECK(hit);
  CHECK(d == Approx(0.5).epsilon(1e-12));
}

TEST_CASE("ray-circle intersection is exact", "[raycast]") {
  // circle of radius 0.06 centred 1 m ahead, ray offset sideways by 0.03
  const double t = sensors::ray_circle(0, 0.03, 1, 0, 1.0, 0.0, 0.06);
  CHECK(t == Approx(1.0 - std::sqrt(0.06 * 0.06 - 0.03 * 0.03)).epsilon(1e-12));
  CHECK(std::isinf(sensors::ray_circle(0, 0.07, 1, 0, 1.0, 0.0, 0.06)));  // passes by
  CHECK(std::isinf(sensors::ray_circle(0, 0, -1, 0, 1.0, 0.0, 0.06)));    // behind
}

TEST_CASE("a ray that leaps over blocks enters bitwise the cells and distances of one that steps", "[raycast]") {
  const GridGeometry g{400, 400, 0.02};
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  long leaps = 0, ends_inside = 0;
  for (int it = 0; it < 20000; ++it) {
    double a = 2 * std::numbers::pi * u(rng);
    double dx = std::cos(a), dy = std::sin(a);
    if (it % 7 == 0) {  // along an axis, and from a cell's edge or corner
      dx = std::round(dx);
      dy = dx != 0.0 ? 0.0 : std::copysign(1.0, dy);
    }
    const double ox = it % 5 == 0 ? 0.02 * (100 + it % 13) : 2 + 4 * u(rng);
    const double oy = it % 5 == 0 ? 0.02 * (100 + it % 11) : 2 + 4 * u(rng);
    const double limit = 2.0 * u(rng);
    const GridRay::Origin o = GridRay::origin(g, ox, oy);
    const GridRay::Dir d = GridRay::dir(dx, dy);
    // the cells and entry distances by steps alone
    std::vector<std::array<double, 3>> path;
    GridRay r(g, o, d, limit);
    do {
      path.push_back({static_cast<double>(r.ix()), static_cast<double>(r.iy()), r.t()});
    } while (r.step());
    REQUIRE(path.back()[2] <= limit);
    // random leaps and steps land on cells of the path, in order, at the
    // same distances, and end in its last cell
    GridRay q(g, o, d, limit);
    std::size_t at = 0;
    for (bool go = true; go;) {
      while (at < path.size() && (path[at][0] != q.ix() || path[at][1] != q.iy())) ++at;
      REQUIRE(at < path.size());
      REQUIRE(path[at][2] == q.t());
      const bool leap = rng() % 2 == 0;
      const int ahead_x = static_cast<int>(rng() % 9), ahead_y = static_cast<int>(rng() % 9);
      leaps += leap;
      const std::size_t was = at;
      go = leap ? q.leap(ahead_x, ahead_y) : q.step();
      ends_inside += !go && (q.ix() != path[was][0] || q.iy() != path[was][1]);
    }
    REQUIRE((q.ix() == path.back()[0] && q.iy() == path.back()[1] && q.t() == path.back()[2]));
    // a ray to the path's end cell steps along the same path
    GridRay e(g, o, d, static_cast<int>(path.back()[0]), static_cast<int>(path.back()[1]));
    for (std::size_t k = 0;; ++k) {
      REQUIRE((e.ix() == path[k][0] && e.iy() == path[k][1]));
      if (e.at_end()) {
        REQUIRE(k + 1 == path.size());
        break;
      }
      REQUIRE(e.step());
    }
  }
  CHECK(leaps > 50000);
  CHECK(ends_inside > 1000);  // leaps that the ray's end cut short
}
