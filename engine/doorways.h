#pragma once
// Doorways and the crowding at them: how long robots spend at each doorway,
// how often they stall there, and how often they pass through.

#include <cstdint>
#include <vector>

namespace swarmex {

/// A doorway: the opening cut through a wall, as the segment that spans the
/// opening along the wall's centre line (metres).
struct Doorway {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// One doorway's counts over a trial (robot-ticks and passages).
struct DoorwayCount {
  std::int64_t ticks = 0;      ///< robot-ticks with the centre within the radius of the opening
  std::int64_t stalls = 0;     ///< those ticks on which the robot's move did not happen
  std::int64_t crossings = 0;  ///< passages through it (DoorwayFinder::offset)
};

/// Finds the doorway a robot is at: the one whose opening lies nearest its
/// centre, within a radius.
class DoorwayFinder {
 public:
  DoorwayFinder() = default;
  DoorwayFinder(std::vector<Doorway> doors, double radius_m, double world_w_m, double world_h_m);

  [[nodiscard]] bool empty() const { return doors_.empty(); }
  [[nodiscard]] const std::vector<Doorway>& doors() const { return doors_; }

  /// The doorway whose opening is nearest (x, y) and no farther than the
  /// radius (the lower index on a tie), or -1.
  [[nodiscard]] int at(double x, double y) const;

  /// The signed distance of (x, y) from doorway d's wall line (the line
  /// through its opening), positive on the left of x0,y0 -> x1,y1. A robot
  /// passes through a doorway when, staying at it, its centre goes from
  /// more than a body radius on one side of the line to more than one on
  /// the other: walls stop robots elsewhere on the line, and a robot that
  /// only steps into the opening, or jitters in it, does not pass.
  [[nodiscard]] double offset(int d, double x, double y) const;

 private:
  // the squared distance from (x, y) to doorway d's opening
  [[nodiscard]] double distance2(int d, double x, double y) const;
  // the cell of a coordinate, clamped to the grid
  [[nodiscard]] int cell_x(double x) const;
  [[nodiscard]] int cell_y(double y) const;

  static constexpr double kCellM = 0.5;
  static constexpr double kMaxCells = 1 << 20;

  std::vector<Doorway> doors_;
  double radius_ = 0;
  // a grid of cells over the world, each listing (ascending) the doorways
  // within the radius of some point of it: ids_[start_[c] .. start_[c + 1])
  double cell_ = 1;
  int nx_ = 1, ny_ = 1;
  std::vector<std::int64_t> start_;
  std::vector<std::int32_t> ids_;
};

}  // namespace swarmex
