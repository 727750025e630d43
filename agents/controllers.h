#pragma once
// Virtual-force controllers (model.md): walls and robots repel, frontier cells
// attract (vf-frontier); the normalised sum steers the robot.
// A controller sees only its own inputs, never the simulator.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "agents/local_map.h"
#include "engine/beams.h"
#include "engine/types.h"

namespace swarmex::agents {

/// Readings this close to the sensor's maximum count as maximum range.
constexpr double kRangeTieM = 1e-9;

struct ForceParams {
  double q_wall = 1.0;        ///< calibrated: a wall at 1 m ahead gives |F| = 1
  double q_frontier = 1.0;    ///< calibrated: one open-space half scan gives |F| = 1
  double q_robot = 1.0;
  double robot_range_m = 2.0; ///< other robots within this repel
  double radius_m = 0.06;     ///< distances are clamped below at the body radius
  /// Frontier tiles farther than this pull as one point at their centroid
  /// (an approximation; 0: every cell exactly).
  double frontier_far_m = 0.0;
};

struct MotionParams {
  double k_fwd = 0.1;
  double b_fwd = 0.15;
  double k_rot = 1.5707963267948966;
};

/// Everything a controller may read at a control step.
/// The centres of a map's FRONTIER cells, in LocalMap::for_each_frontier's
/// order: for a map that many robots read in one step (the global map), so
/// that each of them sums over two arrays instead of walking the tiles.
struct FrontierCentres {
  std::vector<double> x, y;
  void collect(const LocalMap& map) {
    x.clear();
    y.clear();
    map.for_each_frontier([&](double cx, double cy) {
      x.push_back(cx);
      y.push_back(cy);
    });
  }
};

struct ControlInput {
  Pose pose;
  const BeamFan* fan = nullptr;
  const double* range_m = nullptr;  // (beams)
  const std::uint8_t* hit = nullptr;  // (beams)
  const LocalMap* map = nullptr;
  const FrontierCentres* frontiers = nullptr;  // map's, where collected
  const double* neighbour_x = nullptr;  // (neighbours) other robots within range, id order
  const double* neighbour_y = nullptr;
  int neighbours = 0;
};

/// Force of magnitude q / d^2 (d clamped below at `radius`) pushing away from
/// (px, py) when q > 0 seen from (x, y); pulling towards it when q < 0.
/// The factor s of that force, s * (dx, dy), at squared distance d2 > 0.
[[nodiscard]] inline double inverse_square_scale(double d2, double q, double radius) {
  const double d = std::sqrt(d2);
  const double dc = d < radius ? radius : d;
  return q / (dc * dc * d);
}
inline void add_inverse_square(double x, double y, double px, double py, double q,
                               double radius, Eigen::Vector2d& f) {
  const double dx = x - px;
  const double dy = y - py;
  const double d2 = dx * dx + dy * dy;
  if (d2 <= 0.0) return;  // no direction
  const double s = inverse_square_scale(d2, q, radius);
  f.x() += s * dx;
  f.y() += s * dy;
}

/// Repulsion of every beam end point closer than the maximum range.
[[nodiscard]] Eigen::Vector2d wall_force(const ControlInput& in, const ForceParams& p);
/// Repulsion of the other robots within range.
[[nodiscard]] Eigen::Vector2d robot_force(const ControlInput& in, const ForceParams& p);
/// Attraction of every FRONTIER cell of the local map.
[[nodiscard]] Eigen::Vector2d frontier_force(const ControlInput& in, const ForceParams& p);

/// The motion law: normalise the force, split it into the robot frame,
/// v = M_x K_fwd + B_fwd, w = M_y K_rot.
[[nodiscard]] Command motion_law(const Eigen::Vector2d& force, double theta,
                                 const MotionParams& m);

class Controller {
 public:
  virtual ~Controller() = default;
  [[nodiscard]] virtual Command control(const ControlInput& in) const = 0;
  /// Whether the controller reads the local map (the engine skips map upkeep
  /// it does not need only where results cannot change).
  [[nodiscard]] virtual bool uses_map() const = 0;
};

/// Plain virtual forces: walls and robots repel.
class VirtualForces final : public Controller {
 public:
  VirtualForces(ForceParams f, MotionParams m) : forces_(f), motion_(m) {}
  [[nodiscard]] Command control(const ControlInput& in) const override;
  [[nodiscard]] bool uses_map() const override { return false; }

 private:
  ForceParams forces_;
  MotionParams motion_;
};

/// Virtual forces plus attraction to the local map's frontier cells.
class FrontierForces final : public Controller {
 public:
  FrontierForces(ForceParams f, MotionParams m) : forces_(f), motion_(m) {}
  [[nodiscard]] Command control(const ControlInput& in) const override;
  [[nodiscard]] bool uses_map() const override { return true; }

 private:
  ForceParams forces_;
  MotionParams motion_;
};

}  // namespace swarmex::agents
