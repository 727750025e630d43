#pragma once
// Basic value types shared by every swarmex library.

#include <cstdint>

namespace swarmex {

/// Local-map cell states, encoded so that the join of model.md
/// (UNKNOWN < FRONTIER < FREE < WALL) is the numeric maximum.
enum : std::uint8_t {
  kUnknown = 0,
  kFrontier = 1,
  kFree = 2,
  kWall = 3,
};

/// Planar pose in the world frame: metres, radians, counter-clockwise.
struct Pose {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

/// A motion command: forward speed (m/s) and turn rate (rad/s).
struct Command {
  double v = 0.0;
  double w = 0.0;
};

}  // namespace swarmex
