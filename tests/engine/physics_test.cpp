#include "engine/physics.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

using namespace swarmex;

TEST_CASE("an arc is integrated exactly", "[physics]") {
  // a full circle of radius v / w returns to the start
  const Command c{0.2, 0.5};
  Pose p{1, 1, 0.3};
  const int steps = 1000;
  const double dt = 2 * std::numbers::pi / c.w / steps;
  for (int k = 0; k < steps; ++k) p = physics::integrate_arc(p, c, dt);
  CHECK(p.x == Approx(1.0).margin(1e-9));
  CHECK(p.y == Approx(1.0).margin(1e-9));
  // a quarter turn from heading 0 ends at (r, r) relative, heading pi/2
  const Pose q = physics::integrate_arc({0, 0, 0}, {0.2, 0.5}, std::numbers::pi / 2 / 0.5);
  CHECK(q.x == Approx(0.4).margin(1e-12));
  CHECK(q.y == Approx(0.4).margin(1e-12));
  CHECK(q.theta == Approx(std::numbers::pi / 2));
  const Pose s = physics::integrate_arc({0, 0, std::numbers::pi / 4}, {0.1, 0.0}, 2.0);
  CHECK(s.x == Approx(0.2 / std::sqrt(2.0)));
  CHECK(s.y == Approx(0.2 / std::sqrt(2.0)));
}

namespace {

struct Scene {
  std::vector<double> x, y, px, py;
  std::vector<std::uint8_t> stalled;
  SpatialIndex index;
  std::vector<std::uint8_t> scratch;

  std::vector<std::uint8_t> resolve(int grain = 1) {
    index.build(x.data(), y.data(), static_cast<int>(x.size()), 1.0, 10, 10);
    physics::MoveSet m{x.data(), y.data(), px.data(), py.data(), stalled.data(), &index, 0.06,
                       0.12 + 0.05};
    physics::resolve_stalls(m, static_cast<int>(x.size()), grain, scratch);
    return stalled;
  }
};

}  // namespace

TEST_CASE("two robots moving into each other both stall", "[physics][collisions]") {
  Scene s{{1.0, 1.13}, {1.0, 1.0}, {1.01, 1.12}, {1.0, 1.0}, {0, 0}, {}, {}};
  CHECK(s.resolve() == std::vector<std::uint8_t>{1, 1});
}

TEST_CASE("a robot following a stalled one stalls too, and so on down the chain",
          "[physics][collisions]") {
  // robot 0 blocked by a wall (pre-stalled); 1 and 2 drive up behind it
  Scene s{{1.0, 1.125, 1.25}, {1, 1, 1}, {0.99, 1.115, 1.24}, {1, 1, 1}, {1, 0, 0}, {}, {}};
  CHECK(s.resolve() == std::vector<std::uint8_t>{1, 1, 1});
  // the same chain resolved in one sequential chunk gives the same answer
  Scene t{{1.0, 1.125, 1.25}, {1, 1, 1}, {0.99, 1.115, 1.24}, {1, 1, 1}, {1, 0, 0}, {}, {}};
  CHECK(t.resolve(100) == std::vector<std::uint8_t>{1, 1, 1});
}

TEST_CASE("a robot moving away frees the space it leaves", "[physics][collisions]") {
  // 1 follows 0 closely; both move the same way, so neither overlaps
  Scene s{{1.0, 1.125}, {1, 1}, {0.99, 1.115}, {1, 1}, {0, 0}, {}, {}};
  CHECK(s.resolve() == std::vector<std::uint8_t>{0, 0});
}
