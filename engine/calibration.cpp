#include "engine/calibration.h"

#include <cmath>
#include <numbers>

#include "agents/controllers.h"
#include "agents/local_map.h"
#include "engine/error.h"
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

// a calibration that cannot be done: the fault lies with the setting `key`
[[noreturn]] void refuse(const Spec& spec, const char* key, const char* why) {
  const SourceLocation at = spec.where(key);
  throw InputError(at.file, at.line, key, why);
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

  // a wall perpendicular to the heading, its face 1 m ahead (the robot
  // stands 1 m before the first wall column's edge, room to spare behind).
  // A hair more than 1 m: with a 2 m sensor, the beams at +-60 degrees meet
  // the face exactly at their range, and must read as no return whichever
  // way the ray's rounding (GridRay) falls
  {
    const int margin = static_cast<int>(std::ceil((range + 0.5) / res));
    const int face = static_cast<int>(std::ceil((range + 1.5) / res));
    GridGeometry g{face + 10, 2 * margin + 1, res};
    OccupancyGrid grid(g);
    for (int iy = 0; iy < g.height; ++iy) {
      for (int ix = face; ix < g.width; ++ix) grid.set_wall(ix, iy, true);
    }
    grid.refresh_clearance();
    const Pose pose{face * res - (1.0 + 1e-6), g.center_y(margin), 0.0};
    const Scan s = scan_alone(model, grid, pose);
    agents::ControlInput in;
    in.pose = pose;
    in.fan = &model.fan;
    in.range_m = s.range_m.data();
    in.hit = s.hit.data();
    const double f = agents::wall_force(in, unit).norm();
    if (!(f > 0.0)) {
      refuse(spec, "sensor.range_m",
             "no beam meets a wall 1 m ahead, so Q_wall cannot be calibrated: the sensor needs a "
             "range over 1 m and a beam within 60 degrees of the heading");
    }
    cal.q_wall = 1.0 / f;
  }

  // open space: the frontier marks one scan leaves within +-90 degrees
  {
    const int margin = static_cast<int>(std::ceil((range + 0.5) / res));
    GridGeometry g{2 * margin + 1, 2 * margin + 1, res};
    OccupancyGrid grid(g);
    grid.refresh_clearance();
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
    if (!(n > 0.0)) {
      refuse(spec, "sensor.first_bearing_deg",
             "no beam lies within 90 degrees of the heading, so Q_frontier cannot be calibrated");
    }
    cal.q_frontier = 1.0 / n;
  }
  return cal;
}

}  // namespace swarmex
