#include "agents/controllers.h"

#include <algorithm>
#include <cmath>

#include "agents/pull_terms.h"

namespace swarmex::agents {

namespace {

constexpr std::size_t kPullBatch = 256;

// The terms of add_inverse_square for m points at (cx[j], cy[j]): the loop
// vectorises only because this file is built without errno and trapping
// maths, which change no value (with trapping maths GCC keeps its selects
// as branches). Both builds (agents/pull_terms.h) round every operation
// alike (no FMA in either: -ffp-contract=off in CMakeLists.txt). A point at
// the robot's centre gives +0.0.
[[gnu::always_inline]] inline void pull_terms_body(double x, double y, const double* cx, const double* cy,
                                                  std::size_t m, double q, double radius, double* tx,
                                                  double* ty) {
  for (std::size_t j = 0; j < m; ++j) {
    const double dx = x - cx[j];
    const double dy = y - cy[j];
    const double d2 = dx * dx + dy * dy;
    const double s = inverse_square_scale(d2, q, radius);
    tx[j] = d2 > 0.0 ? s * dx : 0.0;
    ty[j] = d2 > 0.0 ? s * dy : 0.0;
  }
}

void pull_terms(double x, double y, const double* cx, const double* cy, std::size_t m, double q, double radius,
                double* tx, double* ty) {
  if (detail::have_avx2()) {
    detail::pull_terms_avx2(x, y, cx, cy, m, q, radius, tx, ty);
  } else {
    detail::pull_terms_baseline(x, y, cx, cy, m, q, radius, tx, ty);
  }
}

// add_inverse_square for n points, in order: a batch's terms first, then
// added one by one, so the sum has the same bits as adding each term as it
// comes (a +0.0 changes nothing: a sum that starts at +0.0 never reaches
// -0.0).
void add_pulls(double x, double y, const double* cx, const double* cy, std::size_t n, double q,
               double radius, Eigen::Vector2d& f) {
  double tx[kPullBatch], ty[kPullBatch];
  for (std::size_t b = 0; b < n; b += kPullBatch) {
    const std::size_t m = std::min(kPullBatch, n - b);
    pull_terms(x, y, cx + b, cy + b, m, q, radius, tx, ty);
    for (std::size_t j = 0; j < m; ++j) {
      f.x() += tx[j];
      f.y() += ty[j];
    }
  }
}

}  // namespace

namespace detail {
void pull_terms_baseline(double x, double y, const double* cx, const double* cy, std::size_t m, double q,
                         double radius, double* tx, double* ty) {
  pull_terms_body(x, y, cx, cy, m, q, radius, tx, ty);
}
__attribute__((target("avx2"))) void pull_terms_avx2(double x, double y, const double* cx, const double* cy,
                                                     std::size_t m, double q, double radius, double* tx,
                                                     double* ty) {
  pull_terms_body(x, y, cx, cy, m, q, radius, tx, ty);
}
bool have_avx2() { return __builtin_cpu_supports("avx2"); }
}  // namespace detail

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
  add_pulls(in.pose.x, in.pose.y, in.neighbour_x, in.neighbour_y, static_cast<std::size_t>(in.neighbours),
            p.q_robot, p.radius_m, f);
  return f;
}


Eigen::Vector2d frontier_force(const ControlInput& in, const ForceParams& p) {
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  const double x = in.pose.x, y = in.pose.y, q = -p.q_frontier;
  if (p.frontier_far_m > 0.0) {
    in.map->for_each_frontier_near_far(
        x, y, p.frontier_far_m,
        [&](double cx, double cy) { add_inverse_square(x, y, cx, cy, q, p.radius_m, f); },
        [&](double cx, double cy, int n) { add_inverse_square(x, y, cx, cy, q * n, p.radius_m, f); });
  } else if (in.frontiers != nullptr) {
    // the same cells in the same order as walking the map: the same sum
    add_pulls(x, y, in.frontiers->x.data(), in.frontiers->y.data(), in.frontiers->x.size(), q,
              p.radius_m, f);
  } else {
    // the cells in batches, in the walk's order: the same sum
    double cx[kPullBatch], cy[kPullBatch];
    std::size_t m = 0;
    in.map->for_each_frontier([&](double px, double py) {
      cx[m] = px;
      cy[m] = py;
      if (++m == kPullBatch) {
        add_pulls(x, y, cx, cy, m, q, p.radius_m, f);
        m = 0;
      }
    });
    add_pulls(x, y, cx, cy, m, q, p.radius_m, f);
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
