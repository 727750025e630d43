#pragma once
// The geometry of a range-sensor fan, shared by the sensor that produces a
// scan and the local map that consumes it: both must trace the same rays.

#include <cmath>
#include <cstdlib>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/raycast.h"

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

/// A beam's end cell, by column and row: outside the grid where the beam
/// left it.
struct BeamEnd {
  std::int32_t ix;
  std::int32_t iy;
};

/// One scan, as the sensor produced it: per beam its reading, the rounded
/// direction it was traced along from the scan's rounded origin, and the
/// cell it ended in (a wall, a robot, the edge, or where its range ran out).
/// The cells before the end are those a GridRay from the origin along the
/// direction enters on its way to the end cell, so the local map walks them
/// itself, passing over what it need not visit. Dropped beams have no cells.
struct Scan {
  GridRay::Origin origin{};
  std::vector<double> range_m;      // (beams) distance to the end point
  std::vector<std::uint8_t> hit;    // (beams) BeamHit
  std::vector<GridRay::Dir> dir;    // (beams)
  std::vector<BeamEnd> end;         // (beams)

  void reset(int beams) {
    range_m.assign(beams, 0.0);
    hit.assign(beams, kHitNone);
    dir.assign(beams, GridRay::Dir{1, 1});
    end.assign(beams, BeamEnd{0, 0});
  }
  /// The cells beam k entered, its end cell included (0 when dropped).
  [[nodiscard]] std::int64_t cells_entered(int k) const {
    if (hit[k] == kHitDropped) return 0;
    const auto ix0 = origin.x >> GridRay::kPosBits, iy0 = origin.y >> GridRay::kPosBits;
    return std::abs(end[k].ix - ix0) + std::abs(end[k].iy - iy0) + 1;
  }
  /// The ray beam k was traced along, ending in its end cell.
  [[nodiscard]] GridRay ray(const GridGeometry& g, int k) const {
    return GridRay(g, origin, dir[k], end[k].ix, end[k].iy);
  }
  /// The cells all beams entered.
  [[nodiscard]] std::int64_t cells_entered() const {
    std::int64_t n = 0;
    for (int k = 0; k < static_cast<int>(hit.size()); ++k) n += cells_entered(k);
    return n;
  }
};

/// Calls visit(k, ix, iy) for each cell beam k of `scan` entered, beam by
/// beam, in order, the end cell last (which may lie outside the grid).
template <class Visit>
void for_each_scan_cell(const Scan& scan, const GridGeometry& g, Visit&& visit) {
  for (int k = 0; k < static_cast<int>(scan.hit.size()); ++k) {
    if (scan.hit[k] == kHitDropped) continue;
    GridRay ray = scan.ray(g, k);
    for (;;) {
      visit(k, ray.ix(), ray.iy());
      if (!ray.step()) break;
    }
  }
}

}  // namespace swarmex
