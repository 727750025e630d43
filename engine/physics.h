#pragma once
// Robot motion: exact unicycle arcs, and the order-independent stall rule
// for moves that would overlap a wall or another robot.

#include <cstdint>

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
  const std::uint8_t* stalled = nullptr;  // (robots) 1 = stays put
  const SpatialIndex* index = nullptr;    // over the current poses
  double radius_m = 0.06;
  double reach_m = 0.0;  ///< 2 radius + 2 max step: candidates for overlap
};

/// Whether robot i's proposal overlaps where another robot will stand.
[[nodiscard]] bool overlaps_other(const MoveSet& m, int i);

}  // namespace swarmex::physics
