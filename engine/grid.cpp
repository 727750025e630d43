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
  const std::uint8_t* wall = wall_.data();
  // two passes of the chessboard distance transform, the edge counting as
  // wall: the first takes the neighbours below and to the left, the second
  // those above and to the right (Rosenfeld & Pfaltz 1966). A row at a
  // time: the least of the three neighbours in the row passed (`near`,
  // from a copy of that row with a wall cell at each end), then along the
  // row, the cell passed in it kept in a register
  std::vector<std::uint8_t> edged(static_cast<std::size_t>(w) + 2, 0), near(static_cast<std::size_t>(w));
  const auto take_row = [&](const std::uint8_t* row) {
    if (row == nullptr) {
      std::fill(near.begin(), near.end(), 0);
      return;
    }
    std::copy(row, row + w, edged.begin() + 1);
    for (int ix = 0; ix < w; ++ix) near[ix] = std::min({edged[ix], edged[ix + 1], edged[ix + 2]});
  };
  for (int iy = 0; iy < h; ++iy) {
    std::uint8_t* row = d + static_cast<std::size_t>(iy) * w;
    const std::uint8_t* walls = wall + static_cast<std::size_t>(iy) * w;
    take_row(iy > 0 ? row - w : nullptr);
    int left = 0;
    for (int ix = 0; ix < w; ++ix) {
      left = walls[ix] != 0 ? 0 : std::min(std::min<int>(left, near[ix]) + 1, 255);
      row[ix] = static_cast<std::uint8_t>(left);
    }
  }
  for (int iy = h - 1; iy >= 0; --iy) {
    std::uint8_t* row = d + static_cast<std::size_t>(iy) * w;
    const std::uint8_t* walls = wall + static_cast<std::size_t>(iy) * w;
    take_row(iy + 1 < h ? row + w : nullptr);
    int right = 0;
    for (int ix = w - 1; ix >= 0; --ix) {
      right = walls[ix] != 0 ? 0 : std::min<int>(row[ix], std::min<int>(right, near[ix]) + 1);
      row[ix] = static_cast<std::uint8_t>(right);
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
