#pragma once
// The geometry of a range-sensor fan, shared by the sensor that produces a
// scan and the local map that consumes it: both must trace the same rays.

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "engine/no_init_allocator.h"

namespace swarmex {

/// What a beam met. Dropped beams carry no reading at all.
enum BeamHit : std::uint8_t { kHitNone = 0, kHitWall = 1, kHitRobot = 2, kHitDropped = 3 };

/// A fan of beams at fixed bearings relative to the heading.
struct BeamFan {
  double range_m = 2.0;
  double first_rad = 0.0;  ///< bearing of beam 0
  double step_rad = 0.0;   ///< bearing increment
  std::vector<double> cos_bearing;  // (beams)
  std::vector<double> sin_bearing;  // (beams)

  BeamFan() = default;
  BeamFan(int beams, double first_bearing_rad, double step_rad, double range)
      : range_m(range), first_rad(first_bearing_rad), step_rad(step_rad) {
    for (int k = 0; k < beams; ++k) {
      const double b = first_bearing_rad + k * step_rad;
      cos_bearing.push_back(std::cos(b));
      sin_bearing.push_back(std::sin(b));
    }
  }
  [[nodiscard]] int size() const { return static_cast<int>(cos_bearing.size()); }

  /// World-frame unit direction of beam k for a robot whose heading has
  /// cosine ch and sine sh (a rotation, so no trigonometry per beam).
  void direction(double ch, double sh, int k, double& dx, double& dy) const {
    dx = ch * cos_bearing[k] - sh * sin_bearing[k];
    dy = sh * cos_bearing[k] + ch * sin_bearing[k];
  }
};

/// A grid cell a beam entered, by column and row (grids have at most 65,534
/// cells a side), or the world's edge.
struct ScanCell {
  static constexpr std::uint16_t kOutside = 0xFFFF;
  // no default values: a trivial type, which a scan's cell vector leaves
  // uninitialised as it grows (NoInitAllocator)
  std::uint16_t ix;
  std::uint16_t iy;
  /// The cell past the world's edge.
  [[nodiscard]] static constexpr ScanCell edge() { return {kOutside, kOutside}; }
  /// Cell (ix, iy) as a traversal visits it: grid index `cell`, or -1 past the edge.
  [[nodiscard]] static ScanCell visited(std::int32_t cell, int ix, int iy) {
    return cell < 0 ? edge() : ScanCell{static_cast<std::uint16_t>(ix), static_cast<std::uint16_t>(iy)};
  }
  [[nodiscard]] bool outside() const { return ix == kOutside; }
  /// iy << 16 | ix: one word, as the cell sits in memory (see below)
  [[nodiscard]] std::uint32_t word() const {
    return static_cast<std::uint32_t>(iy) << 16 | static_cast<std::uint32_t>(ix);
  }
};
// so a run of cells can be read as words, four to a 16-byte load
static_assert(sizeof(ScanCell) == 4 && offsetof(ScanCell, ix) == 0 && offsetof(ScanCell, iy) == 2 &&
              std::endian::native == std::endian::little);
static_assert(std::is_trivial_v<ScanCell>);

/// (room made for a beam's largest cell count is not cleared)
using ScanCells = std::vector<ScanCell, NoInitAllocator<ScanCell>>;

/// One scan, as the sensor produced it: per beam its reading and, in order,
/// the grid cells the beam entered up to its end point (the last one holds
/// the end point, or the edge where that lies outside the grid). Dropped
/// beams have no cells. The local map reads the cells; it never retraces the
/// rays, and needs no division to find a cell's tile.
struct Scan {
  std::vector<double> range_m;      // (beams) distance to the end point
  std::vector<std::uint8_t> hit;    // (beams) BeamHit
  ScanCells cells;                  // (cells of every beam) in beam order
  std::vector<std::int32_t> end;    // (beams) one past each beam's last cell in `cells`

  void reset(int beams) {
    range_m.assign(beams, 0.0);
    hit.assign(beams, kHitNone);
    cells.clear();
    end.assign(beams, 0);
  }
  [[nodiscard]] int begin_of(int k) const { return k == 0 ? 0 : end[k - 1]; }
};

}  // namespace swarmex
