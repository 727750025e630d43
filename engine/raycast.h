#pragma once
// Exact grid traversal (Amanatides & Woo 1987) in integer arithmetic, shared
// by the range sensor (against the ground truth) and the local map update
// (against a robot's own map).
//
// The ray's origin and direction are rounded once to fixed point (GridRay::
// Origin, GridRay::Dir); from then on which boundary the ray crosses next is
// told by comparing exact integers. So the crossings of either axis are an
// arithmetic sequence, and a walk can leap over a block of cells that needs
// no visit (a wall-free square for the sensor, a complete tile for the map)
// and land on bitwise the same cell and state as one that stepped through
// it. The sensor and the map both walk the same rounded ray, so they see the
// same cells.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "engine/grid.h"

namespace swarmex {

class GridRay {
 public:
  static constexpr int kPosBits = 20;  ///< fixed-point bits a cell of the origin
  static constexpr int kDirBits = 24;  ///< fixed-point bits of a unit direction
  static constexpr double kPosScale = static_cast<double>(std::int64_t{1} << kPosBits);
  static constexpr double kDirScale = static_cast<double>(std::int64_t{1} << kDirBits);
  /// An origin in 2^-kPosBits cells.
  struct Origin {
    std::int64_t x;
    std::int64_t y;
  };
  /// A direction's components in 2^-kDirBits; never 0. A component that
  /// rounds to 0 is kept at +-1, so the ray leans by up to 6e-8 rad, and
  /// may cross that axis where an exact axis ray would not (16 cells on
  /// for each 2^-20 cell its origin lies from the boundary). The sensor and
  /// the maps walk the same rounded ray, so they agree on its cells.
  struct Dir {
    std::int32_t x;
    std::int32_t y;
  };

  [[nodiscard]] static Origin origin(const GridGeometry& g, double ox_m, double oy_m) {
    // (rounded towards zero: one instruction, where llround is a call)
    const double s = kPosScale / g.resolution_m;
    return {static_cast<std::int64_t>(ox_m * s), static_cast<std::int64_t>(oy_m * s)};
  }
  /// (dx, dy) a unit vector
  [[nodiscard]] static Dir dir(double dx, double dy) {
    return {component(dx), component(dy)};
  }

  /// A ray from `o` along `d` that ends where it has gone max_t metres.
  GridRay(const GridGeometry& g, Origin o, Dir d, double max_t) : GridRay(g, o, d) {
    const double cells = std::min(max_t / g.resolution_m, 1e12);
    rx_ = crossings_within(cells, std::abs(d.x), rx_);
    ry_ = crossings_within(cells, std::abs(d.y), ry_);
  }
  /// A ray from `o` along `d` that ends in cell (end_ix, end_iy), which it
  /// reaches (the end cell of a walk along the same ray).
  GridRay(const GridGeometry& g, Origin o, Dir d, int end_ix, int end_iy) : GridRay(g, o, d) {
    rx_ = std::abs(end_ix - ix_);
    ry_ = std::abs(end_iy - iy_);
  }

  [[nodiscard]] int ix() const { return ix_; }
  [[nodiscard]] int iy() const { return iy_; }
  /// Cells from this one to the far edge (along the ray) of its aligned
  /// block of `mask` + 1 cells a side (a power of two), per axis.
  [[nodiscard]] int to_block_edge_x(int mask) const { return sx_ > 0 ? mask - (ix_ & mask) : ix_ & mask; }
  [[nodiscard]] int to_block_edge_y(int mask) const { return sy_ > 0 ? mask - (iy_ & mask) : iy_ & mask; }
  /// Whether no crossing is left on either axis: for a ray made to end in a
  /// cell, whether it is there (a ray made to end at max_t can stop before
  /// both run out: step() tells).
  [[nodiscard]] bool at_end() const { return (rx_ | ry_) == 0; }
  /// Distance (metres) from the origin to where the ray entered its cell.
  [[nodiscard]] double t() const {
    // the later of each axis's last crossing (none yet: the origin, 0)
    return static_cast<double>(std::max<std::int64_t>({ex_ - cx_, ey_ - cy_, 0})) * scale_;
  }

  /// Enters the next cell; false (and stays) when the ray ends here. Ties
  /// (the ray meets a cell corner exactly) step in x first.
  [[gnu::always_inline]] bool step() {
    if (ex_ <= ey_) {
      if (rx_ == 0) return false;
      --rx_;
      ix_ += sx_;
      ex_ += cx_;
    } else {
      if (ry_ == 0) return false;
      --ry_;
      iy_ += sy_;
      ey_ += cy_;
    }
    return true;
  }

  /// Confines the ray, until release(), to the block of cells from this
  /// one to `ahead_x` cells further along x and `ahead_y` along y: step()
  /// fails where the ray would leave the block, or where it ends.
  void confine(int ahead_x, int ahead_y) {
    held_x_ = rx_ - std::min<std::int64_t>(ahead_x, rx_);
    held_y_ = ry_ - std::min<std::int64_t>(ahead_y, ry_);
    rx_ -= held_x_;
    ry_ -= held_y_;
  }
  void release() {
    rx_ += held_x_;
    ry_ += held_y_;
    held_x_ = held_y_ = 0;
  }

  /// Passes over the block of cells from this one to `ahead_x` cells further
  /// along x and `ahead_y` further along y (in the ray's directions), as if
  /// stepping: the ray enters the first cell past the block, and true; or,
  /// when the ray ends inside the block, it stays in its last cell, and false.
  [[gnu::always_inline]] bool leap(int ahead_x, int ahead_y) {
    const std::int64_t kx = std::min<std::int64_t>(ahead_x, rx_);
    const std::int64_t ky = std::min<std::int64_t>(ahead_y, ry_);
    const std::int64_t exit_x = ex_ + kx * cx_;  // the kx-th x crossing from here
    const std::int64_t exit_y = ey_ + ky * cy_;
    if (exit_x <= exit_y) {
      // every y crossing before exit_x comes first (ties go to x)
      const std::int64_t m = crossings_before(ey_, cy_, inv_cy_, exit_x, false);
      const bool ends = kx == rx_;
      take(kx, m);
      return !ends && step();
    }
    const std::int64_t n = crossings_before(ex_, cx_, inv_cx_, exit_y, true);
    const bool ends = ky == ry_;
    take(n, ky);
    return !ends && step();
  }

 private:
  GridRay(const GridGeometry& g, Origin o, Dir d) {
    const std::int64_t one = std::int64_t{1} << kPosBits;
    ix_ = static_cast<int>(o.x >> kPosBits);
    iy_ = static_cast<int>(o.y >> kPosBits);
    sx_ = d.x > 0 ? 1 : -1;
    sy_ = d.y > 0 ? 1 : -1;
    const std::int64_t adx = std::abs(d.x), ady = std::abs(d.y);
    // distance along each axis to the first boundary ahead, in 2^-kPosBits cells
    const std::int64_t to_x = sx_ > 0 ? (std::int64_t{ix_} + 1) * one - o.x : o.x - std::int64_t{ix_} * one;
    const std::int64_t to_y = sy_ > 0 ? (std::int64_t{iy_} + 1) * one - o.y : o.y - std::int64_t{iy_} * one;
    // crossing "times" scaled by adx * ady, so both axes compare as integers
    ex_ = to_x * ady;
    ey_ = to_y * adx;
    rx_ = to_x;  // (until a public constructor sets the crossings left)
    ry_ = to_y;
    cx_ = one * ady;
    cy_ = one * adx;
    const double q = 1.0 / (static_cast<double>(adx) * static_cast<double>(ady));
    scale_ = g.resolution_m * (kDirScale / kPosScale) * q;
    inv_cx_ = static_cast<double>(adx) * q / kPosScale;
    inv_cy_ = static_cast<double>(ady) * q / kPosScale;
  }

  static std::int32_t component(double v) {
    const auto q = static_cast<std::int32_t>(v * kDirScale);  // (towards zero)
    return q != 0 ? q : (v < 0.0 || std::signbit(v) ? -1 : 1);
  }

  // the crossings of an axis (the first `first` away, then one cell apart,
  // in 2^-kPosBits cells along it) that lie within `cells` of the origin
  static std::int64_t crossings_within(double cells, std::int64_t a, std::int64_t first) {
    // a crossing at distance s along the axis is s * 2^(kDirBits - kPosBits) / a cells away
    const double reach = cells * static_cast<double>(a) * (kPosScale / kDirScale);
    if (reach < static_cast<double>(first)) return 0;
    // (not negative: rounding towards zero is the floor)
    return static_cast<std::int64_t>(std::min((reach - static_cast<double>(first)) / kPosScale, 1e9)) + 1;
  }

  // how many of the crossings e, e + c, e + 2c, ... lie before `limit`
  // (at or before it, with `or_at`); exact, from a rounded first guess
  // (inv_c about 1 / c)
  [[gnu::always_inline]] static std::int64_t crossings_before(std::int64_t e, std::int64_t c, double inv_c, std::int64_t limit,
                                       bool or_at) {
    if (or_at ? e > limit : e >= limit) return 0;
    std::int64_t n = static_cast<std::int64_t>(static_cast<double>(limit - e) * inv_c) + 1;
    const auto in = [&](std::int64_t k) { return or_at ? e + k * c <= limit : e + k * c < limit; };
    while (n > 1 && !in(n - 1)) --n;
    while (in(n)) ++n;
    return n;
  }

  // n x crossings and m y crossings, in order
  [[gnu::always_inline]] void take(std::int64_t n, std::int64_t m) {
    if (n > 0) {
      ix_ += static_cast<int>(n) * sx_;
      rx_ -= n;
      ex_ += n * cx_;
    }
    if (m > 0) {
      iy_ += static_cast<int>(m) * sy_;
      ry_ -= m;
      ey_ += m * cy_;
    }
  }

  int ix_ = 0, iy_ = 0;
  int sx_ = 1, sy_ = 1;
  std::int64_t ex_ = 0, ey_ = 0;  // the next crossing of each axis
  std::int64_t cx_ = 0, cy_ = 0;  // from one crossing to the next
  std::int64_t rx_ = 0, ry_ = 0;  // crossings left before the ray ends
  std::int64_t held_x_ = 0, held_y_ = 0;  // of those, held back by confine()
  double scale_ = 0.0;            // metres a unit of the above
  double inv_cx_ = 0.0, inv_cy_ = 0.0;  // about 1 / cx_, 1 / cy_
};

}  // namespace swarmex
