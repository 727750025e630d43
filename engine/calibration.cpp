#include "engine/calibration.h"

#include <cmath>
#include <numbers>

#include "agents/controllers.h"
#include "agents/local_map.h"
#include "engine/world.h"
#include "sensors/range_sensor.h"

namespace swarmex {
namespace {

Scan scan_alone(const sensors::RangeSensorModel& model, const OccupancyGrid& grid,
                const Pose& pose) {
  Scan s;
  const RandomStream none(0, 0, Purpose::range_noise);
  sensors::RangeSensorModel clean = model;  // references are noise-free
  clean.noise_sigma_m = 0.0;
  clean.dropout = 0.0;
  std::vector<int> scratch;
  sensors::scan(clean, grid, sensors::RobotBodies{}, 0, pose, none, none, 0, s, scratch);
  return s;
}

}  // namespace

Calibration calibrate(const Spec& spec) {
  const sensors::RangeSensorModel model = sensor_model(spec);
  const double res = spec.resolution_m;
  const double range = model.fan.range_m;
  agents::ForceParams unit;
  unit.q_wall = 1.0;
  unit.q_frontier = 1.0;
  unit.radius_m = spec.robot_radius_m;
  Calibration cal;

  // a wall perpendicular to the heading, its face 1 m ahead
  {
    const int margin = static_cast<int>(std::ceil((range + 0.5) / res));
    const int to_wall = static_cast<int>(std::lround(1.0 / res));
    GridGeometry g{margin + to_wall + 10, 2 * margin + 1, res};
    OccupancyGrid grid(g);
    for (int iy = 0; iy < g.height; ++iy) {
      for (int ix = margin + to_wall; ix < g.width; ++ix) grid.set_wall(ix, iy, true);
    }
    const Pose pose{margin * res, g.center_y(margin), 0.0};
    const Scan s = scan_alone(model, grid, pose);
    agents::ControlInput in;
    in.pose = pose;
    in.fan = &model.fan;
    in.range_m = s.range_m.data();
    in.hit = s.hit.data();
    const double f = agents::wall_force(in, unit).norm();
    cal.q_wall = f > 0.0 ? 1.0 / f : 1.0;
  }

  // open space: the frontier marks one scan leaves within +-90 degrees
  {
    const int margin = static_cast<int>(std::ceil((range + 0.5) / res));
    GridGeometry g{2 * margin + 1, 2 * margin + 1, res};
    OccupancyGrid grid(g);
    const Pose pose{g.center_x(margin), g.center_y(margin), 0.0};
    const Scan s = scan_alone(model, grid, pose);
    LocalMap map(g);
    map.integrate(s, nullptr);
    Eigen::Vector2d f = Eigen::Vector2d::Zero();
    map.for_each_frontier([&](double fx, double fy) {
      const double bearing = std::atan2(fy - pose.y, fx - pose.x);
      if (std::fabs(bearing) <= std::numbers::pi / 2 + 1e-9) {
        agents::add_inverse_square(pose.x, pose.y, fx, fy, -1.0, unit.radius_m, f);
      }
    });
    const double n = f.norm();
    cal.q_frontier = n > 0.0 ? 1.0 / n : 1.0;
  }
  return cal;
}

}  // namespace swarmex
