#include "engine/world.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "engine/calibration.h"
#include "engine/error.h"
#include "engine/parallel.h"
#include "engine/png_io.h"
#include "engine/random.h"
#include "scenarios/generators/map_generators.h"

namespace swarmex {

sensors::RangeSensorModel sensor_model(const Spec& spec) {
  sensors::RangeSensorModel m;
  const double deg = std::numbers::pi / 180.0;
  m.fan = BeamFan(static_cast<int>(spec.sensor_beams), spec.sensor_first_bearing_deg * deg,
                  spec.sensor_bearing_step_deg * deg, spec.sensor_range_m);
  m.robot_radius_m = spec.robot_radius_m;
  m.noise_sigma_m = spec.sensor_noise_sigma_m;
  m.dropout = spec.sensor_dropout;
  return m;
}

OccupancyGrid load_map(const Spec& spec) {
  GridGeometry g;
  g.resolution_m = spec.resolution_m;
  g.width = static_cast<int>(std::lround(spec.world_width_m / spec.resolution_m));
  g.height = static_cast<int>(std::lround(spec.world_height_m / spec.resolution_m));
  if (is_builtin_map(spec.map)) {
    return generate_map(spec.map, g, static_cast<std::uint64_t>(spec.map_seed));
  }
  std::filesystem::path path(spec.map);
  if (path.is_relative() && !spec.base_dir.empty()) path = std::filesystem::path(spec.base_dir) / path;
  const SourceLocation at = spec.where("map");
  if (path.extension() != ".png" && path.extension() != ".PNG") {
    std::string names;
    for (const auto& n : builtin_map_names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError(at.file, at.line, "map",
                     "'" + spec.map + "' is neither a built-in map (" + names +
                         ") nor a .png file");
  }
  try {
    return grid_from_image(read_png_grey(path.string()), g);
  } catch (const std::exception& e) {
    throw InputError(at.file, at.line, "map",
                     "cannot read map '" + path.string() + "': " + e.what());
  }
}

namespace {

// start.mode = scatter (start_positions)
std::vector<Pose> scatter_positions(const Spec& spec, const OccupancyGrid& grid, std::int64_t count,
                                    double clear, double heading) {
  const double x0 = spec.start_x_m, y0 = spec.start_y_m;
  const double w = spec.start_width_m > 0 ? spec.start_width_m : spec.world_width_m - x0;
  const double h = spec.start_height_m > 0 ? spec.start_height_m : spec.world_height_m - y0;
  const double s = spec.start_spacing_m;
  // the points placed, by buckets at least s wide (so a point's rivals lie
  // in its bucket and the eight around it), about as many as the points
  // where the area is not long and thin
  const double cell = std::max(s, std::sqrt(w * h / static_cast<double>(std::max<std::int64_t>(count, 1))));
  const int nx = std::max(1, static_cast<int>(std::ceil(w / cell)));
  const int ny = std::max(1, static_cast<int>(std::ceil(h / cell)));
  std::vector<int> head(static_cast<std::size_t>(nx) * ny, -1), next;
  const auto bucket = [&](double v, double v0, int n) {
    return std::clamp(static_cast<int>((v - v0) / cell), 0, n - 1);
  };
  std::vector<Pose> out;
  const RandomStream rs(spec.map_seed, 0, Purpose::start_scatter);
  for (std::int64_t i = 0; i < count; ++i) {
    bool placed = false;
    for (int t = 0; t < kScatterTries && !placed; ++t) {
      const auto u = rs.words(static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(t));
      const double x = x0 + w * RandomStream::to_unit(u[0]);
      const double y = y0 + h * RandomStream::to_unit(u[1]);
      if (grid.disc_hits_wall(x, y, clear)) continue;
      const int bx = bucket(x, x0, nx), by = bucket(y, y0, ny);
      bool free = true;
      for (int yy = std::max(0, by - 1); yy <= std::min(ny - 1, by + 1) && free; ++yy) {
        for (int xx = std::max(0, bx - 1); xx <= std::min(nx - 1, bx + 1) && free; ++xx) {
          for (int k = head[static_cast<std::size_t>(yy) * nx + xx]; k >= 0 && free; k = next[k]) {
            const double dx = out[k].x - x, dy = out[k].y - y;
            free = dx * dx + dy * dy >= s * s;
          }
        }
      }
      if (!free) continue;
      int& first = head[static_cast<std::size_t>(by) * nx + bx];
      next.push_back(first);
      first = static_cast<int>(out.size());
      out.push_back({x, y, heading});
      placed = true;
    }
    if (!placed) break;
  }
  return out;
}

}  // namespace

std::vector<Pose> start_positions(const Spec& spec, const OccupancyGrid& grid,
                                  std::int64_t count) {
  std::vector<Pose> out;
  const double s = spec.start_spacing_m;
  // clearance for the body and the worst-case jitter
  const double clear = spec.robot_radius_m + spec.start_jitter_m * std::numbers::sqrt2;
  const double heading = spec.start_heading_deg * std::numbers::pi / 180.0;
  if (spec.start_mode == "scatter") return scatter_positions(spec, grid, count, clear, heading);
  const int max_a = static_cast<int>((spec.world_width_m - spec.start_x_m) / s);
  const int max_b = static_cast<int>((spec.world_height_m - spec.start_y_m) / s);
  auto try_point = [&](int a, int b) {
    if (a > max_a || b > max_b) return;
    const double x = spec.start_x_m + a * s;
    const double y = spec.start_y_m + b * s;
    if (!grid.disc_hits_wall(x, y, clear)) out.push_back({x, y, heading});
  };
  // ring k holds the points with max(a, b) = k, ordered by a + b, then b
  for (int k = 0; static_cast<std::int64_t>(out.size()) < count && k <= std::max(max_a, max_b); ++k) {
    for (int sum = k; sum <= 2 * k && static_cast<std::int64_t>(out.size()) < count; ++sum) {
      const int other = sum - k;
      try_point(k, other);
      if (other != k) try_point(other, k);
    }
  }
  if (static_cast<std::int64_t>(out.size()) > count) out.resize(static_cast<std::size_t>(count));
  return out;
}

std::vector<std::uint16_t> ground_free_per_tile(const OccupancyGrid& truth) {
  const GridGeometry& g = truth.geometry();
  const int tiles_x = tiles_across(g.width);
  std::vector<std::uint16_t> out(static_cast<std::size_t>(tiles_x) * tiles_across(g.height), 0);
  const std::uint8_t* wall = truth.cells().data();
  // a row of tiles at a time, on all threads (each writes its own counts)
  for_each_index(tiles_across(g.height), 1, [&](int ty) {
    std::uint16_t* row = out.data() + static_cast<std::size_t>(ty) * tiles_x;
    for (int iy = ty << Tile::kShift; iy < std::min(g.height, (ty + 1) << Tile::kShift); ++iy) {
      const std::uint8_t* w = wall + static_cast<std::size_t>(iy) * g.width;
      for (int tx = 0; tx < tiles_x; ++tx) {
        const int x0 = tx << Tile::kShift, n = std::min(Tile::kSize, g.width - x0);
        int walls = 0;  // (a plain count, which vectorises)
        for (int k = 0; k < n; ++k) walls += w[x0 + k] != 0;
        row[tx] = static_cast<std::uint16_t>(row[tx] + n - walls);
      }
    }
  });
  return out;
}

World prepare_world(const Spec& spec) {
  OccupancyGrid grid = load_map(spec);
  std::string label = spec.map;
  if (!is_builtin_map(spec.map)) label = std::filesystem::path(spec.map).stem().string();
  return prepare_world(spec, std::move(grid), label);
}

World prepare_world(const Spec& spec, OccupancyGrid grid, std::string map_label) {
  World w;
  w.spec = spec;
  w.map_label = std::move(map_label);
  w.grid = std::move(grid);
  w.grid.refresh_clearance();
  w.start = start_positions(spec, w.grid, spec.robots);
  if (static_cast<std::int64_t>(w.start.size()) < spec.robots) {
    const bool scatter = spec.start_mode == "scatter";
    const std::string n = std::to_string(w.start.size());
    const SourceLocation at = spec.where("robots");
    throw InputError(at.file, at.line, "robots",
                     "the start area holds only " + n + " robots clear of walls" +
                         (scatter ? " and start.spacing_m apart (the next found no place in " +
                                        std::to_string(kScatterTries) + " tries)"
                                  : "") +
                         ", not " + std::to_string(spec.robots) +
                         ": use fewer robots, a smaller start.spacing_m, or " +
                         (scatter ? "a larger start area (start.width_m, start.height_m)"
                                  : "move start.x_m / start.y_m into open space"));
  }
  std::vector<std::int32_t> seeds;
  const GridGeometry& g = w.grid.geometry();
  for (const Pose& p : w.start) seeds.push_back(g.index(g.cell_x(p.x), g.cell_y(p.y)));
  w.reachable = reachable_free_cells(w.grid, seeds);
  for (std::uint8_t r : w.reachable) w.reachable_free += r;
  if (is_builtin_map(spec.map)) {
    w.doorways = DoorwayFinder(map_doorways(spec.map, g, static_cast<std::uint64_t>(spec.map_seed)),
                               spec.doorway_radius_m, g.width_m(), g.height_m());
  }
  w.sensor = sensor_model(spec);
  if (w.sensor.exact()) w.tile_free = ground_free_per_tile(w.grid);  // (only exact maps track complete tiles)
  const Calibration cal = calibrate(spec);
  w.forces.q_wall = cal.q_wall;
  w.forces.q_frontier = cal.q_frontier;
  w.forces.q_robot = spec.q_robot;
  w.forces.robot_range_m = spec.robot_force_range_m;
  w.forces.frontier_far_m = spec.frontier_far_m;
  w.forces.radius_m = spec.robot_radius_m;
  w.motion.k_fwd = spec.k_fwd;
  w.motion.b_fwd = spec.b_fwd;
  w.motion.k_rot = spec.k_rot;
  return w;
}

}  // namespace swarmex
