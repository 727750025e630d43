#include "comms/sharing.h"

#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "engine/parallel.h"
#include "test_support.h"

using namespace swarmex;

namespace {
// every tile's reference count is the number of maps that hold it: no
// reference leaked, none dropped twice (a tile sits at one index of a map)
void check_reference_counts(const std::vector<LocalMap>& maps) {
  std::map<const Tile*, int> holders;
  for (const LocalMap& m : maps) m.for_each_tile([&](int, const Tile& t) { ++holders[&t]; });
  for (const auto& [t, n] : holders) REQUIRE(t->refs.load() == n);
}

// a scan of short beams in random directions from a random point (to the
// grid's edge at most), into `map` and its dense copy by the model's rules
// (so WALLs can be freed again, as with noise); returns how many WALLs it
// freed
long scan_randomly(std::mt19937& rng, const GridGeometry& geo, LocalMap& map, std::vector<std::uint8_t>& dense) {
  Scan scan;
  scan.reset(6);
  scan.origin = GridRay::origin(geo, (rng() % (100 * geo.width)) * geo.resolution_m / 100,
                                (rng() % (100 * geo.height)) * geo.resolution_m / 100);
  for (int b = 0; b < 6; ++b) {
    const double a = (rng() % 3600) * std::numbers::pi / 1800;
    scan.dir[b] = GridRay::dir(std::cos(a), std::sin(a));
    GridRay ray(geo, scan.origin, scan.dir[b], geo.resolution_m * (rng() % 600) / 100);
    test::run_ray(geo, ray);
    scan.end[b] = {ray.ix(), ray.iy()};
    scan.hit[b] = rng() % 2 ? kHitWall : kHitNone;
  }
  list_every_cell(scan, geo);
  map.integrate(scan, nullptr);
  long drops = 0;
  for_each_scan_cell(scan, geo, [&](int b, int ix, int iy) {
    if (!geo.inside(ix, iy)) return;  // (a beam's end at the edge)
    std::uint8_t& c = dense[geo.index(ix, iy)];
    if (ix != scan.end[b].ix || iy != scan.end[b].iy) {
      drops += c == kWall;
      c = kFree;
    } else if (scan.hit[b] == kHitWall) {
      c = kWall;
    } else if (c == kUnknown) {
      c = kFrontier;
    }
  });
  return drops;
}
}  // namespace

TEST_CASE("delta sharing equals the dense full-map join on random histories", "[sharing]") {
  const GridGeometry geo{560, 70, 0.02};  // two blocks of tiles
  const int robots = 5;
  // a short change log makes senders fall back to their blocks' stamps
  const std::size_t keep = GENERATE(LocalMap::kNoChangeLog, std::size_t{4}, std::size_t{64}, LocalMap::kChangeLogKeep);
  // in rounds, receivers pool the tiles they join
  const bool rounds = GENERATE(false, true);
  INFO("change log keeps " << keep << (rounds ? ", in rounds" : ""));
  std::mt19937 rng(42);
  std::vector<LocalMap> maps(robots, LocalMap(geo, keep));
  std::vector<std::vector<std::uint8_t>> dense(robots, std::vector<std::uint8_t>(geo.cell_count(), 0));
  comms::RangeSharing sharing(robots);
  std::vector<comms::ShareStats> stats(robots);
  long drops = 0;
  for (int step = 0; step < 300; ++step) {
    // a few robots scan: beams of random cells near a random point, applied
    // by the model's rules (so WALLs can be freed again, as with noise)
    for (int i = 0; i < robots; ++i) {
      if (rng() % 3 != 0) continue;
      drops += scan_randomly(rng, geo, maps[i], dense[i]);
    }
    // synchronous exchange: receivers collect from what neighbours knew before
    std::vector<std::vector<TileUpdate>> inbox(robots);
    std::vector<std::vector<std::uint8_t>> before = dense;
    if (rounds) sharing.begin_round();
    for (int i = 0; i < robots; ++i) {
      std::vector<int> nb;
      for (int j = 0; j < robots; ++j) {
        if (j != i && rng() % 2 == 0) nb.push_back(j);
      }
      sharing.collect(i, maps, nb.data(), static_cast<int>(nb.size()), inbox[i], stats[i]);
      for (int j : nb) {
        for (std::size_t c = 0; c < dense[i].size(); ++c) dense[i][c] = std::max(dense[i][c], before[j][c]);
      }
    }
    if (rounds) {
      sharing.end_collect();
      for (int i = 0; i < robots; ++i) sharing.install(maps[i], inbox[i]);
      sharing.end_round();
    } else {
      for (int i = 0; i < robots; ++i) maps[i].install(inbox[i].data(), inbox[i].size(), nullptr);
    }
    for (int i = 0; i < robots; ++i) REQUIRE(maps[i].dense() == dense[i]);
    check_reference_counts(maps);
  }
  CHECK(drops > 0);
  for (const auto& s : stats) {
    CHECK(s.messages > 0);
    CHECK(s.bytes >= s.messages * comms::kHeaderBytes);
  }
}

TEST_CASE("receivers that join a tile alike in one round hold one tile object", "[sharing]") {
  const GridGeometry geo{64, 32, 0.02};  // tiles 0 and 1, side by side
  // robot 0 knows the left half of both tiles, robot 1 the right half, in
  // the same pattern, so both tiles join to the same content
  std::vector<LocalMap> maps(4, LocalMap(geo));
  std::vector<CellUpdate> left, right;
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 16; ++x) {
      for (int tile = 0; tile < 2; ++tile) {
        left.push_back({geo.index(32 * tile + x, y), kFree});
        right.push_back({geo.index(32 * tile + 16 + x, y), (x + y) % 5 == 0 ? kWall : kFree});
      }
    }
  }
  maps[0].apply(left.data(), left.size(), nullptr);
  maps[1].apply(right.data(), right.size(), nullptr);
  comms::RangeSharing sharing(4);
  std::vector<comms::ShareStats> stats(4);
  const int both[] = {0, 1};
  const bool pooled = GENERATE(false, true);
  std::vector<std::vector<TileUpdate>> inbox(4);
  if (pooled) sharing.begin_round();
  for (int i : {2, 3}) sharing.collect(i, maps, both, 2, inbox[i], stats[i]);
  if (pooled) {
    sharing.end_collect();
    for (int i : {2, 3}) sharing.install(maps[i], inbox[i]);
    sharing.end_round();
  } else {
    for (int i : {2, 3}) maps[i].install(inbox[i].data(), inbox[i].size(), nullptr);
  }
  CHECK(maps[2].dense() == maps[3].dense());
  REQUIRE(maps[2].tile(0) != nullptr);
  // one object only where pooled, and never one object at two indices
  CHECK((maps[2].tile(0) == maps[3].tile(0)) == pooled);
  CHECK((maps[2].tile(1) == maps[3].tile(1)) == pooled);
  CHECK(maps[2].tile(0) != maps[2].tile(1));
  check_reference_counts(maps);
}

TEST_CASE("receivers collecting at once on many threads pool one tile object each", "[sharing]") {
  const GridGeometry geo{64, 32, 0.02};
  const int receivers = 64;
  std::vector<LocalMap> maps(2 + receivers, LocalMap(geo));
  std::vector<CellUpdate> a, b;
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 64; ++x) {  // (both tiles alike: the pool must still keep them apart)
      const int col = x % 32;
      ((col + y) % 2 ? a : b).push_back({geo.index(x, y), (col * y) % 7 == 0 ? kWall : kFree});
    }
  }
  maps[0].apply(a.data(), a.size(), nullptr);
  maps[1].apply(b.data(), b.size(), nullptr);
  comms::RangeSharing sharing(2 + receivers);
  std::vector<comms::ShareStats> stats(2 + receivers);
  std::vector<std::vector<TileUpdate>> inbox(2 + receivers);
  const int both[] = {0, 1};
  sharing.begin_round();
  with_threads(8, [&] {
    for_each_index(receivers, 1, [&](int k) { sharing.collect(2 + k, maps, both, 2, inbox[2 + k], stats[2 + k]); });
  });
  sharing.end_collect();
  with_threads(8, [&] {
    for_each_index(receivers, 1, [&](int k) { sharing.install(maps[2 + k], inbox[2 + k]); });
  });
  sharing.end_round();
  LocalMap dense_join(geo);
  dense_join.join(maps[0], nullptr);
  dense_join.join(maps[1], nullptr);
  for (int i = 2; i < 2 + receivers; ++i) {
    REQUIRE(maps[i].dense() == dense_join.dense());
    for (int t = 0; t < 2; ++t) CHECK(maps[i].tile(t) == maps[2].tile(t));  // one object a tile
  }
  CHECK(maps[2].tile(0) != maps[2].tile(1));
  check_reference_counts(maps);
}

TEST_CASE("receivers that take their neighbours' install records get what reading the logs gives", "[sharing]") {
  // the same history shared twice: in rounds, where receivers take the
  // installs of the last rounds as bitsets (LocalMap::InstallRecord), and
  // outside rounds, where they read every log entry; a receiver meets a
  // neighbour again after up to 20 rounds, past the records kept
  const GridGeometry geo{560, 70, 0.02};
  const int robots = 12;
  std::mt19937 rng(7);
  std::vector<LocalMap> in_rounds(robots, LocalMap(geo)), by_log(robots, LocalMap(geo));
  std::vector<std::vector<std::uint8_t>> dense(robots, std::vector<std::uint8_t>(geo.cell_count(), 0));
  comms::RangeSharing rounds(robots), log(robots);
  std::vector<comms::ShareStats> stats_rounds(robots), stats_log(robots);
  long taken = 0, new_walls = 0;
  for (int step = 0; step < 200; ++step) {
    for (int i = 0; i < robots; ++i) {
      if (rng() % 2 != 0) continue;
      std::mt19937 again = rng;  // (the same scan into both maps)
      scan_randomly(rng, geo, in_rounds[i], dense[i]);
      scan_randomly(again, geo, by_log[i], dense[i]);
    }
    std::vector<std::vector<TileUpdate>> inbox_rounds(robots), inbox_log(robots);
    // the cells that the merge makes WALL, as the round's collect tells
    // them and as an install outside a round does
    std::vector<std::vector<CellChange>> walls_rounds(robots), walls_log(robots);
    std::vector<std::vector<std::uint8_t>> before(robots);
    rounds.begin_round();
    for (int i = 0; i < robots; ++i) {
      std::vector<int> nb;
      for (int j = 0; j < robots; ++j) {
        if (j != i && rng() % (1 + (i + j) % 20) == 0) nb.push_back(j);
      }
      rounds.collect(i, in_rounds, nb.data(), static_cast<int>(nb.size()), inbox_rounds[i], stats_rounds[i],
                     &walls_rounds[i]);
      log.collect(i, by_log, nb.data(), static_cast<int>(nb.size()), inbox_log[i], stats_log[i]);
    }
    rounds.end_collect();
    for (int i = 0; i < robots; ++i) {
      before[i] = in_rounds[i].dense();
      rounds.install(in_rounds[i], inbox_rounds[i]);
      by_log[i].install(inbox_log[i].data(), inbox_log[i].size(), &walls_log[i]);
    }
    rounds.end_round();
    auto by_cell = [](std::vector<CellChange> v) {
      std::sort(v.begin(), v.end(), [](const CellChange& a, const CellChange& b) { return a.cell < b.cell; });
      std::vector<std::array<int, 3>> out;
      for (const CellChange& c : v) out.push_back({c.cell, c.before, c.after});
      return out;
    };
    for (int i = 0; i < robots; ++i) {
      const std::vector<std::uint8_t> after = in_rounds[i].dense();
      std::vector<std::array<int, 3>> want;
      for (int c = 0; c < geo.cell_count(); ++c) {
        if (after[c] == kWall && before[i][c] != kWall) want.push_back({c, before[i][c], kWall});
      }
      REQUIRE(by_cell(walls_rounds[i]) == want);
      REQUIRE(by_cell(walls_log[i]) == want);
      new_walls += static_cast<long>(want.size());
      REQUIRE(after == by_log[i].dense());
      REQUIRE(stats_rounds[i].bytes == stats_log[i].bytes);
      REQUIRE(stats_rounds[i].messages == stats_log[i].messages);
    }
    check_reference_counts(in_rounds);
    for (const LocalMap& m : in_rounds) taken += static_cast<long>(m.install_records());
  }
  CHECK(taken > 0);      // (installs were recorded)
  CHECK(new_walls > 0);  // (and merges made walls)
}

TEST_CASE("the radio hears every robot in range by default", "[sharing][radio]") {
  const comms::Radio radio;
  CHECK(radio.hears_all());
  CHECK_FALSE(comms::Radio{3, 0.0}.hears_all());
  CHECK_FALSE(comms::Radio{0, 0.1}.hears_all());
}

TEST_CASE("a radio with at most K partners hears the K nearest, ties by lower id", "[sharing][radio]") {
  // robot 0 at the origin; 1..6 at distances 3, 1, 2, 1, 4, 2 m
  const std::vector<double> x = {0, 3, 0, -2, 1, 0, 0};
  const std::vector<double> y = {0, 0, 1, 0, 0, -4, 2};
  const std::vector<int> in_range = {1, 2, 3, 4, 5, 6};
  std::vector<int> heard;
  comms::hear({1, 0.0}, 7, 0, 0, x.data(), y.data(), in_range, heard);
  CHECK(heard == std::vector<int>{2});  // 2 and 4 tie at 1 m: the lower id
  comms::hear({3, 0.0}, 7, 0, 0, x.data(), y.data(), in_range, heard);
  CHECK(heard == std::vector<int>{2, 3, 4});  // then 3 and 6 tie at 2 m
  comms::hear({4, 0.0}, 7, 0, 0, x.data(), y.data(), in_range, heard);
  CHECK(heard == std::vector<int>{2, 3, 4, 6});
  comms::hear({6, 0.0}, 7, 0, 0, x.data(), y.data(), in_range, heard);
  CHECK(heard == in_range);
  comms::hear({50, 0.0}, 7, 0, 0, x.data(), y.data(), in_range, heard);
  CHECK(heard == in_range);
}

namespace {
// robots 0..n-1 on the x axis, `spacing` apart, and the ids of all but robot 0
struct RobotsOnALine {
  std::vector<double> x, y;
  std::vector<int> others;
  RobotsOnALine(int n, double spacing) : x(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n), 0.0) {
    for (int i = 0; i < n; ++i) x[i] = spacing * i;
    for (int i = 1; i < n; ++i) others.push_back(i);
  }
};
}  // namespace

TEST_CASE("a lossy radio drops each message by its own draw, at the rate asked", "[sharing][radio]") {
  const RobotsOnALine line(2001, 0.001);
  const std::vector<double>& x = line.x;
  const std::vector<double>& y = line.y;
  const std::vector<int>& all = line.others;
  std::vector<int> odd;
  for (int j : all) {
    if (j % 2 == 1) odd.push_back(j);
  }
  for (double p : {0.1, 0.5, 0.9}) {
    std::vector<int> heard, again;
    constexpr int kTicks = 20;
    long kept = 0;
    for (std::uint64_t tick = 0; tick < kTicks; ++tick) {
      comms::hear({0, p}, 42, tick, 0, x.data(), y.data(), all, heard);
      REQUIRE(std::is_sorted(heard.begin(), heard.end()));
      kept += static_cast<long>(heard.size());
      // the same draw again, and a sender's fate does not hang on who
      // else is in range
      comms::hear({0, p}, 42, tick, 0, x.data(), y.data(), all, again);
      REQUIRE(again == heard);
      comms::hear({0, p}, 42, tick, 0, x.data(), y.data(), odd, again);
      std::vector<int> heard_odd;
      for (int j : heard) {
        if (j % 2 == 1) heard_odd.push_back(j);
      }
      REQUIRE(again == heard_odd);
    }
    const double n = kTicks * static_cast<double>(all.size());
    const double rate = 1.0 - static_cast<double>(kept) / n;
    INFO("loss " << p << ": lost " << rate);
    CHECK(std::abs(rate - p) < 4.0 * std::sqrt(p * (1 - p) / n));  // (four sigma)
  }
  std::vector<int> heard;
  comms::hear({0, 1.0}, 42, 3, 0, x.data(), y.data(), all, heard);
  CHECK(heard.empty());
  // other seeds, ticks and receivers draw otherwise
  std::vector<int> a, b, c, d;
  const std::vector<int> common(all.begin() + 1, all.end());  // 2..2000, in range of 0 and of 1
  comms::hear({0, 0.5}, 42, 3, 0, x.data(), y.data(), common, a);
  comms::hear({0, 0.5}, 43, 3, 0, x.data(), y.data(), common, b);
  comms::hear({0, 0.5}, 42, 4, 0, x.data(), y.data(), common, c);
  comms::hear({0, 0.5}, 42, 3, 1, x.data(), y.data(), common, d);
  CHECK(a != b);
  CHECK(a != c);
  CHECK(a != d);
}

TEST_CASE("a lossy radio loses messages first, then keeps the nearest of those that arrive", "[sharing][radio]") {
  const RobotsOnALine line(200, 0.01);
  std::vector<int> arrived, nearest;
  comms::hear({0, 0.5}, 9, 11, 0, line.x.data(), line.y.data(), line.others, arrived);
  comms::hear({5, 0.5}, 9, 11, 0, line.x.data(), line.y.data(), line.others, nearest);
  REQUIRE(arrived.size() > 5);
  CHECK(nearest == std::vector<int>(arrived.begin(), arrived.begin() + 5));  // (ids grow with distance)
}
