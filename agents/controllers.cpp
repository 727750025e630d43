#include "agents/controllers.h"

#include <cmath>

namespace swarmex::agents {

Eigen::Vector2d wall_force(const ControlInput& in, const ForceParams& p) {
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  const double ch = std::cos(in.pose.theta);
  const double sh = std::sin(in.pose.theta);
  for (int k = 0; k < in.fan->size(); ++k) {
    if (in.hit[k] == kHitNone || in.hit[k] == kHitDropped) continue;
    // a reading within a nanometre of the maximum is no closer than it: this
    // keeps ties (a wall exactly at the maximum range) symmetric
    if (in.range_m[k] >= in.fan->range_m - kRangeTieM) continue;
    double dx, dy;
    in.fan->direction(ch, sh, k, dx, dy);
    const double px = in.pose.x + in.range_m[k] * dx;
    const double py = in.pose.y + in.range_m[k] * dy;
    add_inverse_square(in.pose.x, in.pose.y, px, py, p.q_wall, p.radius_m, f);
  }
  return f;
}

Eigen::Vector2d robot_force(const ControlInput& in, const ForceParams& p) {
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  for (int j = 0; j < in.neighbours; ++j) {
    add_inverse_square(in.pose.x, in.pose.y, in.neighbour_x[j], in.neighbour_y[j], p.q_robot,
                       p.radius_m, f);
  }
  return f;
}

Eigen::Vector2d frontier_force(const ControlInput& in, const ForceParams& p) {
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  auto cell = [&](double fx, double fy) {
    add_inverse_square(in.pose.x, in.pose.y, fx, fy, -p.q_frontier, p.radius_m, f);
  };
  if (p.frontier_far_m <= 0.0 && in.frontiers != nullptr) {
    // the same cells in the same order as walking the map: the same sum
    const FrontierCentres& c = *in.frontiers;
    for (std::size_t j = 0; j < c.x.size(); ++j) cell(c.x[j], c.y[j]);
  } else if (p.frontier_far_m <= 0.0) {
    in.map->for_each_frontier(cell);
  } else {
    in.map->for_each_frontier_near_far(in.pose.x, in.pose.y, p.frontier_far_m, cell,
                                       [&](double cx, double cy, int n) {
                                         add_inverse_square(in.pose.x, in.pose.y, cx, cy,
                                                            -p.q_frontier * n, p.radius_m, f);
                                       });
  }
  return f;
}

Command motion_law(const Eigen::Vector2d& force, double theta, const MotionParams& m) {
  const double norm = force.norm();
  double mx = 0.0, my = 0.0;
  if (norm > 0.0) {
    const double ux = force.x() / norm;
    const double uy = force.y() / norm;
    const double c = std::cos(theta);
    const double s = std::sin(theta);
    mx = c * ux + s * uy;   // forward
    my = -s * ux + c * uy;  // left
  }
  // a backward force slows the robot; it never reverses
  const double v = mx * m.k_fwd + m.b_fwd;
  return {v > 0.0 ? v : 0.0, my * m.k_rot};
}

Command VirtualForces::control(const ControlInput& in) const {
  const Eigen::Vector2d f = wall_force(in, forces_) + robot_force(in, forces_);
  return motion_law(f, in.pose.theta, motion_);
}

Command FrontierForces::control(const ControlInput& in) const {
  const Eigen::Vector2d f =
      wall_force(in, forces_) + robot_force(in, forces_) + frontier_force(in, forces_);
  return motion_law(f, in.pose.theta, motion_);
}

}  // namespace swarmex::agents
