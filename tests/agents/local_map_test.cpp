#include "agents/local_map.h"

#include <catch2/catch.hpp>
#include <numbers>
#include <random>

#include "agents/complete_tiles_probe.h"
#include "engine/raycast.h"
#include "engine/spatial_index.h"
#include "engine/world.h"
#include "sensors/range_sensor.h"
#include "test_support.h"

using namespace swarmex;

namespace {

const GridGeometry kGeo{100, 60, 0.02};

// a one-beam scan straight along +x from (0.51, 0.61), its end cell found
// as the range sensor finds it in open space
Scan one_beam(double range, std::uint8_t hit) {
  Scan s;
  s.reset(1);
  s.origin = GridRay::origin(kGeo, 0.51, 0.61);
  s.dir[0] = GridRay::dir(1.0, 0.0);
  s.range_m[0] = range;
  s.hit[0] = hit;
  GridRay ray(kGeo, s.origin, s.dir[0], range);
  test::run_ray(kGeo, ray);
  s.end[0] = {ray.ix(), ray.iy()};
  list_every_cell(s, kGeo);
  return s;
}

// beams along row 30 from the middle of cell 25, each to its (last cell, hit)
Scan row_beams(std::initializer_list<std::pair<int, std::uint8_t>> beams) {
  Scan s;
  s.reset(static_cast<int>(beams.size()));
  s.origin = GridRay::origin(kGeo, kGeo.center_x(25), kGeo.center_y(30));
  int k = 0;
  for (const auto& [last, hit] : beams) {
    s.dir[k] = GridRay::dir(1.0, 0.0);
    s.end[k] = {last, 30};
    s.hit[k++] = hit;
  }
  list_every_cell(s, kGeo);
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

// --- complete tiles (LocalMap::track_complete) ---

namespace {

// 5 x 3 tiles, the last column and row of tiles cut short by the grid's
// edge; random blocks inside, and a wall round the edge for odd seeds (for
// even ones beams end outside the grid)
OccupancyGrid cluttered(std::uint32_t seed) {
  const GridGeometry geo{150, 80, 0.02};
  OccupancyGrid g(geo);
  for (int ix = 0; ix < geo.width && seed % 2 == 1; ++ix) {
    g.set_wall(ix, 0, true);
    g.set_wall(ix, geo.height - 1, true);
  }
  for (int iy = 0; iy < geo.height && seed % 2 == 1; ++iy) {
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
  g.refresh_clearance();
  return g;
}

// calls f(ix, iy) for every grid cell of tile (tx, ty)
template <class F>
void for_each_cell_of_tile(const GridGeometry& g, int tx, int ty, F&& f) {
  for (int iy = ty * Tile::kSize; iy < std::min(g.height, (ty + 1) * Tile::kSize); ++iy) {
    for (int ix = tx * Tile::kSize; ix < std::min(g.width, (tx + 1) * Tile::kSize); ++ix) f(ix, iy);
  }
}

// every cell free in the ground truth is FREE in the map, tile by tile
bool complete_by_hand(const LocalMap& m, const OccupancyGrid& truth, int tx, int ty) {
  bool all = true;
  for_each_cell_of_tile(truth.geometry(), tx, ty, [&](int ix, int iy) {
    all = all && (truth.is_wall(ix, iy) || m.at(truth.geometry().index(ix, iy)) == kFree);
  });
  return all;
}

}  // namespace

TEST_CASE("scans that leave out complete tiles and FREE cells change no map and no change list",
          "[local_map][complete]") {
  const std::uint32_t seed = GENERATE(1u, 2u, 3u, 4u);
  INFO("seed " << seed);
  const OccupancyGrid truth = cluttered(seed);
  const GridGeometry& g = truth.geometry();
  const std::vector<std::uint16_t> free_cells = ground_free_per_tile(truth);
  const double deg = std::numbers::pi / 180;
  // an exact sensor, with beams dropped now and then
  const sensors::RangeSensorModel model{BeamFan(35, -170 * deg, 10 * deg, 2.0), 0.06, 0.0, 0.2};
  REQUIRE(model.exact());
  const RandomStream noise(seed, 0, Purpose::range_noise), drop(seed, 0, Purpose::beam_dropout);
  // two robots, each with a tracking map (copies of one, as a trial makes
  // them) and a plain one; every few scans the tracking maps merge each
  // other, as range sharing does. Other robots' bodies stand about, so
  // some beams end on a body.
  const int robots = 2;
  LocalMap tracking(g);
  tracking.track_complete(free_cells);
  std::vector<LocalMap> tracked(robots, tracking), walking(robots, tracking), plain(robots, LocalMap(g));
  std::mt19937 rng(seed);
  auto free_pose = [&] {
    int ix, iy;
    do {
      ix = static_cast<int>(rng() % g.width);
      iy = static_cast<int>(rng() % g.height);
    } while (truth.is_wall(ix, iy));
    return Pose{g.center_x(ix), g.center_y(iy), (rng() % 3600) * 0.1 * deg};
  };
  std::vector<double> bx, by;
  for (int b = 0; b < 6; ++b) {
    const Pose p = free_pose();
    bx.push_back(p.x);
    by.push_back(p.y);
  }
  SpatialIndex index;
  index.build(bx.data(), by.data(), static_cast<int>(bx.size()), 1.0, g.width_m(), g.height_m());
  const sensors::RobotBodies bodies{bx.data(), by.data(), &index, 0.06};
  std::vector<int> scratch;
  std::int64_t skipped = 0, thin_cells = 0, all_cells = 0, free_left_out = 0;
  int complete_seen = 0, robot_hits = 0, dropped = 0, outside = 0;
  for (int k = 0; k < 600; ++k) {
    const int i = k % robots;
    // the same scan listing every cell, and leaving out the cells of the
    // tiles the tracking map holds complete and the cells it holds FREE
    // (as trials take them)
    Scan scan, thin;
    const Pose pose = free_pose();
    sensors::scan(model, truth, bodies, -1, pose, noise, drop, static_cast<std::uint64_t>(k), scan, scratch);
    sensors::scan(model, truth, bodies, -1, pose, noise, drop, static_cast<std::uint64_t>(k), thin, scratch,
                  tracked[i].sensor_view());
    // and listing none: the map walks the beams itself (SensorView::all)
    Scan bare;
    sensors::scan(model, truth, bodies, -1, pose, noise, drop, static_cast<std::uint64_t>(k), bare, scratch,
                  SensorView::all());
    REQUIRE(bare.cells.empty());
    REQUIRE(bare.range_m == scan.range_m);
    REQUIRE(thin.range_m == scan.range_m);
    REQUIRE(thin.hit == scan.hit);
    for (int b = 0; b < static_cast<int>(scan.hit.size()); ++b) {
      REQUIRE((thin.end[b].ix == scan.end[b].ix && thin.end[b].iy == scan.end[b].iy));
    }
    // the thin scan lists, beam by beam, the full scan's cells but those
    for (int b = 0; b < static_cast<int>(scan.hit.size()); ++b) {
      std::vector<std::uint32_t> want, got;
      for (int c = scan.first_listed(b); c < scan.listed[b]; ++c) {
        const ScanCell cell = scan.cells[c];
        if (CompleteTilesProbe::complete(tracked[i], cell.ix >> Tile::kShift, cell.iy >> Tile::kShift)) continue;
        if (tracked[i].at(g.index(cell.ix, cell.iy)) == kFree) {
          ++free_left_out;
          continue;
        }
        want.push_back(cell.word());
      }
      for (int c = thin.first_listed(b); c < thin.listed[b]; ++c) got.push_back(thin.cells[c].word());
      REQUIRE(got == want);
    }
    thin_cells += static_cast<std::int64_t>(thin.cells.size());
    all_cells += static_cast<std::int64_t>(scan.cells.size());
    // the cells integrate() may skip: those in tiles complete beforehand
    for (int b = 0; b < static_cast<int>(scan.hit.size()); ++b) {
      robot_hits += scan.hit[b] == kHitRobot;
      dropped += scan.hit[b] == kHitDropped;
      outside += scan.hit[b] != kHitDropped && !g.inside(scan.end[b].ix, scan.end[b].iy);
    }
    for_each_scan_cell(scan, g, [&](int b, int ix, int iy) {
      if (ix == scan.end[b].ix && iy == scan.end[b].iy) return;
      skipped += CompleteTilesProbe::complete(tracked[i], ix >> Tile::kShift, iy >> Tile::kShift);
    });
    std::vector<CellChange> with, without;
    std::vector<CellChange> walked;
    tracked[i].integrate(thin, &with);
    walking[i].integrate(bare, &walked);
    plain[i].integrate(scan, &without);
    REQUIRE(walked.size() == without.size());
    REQUIRE(with.size() == without.size());
    for (std::size_t c = 0; c < with.size(); ++c) {
      REQUIRE(walked[c].cell == without[c].cell);
      REQUIRE(walked[c].after == without[c].after);
      REQUIRE(with[c].cell == without[c].cell);
      REQUIRE(with[c].before == without[c].before);
      REQUIRE(with[c].after == without[c].after);
    }
    if (k % 25 == 24) {
      tracked[i].join(tracked[1 - i], nullptr);
      walking[i].join(walking[1 - i], nullptr);
      plain[i].join(plain[1 - i], nullptr);
    }
    REQUIRE(tracked[i].dense() == plain[i].dense());
    REQUIRE(walking[i].dense() == plain[i].dense());
    for (int ty = 0; ty < tracked[i].tiles_y(); ++ty) {
      for (int tx = 0; tx < tracked[i].tiles_x(); ++tx) {
        const bool complete = CompleteTilesProbe::complete(tracked[i], tx, ty);
        REQUIRE(complete == complete_by_hand(tracked[i], truth, tx, ty));
        REQUIRE_FALSE(CompleteTilesProbe::complete(plain[i], tx, ty));
        complete_seen += complete;
      }
    }
  }
  // every case came up, and the skip was exercised on a good share of cells
  CHECK(robot_hits > 0);
  CHECK(dropped > 0);
  CHECK((seed % 2 == 1 || outside > 0));
  CHECK(complete_seen > 0);
  CHECK(skipped > 10000);
  CHECK(free_left_out > 10000);
  CHECK(thin_cells < all_cells - skipped / 2);  // the sensor left the complete tiles' cells out
}

TEST_CASE("a scan whose range spans more tiles than it asks about at once leaves out the same cells",
          "[local_map][complete]") {
  // a 12 m range on a 26 m grid: the box of tiles within range has more
  // than 1,024 tiles, so the sensor asks the map tile by tile
  const GridGeometry g{1300, 1300, 0.02};
  OccupancyGrid truth(g);
  std::mt19937 rng(9);
  for (int b = 0; b < 300; ++b) {
    const int x0 = static_cast<int>(rng() % (g.width - 10)), y0 = static_cast<int>(rng() % (g.height - 10));
    for (int iy = y0; iy < y0 + 6; ++iy) {
      for (int ix = x0; ix < x0 + 6; ++ix) truth.set_wall(ix, iy, true);
    }
  }
  truth.refresh_clearance();
  const double deg = std::numbers::pi / 180;
  const sensors::RangeSensorModel model{BeamFan(35, -170 * deg, 10 * deg, 12.0), 0.06, 0.0, 0.0};
  const RandomStream noise(9, 0, Purpose::range_noise), drop(9, 0, Purpose::beam_dropout);
  const sensors::RobotBodies no_bodies{};
  LocalMap map(g);
  std::vector<int> scratch;
  std::int64_t left_out = 0;
  for (int k = 0; k < 12; ++k) {
    int ix, iy;
    do {
      ix = 300 + static_cast<int>(rng() % 700);
      iy = 300 + static_cast<int>(rng() % 700);
    } while (truth.is_wall(ix, iy));
    const Pose pose{g.center_x(ix), g.center_y(iy), (rng() % 3600) * 0.1 * deg};
    Scan full, thin;
    sensors::scan(model, truth, no_bodies, -1, pose, noise, drop, static_cast<std::uint64_t>(k), full, scratch);
    sensors::scan(model, truth, no_bodies, -1, pose, noise, drop, static_cast<std::uint64_t>(k), thin, scratch,
                  map.sensor_view());
    for (int b = 0; b < static_cast<int>(full.hit.size()); ++b) {
      std::vector<std::uint32_t> want, got;
      for (int c = full.first_listed(b); c < full.listed[b]; ++c) {
        const ScanCell cell = full.cells[c];
        if (map.at(g.index(cell.ix, cell.iy)) == kFree) {
          ++left_out;
        } else {
          want.push_back(cell.word());
        }
      }
      for (int c = thin.first_listed(b); c < thin.listed[b]; ++c) got.push_back(thin.cells[c].word());
      REQUIRE(got == want);
    }
    map.integrate(full, nullptr);
  }
  CHECK(left_out > 1000);
}

TEST_CASE("the change log gives each tile changed since a cursor once, as the map holds it",
          "[local_map][change_log]") {
  const GridGeometry geo{560, 140, 0.02};  // 18 x 5 tiles, in two block columns
  // a short log is trimmed often, so older cursors fall back to the blocks
  const std::size_t keep = GENERATE(LocalMap::kNoChangeLog, std::size_t{4}, std::size_t{64}, LocalMap::kChangeLogKeep);
  INFO("change log keeps " << keep);
  std::mt19937 rng(7);
  LocalMap map(geo, keep), other(geo, keep);
  auto raise_some = [&](LocalMap& m) {  // cells in a random 40 x 40 window rise
    std::vector<CellUpdate> ups;
    const int x0 = static_cast<int>(rng() % (geo.width - 40)), y0 = static_cast<int>(rng() % (geo.height - 40));
    for (int k = 0; k < 30; ++k) {
      ups.push_back({geo.index(x0 + static_cast<int>(rng() % 40), y0 + static_cast<int>(rng() % 40)),
                     static_cast<std::uint8_t>(1 + rng() % 3)});
    }
    m.apply(ups.data(), ups.size(), nullptr);
  };
  // what the map held at a cursor: each tile's object and cells
  struct Saved {
    LocalMap::LogCursor at;
    std::vector<std::pair<const Tile*, std::array<std::uint64_t, Tile::kSize>>> tiles;
  };
  auto save = [&] {
    Saved s{map.cursor(), {}};
    for (int t = 0; t < map.tile_count(); ++t) {
      const Tile* p = map.tile(t);
      s.tiles.push_back({p, p == nullptr ? std::array<std::uint64_t, Tile::kSize>{} : p->rows});
    }
    return s;
  };
  std::vector<Saved> saved{save()};
  int fallbacks = 0;
  for (int op = 0; op < 400; ++op) {
    switch (rng() % 8) {
      case 0: raise_some(other); [[fallthrough]];
      case 1: map.join(other, nullptr); break;                    // installs
      case 2: map = LocalMap(map); break;                         // a copy carries on
      case 3: { LocalMap moved(std::move(map)); map = std::move(moved); } break;
      default: raise_some(map);
    }
    if (rng() % 3 == 0) saved.push_back(save());
    for (const Saved& s : saved) {
      // a tile changed since the cursor iff it is another object or holds other cells
      std::vector<int> want, got;
      for (int t = 0; t < map.tile_count(); ++t) {
        const Tile* p = map.tile(t);
        if (p != s.tiles[t].first || (p != nullptr && p->rows != s.tiles[t].second)) want.push_back(t);
      }
      map.for_each_tile_changed_since(s.at, [&](const Tile* c, int key) {
        REQUIRE(c == map.tile_by_key(key));
        got.push_back(map.index_of(key));
      });
      std::sort(got.begin(), got.end());
      REQUIRE(std::unique(got.begin(), got.end()) == got.end());  // each tile once
      REQUIRE(got == want);
      // (the log keeps at most 2 x keep entries and one version's)
      fallbacks += s.at.at + 2 * keep + static_cast<std::size_t>(map.tile_count()) < map.cursor().at;
    }
  }
  CHECK(saved.size() > 50);
  if (keep == 4) CHECK(fallbacks > 0);
  for (int t = 0; t < map.tile_count(); ++t) CHECK(map.index_of(map.key_of(t)) == t);
}

TEST_CASE("an install whose own record is not kept leaves the records before it", "[local_map][records]") {
  const GridGeometry geo{560, 140, 0.02};  // 18 x 5 tiles
  LocalMap map(geo);
  // a new tile (one FREE cell) at `tile`, numbered `mark` in sharing round `round`
  auto install_new = [&](int tile, std::uint32_t mark, std::uint32_t round) {
    TileRef t = TileRef::make();
    t.writable().set(0, 0, kFree);
    t.writable().recount();
    std::vector<TileUpdate> ups;
    ups.emplace_back(map.key_of(tile), std::move(t), nullptr, mark);
    map.install(ups.data(), ups.size(), nullptr, nullptr, round);
  };
  std::uint32_t round = 0;
  for (std::size_t k = 0; k < LocalMap::kKeepRecords; ++k) install_new(static_cast<int>(k), 1, ++round);
  REQUIRE(map.install_records() == LocalMap::kKeepRecords);
  install_new(40, 0, ++round);  // not numbered: the install makes no record
  CHECK(map.install_records() == LocalMap::kKeepRecords);
  install_new(41, 1, ++round);  // the oldest record goes for this one's
  CHECK(map.install_records() == LocalMap::kKeepRecords);
  install_new(42, 1, 0);  // outside a round: no record either
  CHECK(map.install_records() == LocalMap::kKeepRecords);
}
