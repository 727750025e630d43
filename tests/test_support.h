#pragma once
// Small helpers several test files share.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "engine/error.h"
#include "engine/grid.h"
#include "engine/raycast.h"

namespace swarmex::test {

/// The InputError that f() raises; fails the test when it raises none.
template <class F>
InputError input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  FAIL("no InputError raised");
  throw;
}

/// Fraction of a grid's cells that are walls.
inline double wall_fraction(const OccupancyGrid& g) {
  double walls = 0;
  for (auto c : g.cells()) walls += c;
  return walls / static_cast<double>(g.cells().size());
}

/// Visits, in order, every cell the ray origin + t * (dx, dy) enters for
/// 0 <= t <= max_t ((dx, dy) a unit vector, t in metres), as a GridRay walks
/// it. The visitor is called as visit(cell, t_enter) or visit(cell, t_enter,
/// ix, iy) with cell = -1 for a cell outside the grid, and returns false to
/// stop. Traversal also stops after an outside cell.
template <class Visit>
void traverse_ray(const GridGeometry& g, double ox, double oy, double dx, double dy, double max_t,
                  Visit&& visit) {
  GridRay ray(g, GridRay::origin(g, ox, oy), GridRay::dir(dx, dy), max_t);
  for (;;) {
    const int ix = ray.ix(), iy = ray.iy();
    const bool in = g.inside(ix, iy);
    const std::int32_t cell = in ? g.index(ix, iy) : std::int32_t{-1};
    bool go;
    if constexpr (std::is_invocable_v<Visit&, std::int32_t, double, int, int>) {
      go = visit(cell, ray.t(), ix, iy);
    } else {
      go = visit(cell, ray.t());
    }
    if (!go || !in || !ray.step()) return;
  }
}

/// Steps `ray` until it ends, or has entered a cell outside the grid.
inline void run_ray(const GridGeometry& g, GridRay& ray) {
  while (g.inside(ray.ix(), ray.iy()) && ray.step()) {
  }
}

/// The sensor's oracle: the distance along a unit ray to the first wall cell
/// (or the grid's edge), cell by cell with traverse_ray, or max_t when none
/// is met within max_t.
inline double cast_to_wall(const OccupancyGrid& grid, double ox, double oy, double dx, double dy, double max_t,
                           bool& hit) {
  const std::vector<std::uint8_t>& wall = grid.cells();
  double result = max_t;
  hit = false;
  traverse_ray(grid.geometry(), ox, oy, dx, dy, max_t, [&](std::int32_t cell, double t) {
    if (cell < 0 || wall[cell] != 0) {
      result = std::min(t, max_t);  // (t may round an ulp past the end)
      hit = true;
      return false;
    }
    return true;
  });
  return result;
}

}  // namespace swarmex::test
