#pragma once
// Exact grid traversal (Amanatides & Woo 1987) in world units, shared by the
// range sensor (against the ground truth) and the local map update (against a
// robot's own map). Both call it with the same origin and direction, so both
// see the same cells at bitwise the same entry distances.

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "engine/grid.h"

namespace swarmex {

/// Visits, in order, every cell the ray origin + t * (dx, dy) enters for
/// 0 <= t <= max_t ((dx, dy) a unit vector, t in metres). The visitor is
/// called as visit(cell, t_enter) with cell = -1 for a cell outside the grid,
/// and returns false to stop. Traversal also stops after an outside cell.
/// Ties (the ray crosses a cell corner exactly) step in x first.
template <class Visit>
inline void traverse_ray(const GridGeometry& g, double ox, double oy, double dx, double dy,
                         double max_t, Visit&& visit) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const double res = g.resolution_m;
  int ix = g.cell_x(ox);
  int iy = g.cell_y(oy);
  const int step_x = dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0);
  const int step_y = dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0);
  double t_max_x = step_x > 0 ? ((ix + 1) * res - ox) / dx : (step_x < 0 ? (ix * res - ox) / dx : inf);
  double t_max_y = step_y > 0 ? ((iy + 1) * res - oy) / dy : (step_y < 0 ? (iy * res - oy) / dy : inf);
  const double t_delta_x = step_x != 0 ? res / std::fabs(dx) : inf;
  const double t_delta_y = step_y != 0 ? res / std::fabs(dy) : inf;
  double t = 0.0;
  for (;;) {
    const bool in = g.inside(ix, iy);
    const std::int32_t cell = in ? g.index(ix, iy) : std::int32_t{-1};
    bool go;
    if constexpr (std::is_invocable_v<Visit&, std::int32_t, double, int, int>) {
      go = visit(cell, t, ix, iy);
    } else {
      go = visit(cell, t);
    }
    if (!go || !in) return;
    if (t_max_x <= t_max_y) {
      t = t_max_x;
      ix += step_x;
      t_max_x += t_delta_x;
    } else {
      t = t_max_y;
      iy += step_y;
      t_max_y += t_delta_y;
    }
    if (t > max_t) return;
  }
}

}  // namespace swarmex
