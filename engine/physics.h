#pragma once
// Robot motion: exact unicycle arcs, and the order-independent stall rule
// for moves that would overlap a wall or another robot.

#include <cstdint>
#include <vector>

#include "engine/grid.h"
#include "engine/spatial_index.h"
#include "engine/types.h"

namespace swarmex::physics {

/// Integrates a constant (v, w) over dt as an exact arc; theta in (-pi, pi].
[[nodiscard]] Pose integrate_arc(const Pose& p, const Command& c, double dt);

/// Where robot j stands while the move is being resolved: its proposal if it
/// still moves, its current pose if it stalled.
struct MoveSet {
  const double* x = nullptr;   // (robots) current
  const double* y = nullptr;
  const double* px = nullptr;  // (robots) proposed
  const double* py = nullptr;
  std::uint8_t* stalled = nullptr;  // (robots) 1 = stays put
  const SpatialIndex* index = nullptr;    // over the current poses
  double radius_m = 0.06;
  double reach_m = 0.0;  ///< 2 radius + 2 max step: candidates for overlap
};

/// Whether robot i's proposal overlaps where another robot will stand.
[[nodiscard]] bool overlaps_other(const MoveSet& m, int i);

/// Given the robots already stalled (by walls), stalls every robot whose
/// proposal overlaps another's proposal or a stalled robot, until nothing
/// changes. Each round reads only the previous round's flags, so the result
/// (the least fixpoint) does not depend on order or threads.
void resolve_stalls(MoveSet& m, int n, int grain, std::vector<std::uint8_t>& scratch);

}  // namespace swarmex::physics
