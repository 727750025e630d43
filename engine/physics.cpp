#include "engine/physics.h"

#include <cmath>
#include <atomic>
#include <numbers>

#include "engine/parallel.h"

namespace swarmex::physics {

Pose integrate_arc(const Pose& p, const Command& c, double dt) {
  Pose out = p;
  const double dtheta = c.w * dt;
  if (std::fabs(dtheta) < 1e-12) {
    out.x += c.v * dt * std::cos(p.theta);
    out.y += c.v * dt * std::sin(p.theta);
  } else {
    const double r = c.v / c.w;
    out.x += r * (std::sin(p.theta + dtheta) - std::sin(p.theta));
    out.y -= r * (std::cos(p.theta + dtheta) - std::cos(p.theta));
  }
  out.theta = p.theta + dtheta;
  if (out.theta > std::numbers::pi) out.theta -= 2 * std::numbers::pi;
  if (out.theta <= -std::numbers::pi) out.theta += 2 * std::numbers::pi;
  return out;
}

bool overlaps_other(const MoveSet& m, int i) {
  const double xi = m.px[i];
  const double yi = m.py[i];
  const double min_d2 = 4.0 * m.radius_m * m.radius_m;
  bool hit = false;
  m.index->for_each_candidate(m.x[i], m.y[i], m.reach_m, [&](int j) {
    if (j == i || hit) return;
    const double xj = m.stalled[j] ? m.x[j] : m.px[j];
    const double yj = m.stalled[j] ? m.y[j] : m.py[j];
    const double dx = xi - xj;
    const double dy = yi - yj;
    hit = dx * dx + dy * dy < min_d2;
  });
  return hit;
}

void resolve_stalls(MoveSet& m, int n, int grain, std::vector<std::uint8_t>& next) {
  for (;;) {
    next.assign(m.stalled, m.stalled + n);
    std::atomic<bool> changed{false};
    for_each_index(n, grain, [&](int i) {
      if (m.stalled[i] || !overlaps_other(m, i)) return;
      next[i] = 1;
      changed.store(true, std::memory_order_relaxed);
    });
    std::copy(next.begin(), next.end(), m.stalled);
    if (!changed.load()) return;
  }
}

}  // namespace swarmex::physics
