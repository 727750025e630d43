#pragma once
// A prepared world: the validated scenario with its ground-truth map, start
// positions, reachable cells and calibrated forces. Built once per
// configuration; any number of trials (seeds) run on it.

#include <cstdint>
#include <string>
#include <vector>

#include "agents/controllers.h"
#include "engine/doorways.h"
#include "engine/grid.h"
#include "engine/scenario.h"
#include "sensors/range_sensor.h"

namespace swarmex {

struct World {
  Spec spec;
  std::string map_label;               ///< "caves", or the PNG file's stem
  OccupancyGrid grid;                  ///< ground truth
  std::vector<std::uint8_t> reachable; ///< (cells) free and reachable from the start
  std::int64_t reachable_free = 0;     ///< count of reachable cells
  std::vector<Pose> start;             ///< (robots) nominal start poses
  DoorwayFinder doorways;              ///< the map's doorways (the rooms generator's; none for a PNG)
  std::vector<std::uint16_t> tile_free; ///< (map tiles) ground_free_per_tile(grid); empty unless sensor.exact()
  sensors::RangeSensorModel sensor;
  agents::ForceParams forces;
  agents::MotionParams motion;
};

/// The sensor a scenario describes.
[[nodiscard]] sensors::RangeSensorModel sensor_model(const Spec& spec);

/// Loads or generates the map named by `spec.map` at the scenario's size.
/// Throws InputError (naming the `map` key) when a PNG is missing or corrupt.
[[nodiscard]] OccupancyGrid load_map(const Spec& spec);

/// The nominal start poses, clear of walls by the body and the largest
/// jitter. start.mode lattice: points spaced start.spacing_m growing from the
/// corner (start.x_m, start.y_m) in square rings, skipping points too close
/// to a wall. scatter: uniform random points in the start area, each at least
/// start.spacing_m from those before, drawn from map_seed (robot i's tries
/// from its own counters, so neither the swarm size nor the trial seed moves
/// them); a robot that finds no place in kScatterTries tries ends the list.
/// Either way the first n points for any n are the start of the same list,
/// and fewer than `count` come back when the area holds fewer.
[[nodiscard]] std::vector<Pose> start_positions(const Spec& spec, const OccupancyGrid& grid,
                                                std::int64_t count);
inline constexpr int kScatterTries = 10000;

/// Cells free in the ground truth, per 32 x 32-cell map tile (tile index
/// ty * tiles_across(width) + tx), for LocalMap::track_complete.
[[nodiscard]] std::vector<std::uint16_t> ground_free_per_tile(const OccupancyGrid& truth);

/// Builds the world; throws InputError for a bad map or a swarm that does not fit.
[[nodiscard]] World prepare_world(const Spec& spec);

/// Prepares a world around a ground truth that is already loaded (a stored
/// map, for replays): validates the start area and calibrates.
[[nodiscard]] World prepare_world(const Spec& spec, OccupancyGrid grid, std::string map_label);

}  // namespace swarmex
