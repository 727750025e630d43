#include "engine/world.h"

#include <catch2/catch.hpp>
#include <random>

using namespace swarmex;

TEST_CASE("ground-truth free cells are counted per tile, edge tiles cut short", "[world]") {
  // 5 x 3 tiles of 32 cells, the last column and row cut short by the edge;
  // a third of the cells walls, at random
  const GridGeometry geo{150, 80, 0.02};
  OccupancyGrid truth(geo);
  std::mt19937 rng(3);
  for (int iy = 0; iy < geo.height; ++iy) {
    for (int ix = 0; ix < geo.width; ++ix) truth.set_wall(ix, iy, rng() % 3 == 0);
  }
  const std::vector<std::uint16_t> counts = ground_free_per_tile(truth);
  REQUIRE(counts.size() == 15u);
  std::vector<int> by_hand(15, 0);
  for (int iy = 0; iy < geo.height; ++iy) {
    for (int ix = 0; ix < geo.width; ++ix) by_hand[(iy / 32) * 5 + ix / 32] += !truth.is_wall(ix, iy);
  }
  for (int t = 0; t < 15; ++t) CHECK(counts[t] == by_hand[t]);
  CHECK(counts[14] < 22 * 16);  // the corner tile holds 22 x 16 cells
}
