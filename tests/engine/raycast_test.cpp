#include "engine/raycast.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "sensors/range_sensor.h"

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
  traverse_ray(g, 0.05, 0.05, std::cos(0.3), std::sin(0.3), 2.0, [&](std::int32_t c, double t) {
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
    const double d = sensors::cast_to_wall(grid, ox, oy, std::cos(a), std::sin(a), 10.0, hit);
    REQUIRE(hit);
    CHECK(d == Approx((3.0 - ox) / std::cos(a)).epsilon(1e-6));
  }
  bool hit = true;
  const double d = sensors::cast_to_wall(grid, ox, oy, std::cos(0.2), std::sin(0.2), 1.0, hit);
  CHECK_FALSE(hit);
  CHECK(d == 1.0);
}

TEST_CASE("outside the grid counts as wall", "[raycast]") {
  const OccupancyGrid grid(GridGeometry{100, 100, 0.02});
  bool hit = false;
  const double d = sensors::cast_to_wall(grid, 0.5, 1.0, -1.0, 0.0, 5.0, hit);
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
