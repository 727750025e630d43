#pragma once
// The geometry of a range-sensor fan, shared by the sensor that produces a
// scan and the local map that consumes it: both must trace the same rays.

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <type_traits>
#include <vector>

#include "engine/no_init_allocator.h"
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

/// A grid cell inside the grid, by column and row (grids have at most
/// 65,534 cells a side).
struct ScanCell {
  // no default values: a trivial type, which a scan's cell vector leaves
  // uninitialised as it grows (NoInitAllocator)
  std::uint16_t ix;
  std::uint16_t iy;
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

/// What a scan need not list, from the map it feeds (LocalMap::sensor_view):
/// the cells of the tiles (32 x 32 cells) the map holds complete, which the
/// sensor passes over, and in the others the cells the map holds FREE. The
/// sensor asks once a scan about each tile within its range (tile by tile,
/// as its beams enter them, when the range spans more than 1,024 tiles),
/// and only for an exact sensor: a noisy scan lists every cell. Empty:
/// every cell is listed. all(): none is, and the map walks the beams itself
/// (LocalMap::integrate), for a map that changes while its scans are taken
/// (the global map).
struct SensorView {
  static constexpr int kShift = 5;  ///< cells a tile side, as a shift (Tile::kShift)
  const void* of = nullptr;
  /// The map's rows of tile (tx, ty) (32 words, cell x at bits 2x of its
  /// row's, a CellState; all UNKNOWN for a tile the map has not made), or
  /// null for a complete tile.
  const std::uint64_t* (*rows)(const void* of, int tx, int ty) = nullptr;
  bool every = false;
  [[nodiscard]] static SensorView all() { return {nullptr, nullptr, true}; }
};

/// One scan, as the sensor produced it: per beam its reading, the rounded
/// direction it was traced along from the scan's rounded origin, the cell
/// it ended in (a wall, a robot, the edge, or where its range ran out),
/// and, in order, the cells it entered before that end which the map it
/// was taken for did not hold FREE in tiles it did not hold complete
/// (SensorView). Every cell before the end is one a
/// GridRay from the origin along the direction enters on its way to the
/// end cell (for_each_scan_cell). Dropped beams have no cells.
struct Scan {
  GridRay::Origin origin{};
  std::vector<double> range_m;      // (beams) distance to the end point
  std::vector<std::uint8_t> hit;    // (beams) BeamHit
  std::vector<GridRay::Dir> dir;    // (beams)
  std::vector<BeamEnd> end;         // (beams)
  ScanCells cells;                  // (listed cells of every beam) in beam order
  std::vector<std::int32_t> listed; // (beams) one past each beam's last listed cell in `cells`
  bool unlisted = false;            // no cell listed (SensorView::all): the map walks the beams

  void reset(int beams) {
    range_m.assign(beams, 0.0);
    hit.assign(beams, kHitNone);
    dir.assign(beams, GridRay::Dir{1, 1});
    end.assign(beams, BeamEnd{0, 0});
    cells.clear();
    listed.assign(beams, 0);
    unlisted = false;
  }
  [[nodiscard]] int first_listed(int k) const { return k == 0 ? 0 : listed[k - 1]; }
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

/// Lists every cell before each beam's end in `scan.cells`, as a scan taken
/// with no tiles to skip lists them (for scans made by hand).
inline void list_every_cell(Scan& scan, const GridGeometry& g) {
  scan.cells.clear();
  for_each_scan_cell(scan, g, [&](int k, int ix, int iy) {
    if (ix != scan.end[k].ix || iy != scan.end[k].iy) {
      scan.cells.push_back(ScanCell{static_cast<std::uint16_t>(ix), static_cast<std::uint16_t>(iy)});
    }
    scan.listed[k] = static_cast<std::int32_t>(scan.cells.size());
  });
  for (int k = 0; k < static_cast<int>(scan.hit.size()); ++k) {
    if (scan.hit[k] == kHitDropped) scan.listed[k] = k == 0 ? 0 : scan.listed[k - 1];
  }
}

}  // namespace swarmex
