#pragma once
// The geometry of a range-sensor fan, shared by the sensor that produces a
// scan and the local map that consumes it: both must trace the same rays.

#include <cmath>
#include <cstdint>
#include <vector>

namespace swarmex {

/// What a beam met. Dropped beams carry no reading at all.
enum BeamHit : std::uint8_t { kHitNone = 0, kHitWall = 1, kHitRobot = 2, kHitDropped = 3 };

/// A fan of beams at fixed bearings relative to the heading.
struct BeamFan {
  double range_m = 2.0;
  std::vector<double> cos_bearing;  // (beams)
  std::vector<double> sin_bearing;  // (beams)

  BeamFan() = default;
  BeamFan(int beams, double first_bearing_rad, double step_rad, double range)
      : range_m(range) {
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

}  // namespace swarmex
