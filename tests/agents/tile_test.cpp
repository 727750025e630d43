#include "agents/tile.h"

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "agents/local_map.h"
#include "test_support.h"

using namespace swarmex;

TEST_CASE("the row join is the cell-wise maximum of the 2-bit codes", "[tile]") {
  // every pair of cell values, in every lane, and random rows
  for (std::uint64_t a = 0; a < 4; ++a) {
    for (std::uint64_t b = 0; b < 4; ++b) {
      for (int lane = 0; lane < 32; ++lane) {
        const std::uint64_t j = join_rows(a << (2 * lane), b << (2 * lane));
        REQUIRE(j == (std::max(a, b) << (2 * lane)));
      }
    }
  }
  std::mt19937_64 rng(5);
  for (int k = 0; k < 10000; ++k) {
    const std::uint64_t a = rng(), b = rng(), j = join_rows(a, b);
    for (int lane = 0; lane < 32; ++lane) {
      REQUIRE(((j >> (2 * lane)) & 3) == std::max((a >> (2 * lane)) & 3, (b >> (2 * lane)) & 3));
    }
    REQUIRE(std::popcount(known_lanes(a)) + std::popcount(known_lanes(~a) & wall_lanes(~a)) == 32);
  }
}

TEST_CASE("a merged tile is shared, and a later change copies it first", "[tile][join]") {
  const GridGeometry geo{600, 100, 0.02};  // two blocks of tiles
  LocalMap a(geo), b(geo);
  const CellUpdate seen[] = {{geo.index(3, 4), kFree}, {geo.index(550, 90), kWall}};
  a.apply(seen, 2, nullptr);
  std::vector<CellChange> changes;
  b.join(a, &changes);
  REQUIRE(b.known_tiles() == 2);
  CHECK(b.tile(0) == a.tile(0));  // the very object: no copy
  CHECK(a.tile(0)->refs.load() == 2);
  REQUIRE(changes.size() == 1);  // of a merge only what became WALL is reported
  CHECK(changes[0].cell == geo.index(550, 90));
  // b writes: it copies; a keeps what it had
  const CellUpdate more{geo.index(5, 4), kWall};
  b.apply(&more, 1, nullptr);
  CHECK(b.tile(0) != a.tile(0));
  CHECK(a.at(geo.index(5, 4)) == kUnknown);
  CHECK(b.at(geo.index(5, 4)) == kWall);
  CHECK(b.at(geo.index(3, 4)) == kFree);
  CHECK(a.tile(0)->refs.load() == 1);
  // a copy of a whole map shares all its tiles
  const LocalMap c = b;
  CHECK(c.dense() == b.dense());
  CHECK(c.tile(0) == b.tile(0));
}

TEST_CASE("frontier cells are listed by block, tile, row and column", "[tile]") {
  // two blocks of 16 x 16 tiles across (the second sticking out past the
  // edge) and two up: cells in the block above come after both below
  const GridGeometry geo{600, 700, 0.02};
  LocalMap m(geo);
  const CellUpdate f[] = {{geo.index(590, 1), kFrontier}, {geo.index(40, 2), kFrontier},
                          {geo.index(7, 2), kFrontier},   {geo.index(9, 0), kFrontier},
                          {geo.index(3, 650), kFrontier}, {geo.index(580, 520), kFrontier},
                          {geo.index(100, 515), kFrontier}};
  m.apply(f, 7, nullptr);
  std::vector<std::pair<double, double>> got;
  m.for_each_frontier([&](double x, double y) { got.emplace_back(x, y); });
  const std::vector<std::pair<double, double>> want = {
      {geo.center_x(9), geo.center_y(0)},     {geo.center_x(7), geo.center_y(2)},
      {geo.center_x(40), geo.center_y(2)},    {geo.center_x(590), geo.center_y(1)},
      {geo.center_x(100), geo.center_y(515)}, {geo.center_x(3), geo.center_y(650)},
      {geo.center_x(580), geo.center_y(520)}};
  CHECK(got == want);
  CHECK(m.frontier_count() == 7);
}

TEST_CASE("a tile's counts, frontier sums and frontier rows always match its cells", "[tile]") {
  const GridGeometry geo{200, 120, 0.02};
  std::mt19937 rng(9);
  LocalMap a(geo), b(geo);
  for (int step = 0; step < 200; ++step) {
    // scans of short random beams (WALLs get freed again), joins both ways
    Scan scan;
    scan.reset(8);
    scan.origin = GridRay::origin(geo, 0.2 + 3.6 * (rng() % 1000) / 1000.0, 0.2 + 2.0 * (rng() % 1000) / 1000.0);
    for (int k = 0; k < 8; ++k) {
      const double a = (rng() % 3600) * std::numbers::pi / 1800;
      scan.dir[k] = GridRay::dir(std::cos(a), std::sin(a));
      GridRay ray(geo, scan.origin, scan.dir[k], 0.02 * (1 + rng() % 9));
      test::run_ray(geo, ray);
      scan.end[k] = {ray.ix(), ray.iy()};
      scan.hit[k] = rng() % 3 == 0 ? kHitWall : kHitNone;
    }
    list_every_cell(scan, geo);
    (step % 2 ? a : b).integrate(scan, nullptr);
    if (step % 7 == 0) a.join(b, nullptr);
    if (step % 11 == 0) b.join(a, nullptr);
  }
  int tiles = 0;
  for (const LocalMap* m : {&a, &b}) {
    std::int64_t frontiers = 0;
    m->for_each_tile([&](int, const Tile& t) {
      Tile fresh(t);
      fresh.recount();
      REQUIRE(t.known == fresh.known);
      REQUIRE(t.frontiers == fresh.frontiers);
      REQUIRE(t.frontier_col_sum == fresh.frontier_col_sum);
      REQUIRE(t.frontier_row_sum == fresh.frontier_row_sum);
      REQUIRE(t.frontier_rows == fresh.frontier_rows);
      frontiers += t.frontiers;
      ++tiles;
    });
    const std::vector<std::uint8_t> cells = m->dense();
    CHECK(frontiers == std::count(cells.begin(), cells.end(), kFrontier));
    CHECK(m->frontier_count() == frontiers);
  }
  CHECK(tiles > 10);
}
