#include "engine/calibration.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "agents/controllers.h"
#include "engine/error.h"

using namespace swarmex;

TEST_CASE("Q_wall and Q_frontier match the analytic reference configurations", "[calibration]") {
  const Spec spec = parse_scenario("", "x");
  const Calibration cal = calibrate(spec);
  const double deg = std::numbers::pi / 180;
  // wall 1 m ahead: beams within +-50 degrees hit at 1 / cos(b) (those at
  // +-60 meet it at exactly the maximum range, which is no closer than it);
  // the force along each beam is cos(b)^2, so |F| = sum cos(b)^3
  double wall = 0;
  for (int k = -5; k <= 5; ++k) wall += std::pow(std::cos(10 * k * deg), 3);
  CHECK(cal.q_wall == Approx(1.0 / wall).epsilon(1e-5));
  // frontier marks at ~2 m on the beams within +-90 degrees: |F| ~ sum cos(b) / 4
  double front = 0;
  for (int k = -9; k <= 9; ++k) front += std::cos(10 * k * deg) / 4.0;
  CHECK(cal.q_frontier == Approx(1.0 / front).epsilon(0.03));
}

TEST_CASE("calibrated strengths follow the sensor's range", "[calibration]") {
  const Calibration a = calibrate(parse_scenario("", "x"));
  const Calibration b = calibrate(parse_scenario("[sensor]\nrange_m = 3.0\n", "x"));
  CHECK(b.q_frontier == Approx(a.q_frontier * 9.0 / 4.0).epsilon(0.03));
  CHECK(b.q_wall < a.q_wall);  // more beams reach a wall 1 m away
}

TEST_CASE("the reference wall is 1 m ahead at any resolution", "[calibration]") {
  const double deg = std::numbers::pi / 180;
  double wall = 0;
  for (int k = -5; k <= 5; ++k) wall += std::pow(std::cos(10 * k * deg), 3);
  for (const char* res : {"resolution_m=0.03", "resolution_m=0.07"}) {
    INFO(res);
    const Calibration c = calibrate(parse_scenario("", "x", {res}));
    CHECK(c.q_wall == Approx(1.0 / wall).epsilon(1e-5));
  }
}

TEST_CASE("a sensor that cannot see the reference configurations is refused", "[calibration][bad-input]") {
  CHECK_THROWS_AS(calibrate(parse_scenario("", "x", {"sensor.range_m=0.9"})), InputError);
  CHECK_THROWS_AS(calibrate(parse_scenario("", "x", {"sensor.beams=1", "sensor.first_bearing_deg=180"})),
                  InputError);
}
