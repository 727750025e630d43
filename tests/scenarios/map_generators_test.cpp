#include "scenarios/generators/map_generators.h"

#include <catch2/catch.hpp>

#include "engine/png_io.h"
#include "test_paths.h"
#include "test_support.h"

using namespace swarmex;

namespace {
const GridGeometry kSeed{500, 500, 0.02};
}  // namespace
using test::wall_fraction;

TEST_CASE("generators are pure functions of geometry and seed", "[maps]") {
  for (const std::string& name : builtin_map_names()) {
    INFO(name);
    CHECK(generate_map(name, kSeed, 1).cells() == generate_map(name, kSeed, 1).cells());
  }
  CHECK(generate_map("caves", kSeed, 1).cells() != generate_map("caves", kSeed, 2).cells());
  CHECK(generate_map("rooms", kSeed, 1).cells() != generate_map("rooms", kSeed, 2).cells());
  CHECK_THROWS(generate_map("nowhere", kSeed, 1));
}

TEST_CASE("seed maps: free space is one region that holds the start corner", "[maps]") {
  for (const std::string& name : seed_map_names()) {
    INFO(name);
    const OccupancyGrid g = generate_map(name, kSeed, 1);
    CHECK_FALSE(g.disc_hits_wall(0.3, 0.3, 0.1));
    CHECK(g.is_wall(0, 0));  // boundary wall
    const auto reach = reachable_free_cells(g, {kSeed.index(15, 15)});
    std::int64_t reachable = 0, free = 0;
    for (std::size_t c = 0; c < reach.size(); ++c) {
      reachable += reach[c];
      free += g.cells()[c] == 0;
    }
    CHECK(static_cast<double>(reachable) / static_cast<double>(free) > 0.99);
  }
  CHECK(wall_fraction(generate_map("square", kSeed, 1)) < 0.05);
  CHECK(wall_fraction(generate_map("caves", kSeed, 1)) > 0.15);
}

TEST_CASE("the PNGs shipped in scenarios/maps are the built-in maps", "[maps]") {
  for (const std::string& name : seed_map_names()) {
    INFO(name);
    const GreyImage img = read_png_grey(test::source_dir() + "/scenarios/maps/" + name + ".png");
    CHECK(grid_from_image(img, kSeed).cells() == generate_map(name, kSeed, 1).cells());
  }
}

TEST_CASE("field: an open field of scattered obstacles at any size, the start corner open", "[maps]") {
  const GridGeometry big{2500, 2500, 0.02};  // 50 m
  const OccupancyGrid f = generate_field(big, 3);
  CHECK(f.cells() == generate_field(big, 3).cells());
  CHECK(f.cells() != generate_field(big, 4).cells());
  CHECK_FALSE(f.disc_hits_wall(0.8, 0.8, 0.6));
  const double walls = wall_fraction(f);
  CHECK(walls > 0.03);
  CHECK(walls < 0.15);
  const auto reach = reachable_free_cells(f, {big.index(40, 40)});
  std::int64_t reachable = 0;
  for (auto r : reach) reachable += r;
  CHECK(static_cast<double>(reachable) / static_cast<double>(big.cell_count()) > 0.8);
}
