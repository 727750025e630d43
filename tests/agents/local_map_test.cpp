#include "agents/local_map.h"

#include <catch2/catch.hpp>
#include <random>

#include "engine/raycast.h"

using namespace swarmex;

namespace {

const GridGeometry kGeo{100, 60, 0.02};

ScanCell cell_at(int ix, int iy) {
  return {static_cast<std::uint16_t>(ix), static_cast<std::uint16_t>(iy)};
}

// a one-beam scan straight along +x from (0.51, 0.61), its cells traced as
// the range sensor traces them
Scan one_beam(double range, std::uint8_t hit) {
  Scan s;
  s.reset(1);
  s.range_m[0] = range;
  s.hit[0] = hit;
  if (hit != kHitDropped) {
    traverse_ray(kGeo, 0.51, 0.61, 1.0, 0.0, range, [&](std::int32_t c, double, int ix, int iy) {
      s.cells.push_back(c < 0 ? ScanCell{} : cell_at(ix, iy));
      return true;
    });
  }
  s.end[0] = static_cast<std::int32_t>(s.cells.size());
  return s;
}

// beams along row 30 from cell 25, each to its (last cell, hit)
Scan row_beams(std::initializer_list<std::pair<int, std::uint8_t>> beams) {
  Scan s;
  s.reset(static_cast<int>(beams.size()));
  int k = 0;
  for (const auto& [last, hit] : beams) {
    for (int ix = 25; ix <= last; ++ix) s.cells.push_back(cell_at(ix, 30));
    s.end[k] = static_cast<std::int32_t>(s.cells.size());
    s.hit[k++] = hit;
  }
  return s;
}

struct OneBeam {
  void scan(LocalMap& map, double range, std::uint8_t hit) const {
    map.integrate(one_beam(range, hit), nullptr);
  }
};

std::uint8_t cell(const LocalMap& m, int ix, int iy) { return m.at(m.geometry().index(ix, iy)); }

LocalMap random_map(std::uint32_t seed) {
  std::mt19937 rng(seed);
  LocalMap m(kGeo);
  std::vector<CellUpdate> ups;
  for (int k = 0; k < 2000; ++k) {
    ups.push_back({static_cast<std::int32_t>(rng() % kGeo.cell_count()),
                   static_cast<std::uint8_t>(1 + rng() % 3)});
  }
  m.apply(ups.data(), ups.size(), nullptr);
  return m;
}

LocalMap join(const LocalMap& a, const LocalMap& b) {
  LocalMap out = a;
  out.join(b, nullptr);
  return out;
}

}  // namespace

TEST_CASE("a max-range beam frees its path and marks a frontier at its end", "[local_map]") {
  LocalMap m(kGeo);
  OneBeam b;
  b.scan(m, 1.0, kHitNone);
  // robot cell 25, end point x = 1.51 in cell 75
  for (int ix = 25; ix < 75; ++ix) CHECK(cell(m, ix, 30) == kFree);
  CHECK(cell(m, 75, 30) == kFrontier);
  CHECK(cell(m, 76, 30) == kUnknown);
  CHECK(cell(m, 25, 31) == kUnknown);
  CHECK(m.frontier_count() == 1);
  // a longer beam later passes through the frontier and erases it
  b.scan(m, 1.2, kHitNone);
  CHECK(cell(m, 75, 30) == kFree);
  CHECK(cell(m, 85, 30) == kFrontier);
  CHECK(m.frontier_count() == 1);
}

TEST_CASE("a wall hit marks its end cell WALL, a robot hit leaves it", "[local_map]") {
  LocalMap m(kGeo);
  OneBeam b;
  b.scan(m, 0.50, kHitWall);  // end point x = 1.01, inside cell 50
  CHECK(cell(m, 49, 30) == kFree);
  CHECK(cell(m, 50, 30) == kWall);
  LocalMap r(kGeo);
  b.scan(r, 0.3, kHitRobot);  // end point x = 0.81, cell 40
  CHECK(cell(r, 39, 30) == kFree);
  CHECK(cell(r, 40, 30) == kUnknown);
  CHECK(r.frontier_count() == 0);
}

TEST_CASE("frontier marks only where the end cell was UNKNOWN", "[local_map]") {
  LocalMap m(kGeo);
  OneBeam b;
  b.scan(m, 1.2, kHitNone);
  b.scan(m, 1.0, kHitNone);  // end cell 75 is already FREE
  CHECK(cell(m, 75, 30) == kFree);
  b.scan(m, 1.6, kHitWall);  // WALL at 105? beyond the grid: nothing out there
  CHECK(cell(m, 99, 30) == kFree);
  std::vector<CellChange> ch;
  LocalMap fresh(kGeo);
  fresh.integrate(one_beam(1.9, kHitDropped), &ch);
  CHECK(ch.empty());
}

TEST_CASE("beams apply in index order: a later beam frees a WALL an earlier one marked",
          "[local_map]") {
  // beam 0 stops short at cell 60 (a noisy reading); beam 1 passes through it
  const std::int32_t row = kGeo.index(0, 30);
  const Scan s = row_beams({{60, kHitWall}, {80, kHitNone}});
  LocalMap m(kGeo);
  std::vector<CellChange> ch;
  m.integrate(s, &ch);
  CHECK(m.at(row + 60) == kFree);
  CHECK(m.at(row + 80) == kFrontier);
  // the other way round the WALL stands
  const Scan r = row_beams({{80, kHitNone}, {60, kHitWall}});
  LocalMap n(kGeo);
  n.integrate(r, nullptr);
  CHECK(n.at(row + 60) == kWall);
  // a WALL freed by a later scan is a fall the map records for delta sharing
  int dropped = 0;
  n.integrate(one_beam(1.2, kHitNone), nullptr);
  n.for_each_tile_dropped_since(0, [&](int) { ++dropped; });
  CHECK(n.at(row + 60) == kFree);
  CHECK(dropped == 1);
}

TEST_CASE("the join is commutative, associative and idempotent", "[local_map][join]") {
  const LocalMap a = random_map(1), b = random_map(2), c = random_map(3);
  CHECK(join(a, b).dense() == join(b, a).dense());
  CHECK(join(join(a, b), c).dense() == join(a, join(b, c)).dense());
  CHECK(join(a, a).dense() == a.dense());
  // and it is the cell-wise maximum on UNKNOWN < FRONTIER < FREE < WALL
  const LocalMap ab = join(a, b);
  for (std::size_t k = 0; k < ab.dense().size(); ++k) {
    REQUIRE(ab.dense()[k] == std::max(a.dense()[k], b.dense()[k]));
  }
}

TEST_CASE("a FRONTIER the sender knows as explored is deleted at the receiver", "[local_map][join]") {
  LocalMap rx(kGeo), tx(kGeo);
  const std::int32_t c = kGeo.index(10, 10);
  const CellUpdate f{c, kFrontier}, e{c, kFree};
  rx.apply(&f, 1, nullptr);
  tx.apply(&e, 1, nullptr);
  const LocalMap out = join(rx, tx);
  CHECK(out.at(c) == kFree);
  CHECK(out.frontier_count() == 0);
  int seen = 0;
  out.for_each_frontier([&](double, double) { ++seen; });
  CHECK(seen == 0);
}

TEST_CASE("apply reports exactly the cells that rose", "[local_map]") {
  LocalMap m(kGeo);
  const CellUpdate ups[] = {{5, kFree}, {5, kFrontier}, {6, kWall}, {7, kUnknown}};
  std::vector<CellChange> ch;
  m.apply(ups, 4, &ch);
  REQUIRE(ch.size() == 2);
  CHECK(ch[0].cell == 5);
  CHECK(ch[0].after == kFree);
  CHECK(ch[1].cell == 6);
  CHECK(m.known_tiles() == 1);
}
