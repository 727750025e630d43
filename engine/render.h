#pragma once
// The picture of a trial: the swarm's combined map, each robot's trail and
// final pose.

#include <string>

#include "engine/trial.h"
#include "engine/world.h"

namespace swarmex {

/// Colours (RGB) of the map cell states in rendered images.
struct Palette {
  static constexpr unsigned char unknown[3] = {150, 150, 150};
  static constexpr unsigned char free[3] = {255, 255, 255};
  static constexpr unsigned char frontier[3] = {0, 170, 255};
  static constexpr unsigned char wall[3] = {20, 20, 20};
};

/// Writes a PNG at about 1000 pixels on the long side (at least one pixel a
/// cell). Trails need result.trace.
void render_trial_png(const std::string& path, const World& world, const TrialResult& result);

}  // namespace swarmex
