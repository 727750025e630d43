#pragma once
// Calibration of the force strengths from the engine's own sensor and map
// code (model.md): so that no single force dominates.

#include "engine/scenario.h"

namespace swarmex {

struct Calibration {
  double q_wall = 0.0;      ///< a straight wall 1 m ahead gives |F| = 1
  double q_frontier = 0.0;  ///< one open-space scan's frontiers within +-90 deg give |F| = 1
};

/// Runs the two reference configurations through the range sensor, the local
/// map and the force code with unit strengths, and inverts the magnitudes.
[[nodiscard]] Calibration calibrate(const Spec& spec);

}  // namespace swarmex
