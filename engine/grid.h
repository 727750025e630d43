#pragma once
// Grid geometry and the ground-truth occupancy grid.
// World frame: origin at the bottom-left corner, x right, y up; row 0 of a
// grid is the bottom of the world (an image's first row is the top).

#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/big_vector.h"

namespace swarmex {

/// Shape of a square-celled grid laid over the world.
struct GridGeometry {
  int width = 0;              ///< cells along x
  int height = 0;             ///< cells along y
  double resolution_m = 0.02; ///< cell edge length

  [[nodiscard]] std::int64_t cell_count() const {
    return static_cast<std::int64_t>(width) * height;
  }
  [[nodiscard]] bool inside(int ix, int iy) const {
    return ix >= 0 && iy >= 0 && ix < width && iy < height;
  }
  [[nodiscard]] std::int32_t index(int ix, int iy) const { return iy * width + ix; }
  [[nodiscard]] int cell_x(double x_m) const {
    return static_cast<int>(std::floor(x_m / resolution_m));
  }
  [[nodiscard]] int cell_y(double y_m) const {
    return static_cast<int>(std::floor(y_m / resolution_m));
  }
  [[nodiscard]] double center_x(int ix) const { return (ix + 0.5) * resolution_m; }
  [[nodiscard]] double center_y(int iy) const { return (iy + 0.5) * resolution_m; }
  [[nodiscard]] double width_m() const { return width * resolution_m; }
  [[nodiscard]] double height_m() const { return height * resolution_m; }
  bool operator==(const GridGeometry&) const = default;
};

/// The ground truth: which cells are walls. Outside the grid counts as wall.
class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  explicit OccupancyGrid(GridGeometry geometry)
      : geometry_(geometry), wall_(big_vector<std::uint8_t>(static_cast<std::size_t>(geometry.cell_count()), 0)) {}

  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] bool is_wall(int ix, int iy) const {
    return !geometry_.inside(ix, iy) || wall_[geometry_.index(ix, iy)] != 0;
  }
  [[nodiscard]] bool is_wall_index(std::int32_t cell) const { return wall_[cell] != 0; }
  void set_wall(int ix, int iy, bool wall) {
    wall_[geometry_.index(ix, iy)] = wall ? 1 : 0;
    clearance_.clear();
  }

  /// One byte a cell, row-major from the bottom row: 1 wall, 0 free.
  [[nodiscard]] const std::vector<std::uint8_t>& cells() const { return wall_; }
  /// (writable: so the clearance is made again before the next scan)
  [[nodiscard]] std::vector<std::uint8_t>& cells() {
    clearance_.clear();
    return wall_;
  }

  /// True when a disc of radius_m centred at (x, y) overlaps a wall cell
  /// (or leaves the grid).
  [[nodiscard]] bool disc_hits_wall(double x, double y, double radius_m) const;

  /// Per cell, its distance to the nearest wall cell or the grid's edge, in
  /// cells along the farther axis (the chessboard metric), at most 255: 0 on
  /// a wall, 1 beside one or at the edge. Every cell less than c from a cell
  /// of clearance c is free, so a ray can pass over them without looking.
  /// Made by refresh_clearance() after the last change to the walls, which
  /// set_wall() undoes; empty until then.
  [[nodiscard]] const std::vector<std::uint8_t>& clearance() const { return clearance_; }
  void refresh_clearance();

 private:
  GridGeometry geometry_;
  std::vector<std::uint8_t> wall_;       // (height x width), 1 = wall
  std::vector<std::uint8_t> clearance_;  // (height x width) or empty
};

/// Rewrites the 4-connected region of cells equal to `from` that holds
/// `seed` to `to` (a scanline fill: memory grows with the region's outline,
/// not its area), calling visit(cell) on each; returns the cells filled.
template <class Visit>
std::int64_t flood_fill(std::vector<std::uint8_t>& v, const GridGeometry& g, std::int32_t seed,
                        std::uint8_t from, std::uint8_t to, Visit&& visit) {
  if (v[seed] != from) return 0;
  const int w = g.width;
  std::int64_t count = 0;
  std::vector<std::int32_t> stack{seed};
  while (!stack.empty()) {
    const std::int32_t c = stack.back();
    stack.pop_back();
    if (v[c] != from) continue;
    // widen the seed into the whole run of its row
    const int y = c / w;
    const std::int32_t row = y * w;
    int xl = c - row;
    int xr = xl;
    while (xl > 0 && v[row + xl - 1] == from) --xl;
    while (xr + 1 < w && v[row + xr + 1] == from) ++xr;
    for (int x = xl; x <= xr; ++x) {
      v[row + x] = to;
      visit(row + x);
    }
    count += xr - xl + 1;
    // queue one seed for each run touching it in the rows below and above
    for (const int ny : {y - 1, y + 1}) {
      if (ny < 0 || ny >= g.height) continue;
      const std::int32_t nrow = ny * w;
      bool in_run = false;
      for (int x = xl; x <= xr; ++x) {
        const bool open = v[nrow + x] == from;
        if (open && !in_run) stack.push_back(nrow + x);
        in_run = open;
      }
    }
  }
  return count;
}

/// Cells reachable from any seed cell through free cells, 4-connected.
/// Returns one byte a cell: 1 reachable, 0 not.
[[nodiscard]] std::vector<std::uint8_t> reachable_free_cells(
    const OccupancyGrid& grid, const std::vector<std::int32_t>& seeds);

}  // namespace swarmex
