#include "sensors/range_sensor.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/raycast.h"

namespace swarmex::sensors {

double cast_to_wall(const OccupancyGrid& grid, double ox, double oy, double dx, double dy,
                    double max_t, bool& hit) {
  const std::vector<std::uint8_t>& wall = grid.cells();
  double result = max_t;
  hit = false;
  traverse_ray(grid.geometry(), ox, oy, dx, dy, max_t, [&](std::int32_t cell, double t) {
    if (cell < 0 || wall[cell] != 0) {
      result = t;
      hit = true;
      return false;
    }
    return true;
  });
  return result;
}

double ray_circle(double ox, double oy, double dx, double dy, double cx, double cy, double r) {
  const double rx = cx - ox;
  const double ry = cy - oy;
  const double c = rx * rx + ry * ry - r * r;
  if (c <= 0.0) return std::numeric_limits<double>::infinity();  // origin inside: ignore
  const double b = rx * dx + ry * dy;
  if (b <= 0.0) return std::numeric_limits<double>::infinity();  // circle behind
  const double disc = b * b - c;
  if (disc < 0.0) return std::numeric_limits<double>::infinity();
  return b - std::sqrt(disc);
}

namespace {

// the cells a ray enters for 0 <= t <= d, ignoring walls (noisy readings)
void trace_cells(const GridGeometry& g, double ox, double oy, double dx, double dy, double d,
                 std::vector<std::int32_t>& cells) {
  traverse_ray(g, ox, oy, dx, dy, d, [&](std::int32_t cell, double) {
    cells.push_back(cell);
    return true;
  });
}

}  // namespace

void scan(const RangeSensorModel& model, const OccupancyGrid& grid, const RobotBodies& bodies,
          int self, const Pose& pose, const RandomStream& noise, const RandomStream& dropout,
          std::uint64_t tick, Scan& out, std::vector<int>& neighbours) {
  const BeamFan& fan = model.fan;
  const double max_range = fan.range_m;
  const GridGeometry& g = grid.geometry();
  const std::vector<std::uint8_t>& wall = grid.cells();
  out.reset(fan.size());
  // robots whose body can meet a beam
  neighbours.clear();
  if (bodies.index != nullptr) {
    bodies.index->within(pose.x, pose.y, max_range + bodies.radius_m, self, bodies.x, bodies.y,
                         neighbours);
  }
  const double ch = std::cos(pose.theta);
  const double sh = std::sin(pose.theta);
  for (int k = 0; k < fan.size(); ++k) {
    double dx, dy;
    fan.direction(ch, sh, k, dx, dy);
    double t_robot = std::numeric_limits<double>::infinity();
    for (int j : neighbours) {
      t_robot = std::min(t_robot, ray_circle(pose.x, pose.y, dx, dy, bodies.x[j], bodies.y[j],
                                             bodies.radius_m));
    }
    const double limit = std::min(max_range, t_robot);
    // walk the ground truth to the first wall, keeping the cells entered
    const std::size_t first = out.cells.size();
    double d = limit;
    bool wall_hit = false;
    traverse_ray(g, pose.x, pose.y, dx, dy, limit, [&](std::int32_t cell, double t) {
      out.cells.push_back(cell);
      if (cell < 0 || wall[cell] != 0) {
        d = t;
        wall_hit = true;
        return false;
      }
      return true;
    });
    std::uint8_t kind = wall_hit ? kHitWall : (t_robot <= max_range ? kHitRobot : kHitNone);
    // noise perturbs returns; a beam that met nothing stays a no-return
    if (model.noise_sigma_m > 0.0 && kind != kHitNone) {
      d = std::clamp(d + model.noise_sigma_m * noise.normal(tick, k), 0.0, max_range);
      if (d >= max_range) kind = kHitNone;
      out.cells.resize(first);
      trace_cells(g, pose.x, pose.y, dx, dy, d, out.cells);
    }
    if (model.dropout > 0.0 && dropout.uniform(tick, k) < model.dropout) {
      kind = kHitDropped;
      out.cells.resize(first);
    }
    out.range_m[k] = d;
    out.hit[k] = kind;
    out.end[k] = static_cast<std::int32_t>(out.cells.size());
  }
}

}  // namespace swarmex::sensors
