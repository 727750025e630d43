#pragma once
// Seeded map generators. Each returns a ground-truth grid of the requested
// geometry; the same (name, geometry, seed) always gives the same cells.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/doorways.h"
#include "engine/grid.h"

namespace swarmex {

/// The built-in map names: "square", "rooms", "caves", "field".
[[nodiscard]] const std::vector<std::string>& builtin_map_names();
/// The study's three seed maps, shipped as PNGs in scenarios/maps/.
[[nodiscard]] const std::vector<std::string>& seed_map_names();
[[nodiscard]] bool is_builtin_map(const std::string& name);

/// Generates a built-in map; throws std::invalid_argument on an unknown name.
[[nodiscard]] OccupancyGrid generate_map(const std::string& name, const GridGeometry& geometry,
                                         std::uint64_t seed);

/// The doorways of a built-in map, as generate_map(name, geometry, seed)
/// cuts them: the rooms map's, none for the others.
[[nodiscard]] std::vector<Doorway> map_doorways(const std::string& name, const GridGeometry& geometry,
                                                std::uint64_t seed);

/// An empty arena with a boundary wall 0.1 m thick.
[[nodiscard]] OccupancyGrid generate_square(const GridGeometry& geometry);
/// An indoor floor plan: rooms of about 2.5-3.5 m joined by ~0.8 m doorways.
[[nodiscard]] OccupancyGrid generate_rooms(const GridGeometry& geometry, std::uint64_t seed);
/// Clumps of irregular obstacles in an open cave with a boundary wall.
[[nodiscard]] OccupancyGrid generate_caves(const GridGeometry& geometry, std::uint64_t seed);
/// An open field with a boundary wall and random round and square obstacles
/// (0.2-1.2 m, about 0.08 a square metre), the start corner left open.
[[nodiscard]] OccupancyGrid generate_field(const GridGeometry& geometry, std::uint64_t seed);

}  // namespace swarmex
