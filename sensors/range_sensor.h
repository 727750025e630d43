#pragma once
// The range sensor: exact grid traversal for walls, exact ray-circle hits for
// other robots, optional Gaussian range noise and beam dropout.

#include <cstdint>
#include <vector>

#include "engine/beams.h"
#include "engine/grid.h"
#include "engine/random.h"
#include "engine/spatial_index.h"
#include "engine/types.h"

namespace swarmex::sensors {

struct RangeSensorModel {
  BeamFan fan;
  double robot_radius_m = 0.06;
  double noise_sigma_m = 0.0;
  double dropout = 0.0;

  /// Whether every reading is exact (dropped beams aside): each beam's
  /// cells before its end point are free in the ground truth, and a wall
  /// hit ends on a wall cell. Maps fed only by such scans never hold a
  /// ground-truth wall FREE or a free cell WALL (LocalMap::track_complete).
  [[nodiscard]] bool exact() const { return noise_sigma_m <= 0.0; }
};

/// Where the other robots are (the world's poses, read-only during sensing).
struct RobotBodies {
  const double* x = nullptr;  // (robots)
  const double* y = nullptr;  // (robots)
  const SpatialIndex* index = nullptr;  // built over x and y as they are
  double radius_m = 0.06;
};

/// Smallest t >= 0 where the ray from (ox, oy) along the unit (dx, dy)
/// meets the circle of radius r at (cx, cy), or +inf (also from inside it).
[[nodiscard]] double ray_circle(double ox, double oy, double dx, double dy, double cx,
                                double cy, double r);
/// The same for a circle whose centre lies at (rx, ry) from the ray's origin.
[[nodiscard]] double ray_circle_at(double rx, double ry, double dx, double dy, double r);

/// How far from the robot a body can be and still meet a beam.
[[nodiscard]] inline double body_reach_m(const RangeSensorModel& model, const RobotBodies& bodies) {
  return model.fan.range_m + bodies.radius_m;
}

/// One scan for robot `self` at `pose` into `out`: each beam's reading, end
/// cell and the cells it entered before that, but (with an exact sensor)
/// those `view` says its map needs no telling of. Noise draws come from the
/// streams at counter `tick`.
/// On return `scratch_neighbours` holds the robots within body_reach_m of
/// the pose (SpatialIndex::within), when `bodies` has an index.
void scan(const RangeSensorModel& model, const OccupancyGrid& grid, const RobotBodies& bodies,
          int self, const Pose& pose, const RandomStream& noise, const RandomStream& dropout,
          std::uint64_t tick, Scan& out, std::vector<int>& scratch_neighbours,
          const SensorView& view = {});

}  // namespace swarmex::sensors
