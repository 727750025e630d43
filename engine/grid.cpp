#include "engine/grid.h"

#include <algorithm>

namespace swarmex {

bool OccupancyGrid::disc_hits_wall(double x, double y, double radius_m) const {
  const double res = geometry_.resolution_m;
  const int x0 = geometry_.cell_x(x - radius_m);
  const int x1 = geometry_.cell_x(x + radius_m);
  const int y0 = geometry_.cell_y(y - radius_m);
  const int y1 = geometry_.cell_y(y + radius_m);
  // most discs have no wall in their square of cells at all: that is told
  // by OR-ing its bytes, without a branch a cell
  if (geometry_.inside(x0, y0) && geometry_.inside(x1, y1)) {
    unsigned any = 0;
    for (int iy = y0; iy <= y1; ++iy) {
      const std::uint8_t* row = wall_.data() + geometry_.index(x0, iy);
      for (int k = 0; k <= x1 - x0; ++k) any |= row[k];
    }
    if (any == 0) return false;
  }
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

void OccupancyGrid::refresh_clearance() {
  const int w = geometry_.width, h = geometry_.height;
  clearance_ = big_vector<std::uint8_t>(wall_.size(), 0);
  std::uint8_t* d = clearance_.data();
  // two passes of the chessboard distance transform, the edge counting as
  // wall: the first takes the neighbours below and to the left, the second
  // those above and to the right (Rosenfeld & Pfaltz 1966)
  const auto at = [&](int ix, int iy) -> int { return geometry_.inside(ix, iy) ? d[geometry_.index(ix, iy)] : 0; };
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      const std::int32_t c = geometry_.index(ix, iy);
      if (wall_[c] != 0) continue;
      const int m = std::min({at(ix - 1, iy), at(ix - 1, iy - 1), at(ix, iy - 1), at(ix + 1, iy - 1)});
      d[c] = static_cast<std::uint8_t>(std::min(m + 1, 255));
    }
  }
  for (int iy = h - 1; iy >= 0; --iy) {
    for (int ix = w - 1; ix >= 0; --ix) {
      const std::int32_t c = geometry_.index(ix, iy);
      if (wall_[c] != 0) continue;
      const int m = std::min({at(ix + 1, iy), at(ix + 1, iy + 1), at(ix, iy + 1), at(ix - 1, iy + 1)});
      d[c] = static_cast<std::uint8_t>(std::min<int>(d[c], m + 1));
    }
  }
}

std::vector<std::uint8_t> reachable_free_cells(const OccupancyGrid& grid,
                                               const std::vector<std::int32_t>& seeds) {
  const GridGeometry& g = grid.geometry();
  // 0 free, 1 wall, then 2 reached: a scanline fill from each seed
  std::vector<std::uint8_t> reach;
  reserve_big(reach, grid.cells().size());
  reach.assign(grid.cells().begin(), grid.cells().end());
  for (std::int32_t s : seeds) {
    if (s >= 0 && s < g.cell_count()) flood_fill(reach, g, s, 0, 2, [](std::int32_t) {});
  }
  for (std::uint8_t& c : reach) c = c == 2 ? 1 : 0;
  return reach;
}

}  // namespace swarmex
