#include "engine/settle.h"

#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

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

TEST_CASE("whichever robot the check starts from, all_settled answers as a check of every robot does",
          "[settle]") {
  // robots that drive and stop in turns, so the one found moving changes;
  // the reference checks every robot's whole window
  constexpr int kRobots = 7, kWindow = 6, kTicks = 400;
  SettleTracker s(kRobots, kWindow);
  std::vector<std::array<double, kRobots>> xs;
  std::uint64_t lcg = 12345;
  std::array<double, kRobots> x{}, y{};
  int answers_true = 0, answers_false = 0;
  for (int k = 0; k < kTicks; ++k) {
    for (int i = 0; i < kRobots; ++i) {
      lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
      // the robots move in turn, each in one stretch of 20 ticks in every
      // eight stretches (and in one stretch of the eight nobody moves)
      if (((k / 20 + i) % 8 == 0) && (lcg >> 60) < 12) x[i] += 0.3;
    }
    s.record(x.data(), y.data());
    xs.push_back(x);
    bool all = k >= kWindow;
    for (int i = 0; all && i < kRobots; ++i) {
      for (int a = k - kWindow; a <= k; ++a) all = all && std::fabs(xs[a][i] - xs[k - kWindow][i]) <= 0.5;
    }
    INFO("tick " << k);
    REQUIRE(s.all_settled(0.5) == all);
    (all ? answers_true : answers_false) += 1;
  }
  CHECK(answers_true > 10);
  CHECK(answers_false > 10);
}
