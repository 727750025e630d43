#include "engine/settle.h"

#include <catch2/catch.hpp>
#include <cmath>

using namespace swarmex;

TEST_CASE("a robot circling within the radius settles once a whole window is in", "[settle]") {
  SettleTracker s(1, 10);
  for (int k = 0; k <= 10; ++k) {
    const double x = 1 + 0.2 * std::cos(k), y = 1 + 0.2 * std::sin(k);
    CHECK_FALSE(s.all_settled(0.5));  // not before 11 positions (10 ticks)
    s.record(&x, &y);
  }
  CHECK(s.all_settled(0.5));
}

TEST_CASE("a robot that moved further than the radius within the window has not settled",
          "[settle]") {
  SettleTracker s(2, 10);
  for (int k = 0; k <= 30; ++k) {
    // robot 0 still; robot 1 drives 0.06 m a tick until tick 20, then stops
    const double x[2] = {1.0, 1.0 + 0.06 * std::min(k, 20)};
    const double y[2] = {1.0, 1.0};
    s.record(x, y);
    INFO("tick " << k);
    // the window [k - 10, k] spans more than 0.5 m of travel until tick 29
    const double travel = 0.06 * (std::min(k, 20) - std::min(std::max(k - 10, 0), 20));
    if (k >= 10) CHECK(s.all_settled(0.5) == (travel <= 0.5));
  }
  CHECK(s.all_settled(0.5));
}
