// Complete tiles (LocalMap::track_complete): a tile is complete exactly when
// every cell free in the ground truth is FREE in the map, and integrating
// scans while skipping complete tiles gives the same maps and the same
// change lists as integrating every cell.

#include <catch2/catch.hpp>
#include <numbers>
#include <random>

#include "agents/local_map.h"
#include "sensors/range_sensor.h"

using namespace swarmex;

namespace {

// 5 x 3 tiles, the last column and row of tiles cut short by the grid's
// edge; a wall round the edge and random blocks inside
OccupancyGrid cluttered(std::uint32_t seed) {
  const GridGeometry geo{150, 80, 0.02};
  OccupancyGrid g(geo);
  for (int ix = 0; ix < geo.width; ++ix) {
    g.set_wall(ix, 0, true);
    g.set_wall(ix, geo.height - 1, true);
  }
  for (int iy = 0; iy < geo.height; ++iy) {
    g.set_wall(0, iy, true);
    g.set_wall(geo.width - 1, iy, true);
  }
  std::mt19937 rng(seed);
  for (int b = 0; b < 12; ++b) {
    const int x0 = 5 + static_cast<int>(rng() % (geo.width - 15));
    const int y0 = 5 + static_cast<int>(rng() % (geo.height - 15));
    const int side = 2 + static_cast<int>(rng() % 8);
    for (int iy = y0; iy < y0 + side; ++iy) {
      for (int ix = x0; ix < x0 + side; ++ix) g.set_wall(ix, iy, true);
    }
  }
  return g;
}

// every cell free in the ground truth is FREE in the map, tile by tile
bool complete_by_hand(const LocalMap& m, const OccupancyGrid& truth, int tx, int ty) {
  const GridGeometry& g = truth.geometry();
  for (int iy = ty * Tile::kSize; iy < std::min(g.height, (ty + 1) * Tile::kSize); ++iy) {
    for (int ix = tx * Tile::kSize; ix < std::min(g.width, (tx + 1) * Tile::kSize); ++ix) {
      if (!truth.is_wall(ix, iy) && m.at(g.index(ix, iy)) != kFree) return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("ground-truth free cells are counted per tile, edge tiles cut short", "[local_map][complete]") {
  const OccupancyGrid truth = cluttered(3);
  const std::vector<std::uint16_t> counts = ground_free_per_tile(truth);
  const GridGeometry& g = truth.geometry();
  REQUIRE(counts.size() == 5u * 3u);
  for (int ty = 0; ty < 3; ++ty) {
    for (int tx = 0; tx < 5; ++tx) {
      int free = 0;
      for (int iy = ty * 32; iy < std::min(g.height, ty * 32 + 32); ++iy) {
        for (int ix = tx * 32; ix < std::min(g.width, tx * 32 + 32); ++ix) free += !truth.is_wall(ix, iy);
      }
      CHECK(counts[ty * 5 + tx] == free);
    }
  }
}

TEST_CASE("skipping complete tiles changes no map and no change list", "[local_map][complete]") {
  const std::uint32_t seed = GENERATE(1u, 2u, 3u);
  INFO("seed " << seed);
  const OccupancyGrid truth = cluttered(seed);
  const GridGeometry& g = truth.geometry();
  const std::vector<std::uint16_t> free_cells = ground_free_per_tile(truth);
  const double deg = std::numbers::pi / 180;
  const sensors::RangeSensorModel model{BeamFan(35, -170 * deg, 10 * deg, 2.0), 0.06, 0.0, 0.0};
  const RandomStream none(1, 0, Purpose::range_noise);
  // two robots each with a tracking map and a plain one; every few scans
  // the tracking maps merge each other, as range sharing does
  const int robots = 2;
  std::vector<LocalMap> tracked(robots, LocalMap(g)), plain(robots, LocalMap(g));
  for (LocalMap& m : tracked) m.track_complete(free_cells.data());
  std::mt19937 rng(seed);
  std::vector<int> scratch;
  std::int64_t skipped = 0;
  int complete_seen = 0;
  for (int k = 0; k < 600; ++k) {
    const int i = k % robots;
    int ix, iy;
    do {
      ix = static_cast<int>(rng() % g.width);
      iy = static_cast<int>(rng() % g.height);
    } while (truth.is_wall(ix, iy));
    const Pose pose{g.center_x(ix), g.center_y(iy), (rng() % 3600) * 0.1 * deg};
    Scan scan;
    sensors::scan(model, truth, sensors::RobotBodies{}, 0, pose, none, none, 0, scan, scratch);
    // the cells integrate() may skip: those in tiles complete beforehand
    for (int b = 0; b < static_cast<int>(scan.hit.size()); ++b) {
      for (int c = scan.begin_of(b); c + 1 < scan.end[b]; ++c) {
        skipped += tracked[i].complete(scan.cells[c].ix >> Tile::kShift, scan.cells[c].iy >> Tile::kShift);
      }
    }
    std::vector<CellChange> with, without;
    tracked[i].integrate(scan, &with);
    plain[i].integrate(scan, &without);
    REQUIRE(with.size() == without.size());
    for (std::size_t c = 0; c < with.size(); ++c) {
      REQUIRE(with[c].cell == without[c].cell);
      REQUIRE(with[c].before == without[c].before);
      REQUIRE(with[c].after == without[c].after);
    }
    if (k % 25 == 24) {
      tracked[i].join(tracked[1 - i], nullptr);
      plain[i].join(plain[1 - i], nullptr);
    }
    REQUIRE(tracked[i].dense() == plain[i].dense());
    for (int ty = 0; ty < tracked[i].tiles_y(); ++ty) {
      for (int tx = 0; tx < tracked[i].tiles_x(); ++tx) {
        REQUIRE(tracked[i].complete(tx, ty) == complete_by_hand(tracked[i], truth, tx, ty));
        REQUIRE_FALSE(plain[i].complete(tx, ty));
        complete_seen += tracked[i].complete(tx, ty);
      }
    }
  }
  // the skip was exercised, on a good share of the cells
  CHECK(complete_seen > 0);
  CHECK(skipped > 10000);
}
