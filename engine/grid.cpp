#include "engine/grid.h"

#include <algorithm>

namespace swarmex {

bool OccupancyGrid::disc_hits_wall(double x, double y, double radius_m) const {
  const double res = geometry_.resolution_m;
  const int x0 = geometry_.cell_x(x - radius_m);
  const int x1 = geometry_.cell_x(x + radius_m);
  const int y0 = geometry_.cell_y(y - radius_m);
  const int y1 = geometry_.cell_y(y + radius_m);
  const double r2 = radius_m * radius_m;
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      if (!is_wall(ix, iy)) continue;
      // nearest point of the cell square to the disc centre
      const double nx = std::clamp(x, ix * res, (ix + 1) * res);
      const double ny = std::clamp(y, iy * res, (iy + 1) * res);
      const double dx = x - nx;
      const double dy = y - ny;
      if (dx * dx + dy * dy < r2) return true;
    }
  }
  return false;
}

std::vector<std::uint8_t> reachable_free_cells(const OccupancyGrid& grid,
                                               const std::vector<std::int32_t>& seeds) {
  const GridGeometry& g = grid.geometry();
  std::vector<std::uint8_t> reach(static_cast<std::size_t>(g.cell_count()), 0);
  std::vector<std::int32_t> stack;
  for (std::int32_t s : seeds) {
    if (s >= 0 && s < g.cell_count() && !grid.is_wall_index(s) && !reach[s]) {
      reach[s] = 1;
      stack.push_back(s);
    }
  }
  while (!stack.empty()) {
    const std::int32_t c = stack.back();
    stack.pop_back();
    const int ix = c % g.width;
    const int iy = c / g.width;
    const int nx[4] = {ix + 1, ix - 1, ix, ix};
    const int ny[4] = {iy, iy, iy + 1, iy - 1};
    for (int k = 0; k < 4; ++k) {
      if (!g.inside(nx[k], ny[k])) continue;
      const std::int32_t n = g.index(nx[k], ny[k]);
      if (reach[n] || grid.is_wall_index(n)) continue;
      reach[n] = 1;
      stack.push_back(n);
    }
  }
  return reach;
}

}  // namespace swarmex
