// Micro benchmarks (Google Benchmark) for the three inner loops: the grid
// traversal of one scan, the map join of a tile, the frontier force sum;
// and what two threads get from this machine's shared caches (the scan and
// a pointer chase, alone and with a second thread doing the same).
//
//   build/bench/micro [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>

#include "agents/complete_tiles_probe.h"
#include "agents/controllers.h"
#include "agents/local_map.h"
#include "engine/world.h"
#include "sensors/range_sensor.h"

using namespace swarmex;

namespace {

const World& caves() {
  static const World w = prepare_world(parse_scenario("", "micro", {"robots=1"}));
  return w;
}

// `count` random poses on reachable cells of the caves map
std::vector<Pose> random_poses(std::size_t count, std::uint32_t seed) {
  const World& w = caves();
  const GridGeometry& g = w.grid.geometry();
  std::mt19937 rng(seed);
  std::vector<Pose> out;
  while (out.size() < count) {
    const auto cell = static_cast<std::int32_t>(rng() % w.reachable.size());
    if (w.reachable[cell] == 0) continue;
    out.push_back({g.center_x(cell % g.width), g.center_y(cell / g.width),
                   std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(rng)});
  }
  return out;
}

// 256 of them: scans from many places and headings, so the branch
// predictor cannot learn one scan's pattern
const std::vector<Pose>& poses() {
  static const std::vector<Pose> p = random_poses(256, 7);
  return p;
}

// one scan from each of those poses, and their mean cells entered
struct PoseScans {
  std::vector<Scan> scans;
  std::int64_t mean_cells = 0;
};
const PoseScans& pose_scans() {
  static const PoseScans p = [] {
    const World& w = caves();
    PoseScans out;
    out.scans.resize(poses().size());
    std::vector<int> scratch;
    const RandomStream r(1, 0, Purpose::range_noise);
    std::int64_t cells = 0;
    for (std::size_t k = 0; k < poses().size(); ++k) {
      sensors::scan(w.sensor, w.grid, sensors::RobotBodies{}, 0, poses()[k], r, r, 0, out.scans[k], scratch);
      cells += out.scans[k].cells_entered();
    }
    out.mean_cells = cells / static_cast<std::int64_t>(poses().size());
    return out;
  }();
  return p;
}

// one 35-beam scan of `w` an iteration, from the poses `at` in turn;
// items = cells entered
void time_scans(benchmark::State& state, const World& w, const std::vector<Pose>& at) {
  Scan scan;
  std::vector<int> scratch;
  const RandomStream r(1, 0, Purpose::range_noise);
  std::size_t k = 0;
  std::int64_t cells = 0;
  for (auto _ : state) {
    sensors::scan(w.sensor, w.grid, sensors::RobotBodies{}, 0, at[k++ % at.size()], r, r, 0, scan, scratch);
    cells += scan.cells_entered();
    benchmark::DoNotOptimize(scan.end.data());
  }
  state.SetItemsProcessed(cells);
}

// one 35-beam scan of the 10 m caves
void BM_Scan(benchmark::State& state) { time_scans(state, caves(), poses()); }
// (threads:2: two threads scan at once, each on its own; items_per_second
// counts both, so over threads:1's it is the speed-up that two threads
// doing wholly independent work get on this machine)
BENCHMARK(BM_Scan)->Threads(1)->Threads(2)->UseRealTime();

// one 35-beam scan from a random reachable pose of a caves world
// `state.range(0)` metres on a side (the scale rows' 100 and 300 m worlds
// do not fit in the caches): what the ground truth's memory layout costs
// a scan, against BM_Scan's 10 m world
void BM_ScanWide(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const World w = prepare_world(parse_scenario("", "micro", {"robots=1", "world_size_m=" + std::to_string(side)}));
  const GridGeometry& g = w.grid.geometry();
  std::mt19937 rng(11);
  std::vector<Pose> at;
  while (at.size() < 4096) {
    const auto cell = static_cast<std::int32_t>(rng() % w.reachable.size());
    if (w.reachable[cell] == 0) continue;
    at.push_back({g.center_x(cell % g.width), g.center_y(cell / g.width),
                  std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(rng)});
  }
  time_scans(state, w, at);
}
BENCHMARK(BM_ScanWide)->Arg(10)->Arg(100)->Arg(300)->Unit(benchmark::kMicrosecond);

// a chain of dependent loads through a random cycle over `KiB` of memory,
// one thread alone or two at once, each on its own cycle: how much a
// second busy thread slows the first through the caches the cores share
void BM_MemoryChase(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0)) * 1024 / sizeof(std::uint32_t);
  std::vector<std::uint32_t> next(n);
  for (std::size_t i = 0; i < n; ++i) next[i] = static_cast<std::uint32_t>(i);
  std::mt19937_64 rng(static_cast<std::uint64_t>(state.thread_index()) + 1);
  for (std::size_t i = n - 1; i > 0; --i) {  // Sattolo: one cycle through every slot
    std::swap(next[i], next[std::uniform_int_distribution<std::size_t>(0, i - 1)(rng)]);
  }
  std::uint32_t at = 0;
  for (auto _ : state) {
    for (int k = 0; k < 1024; ++k) at = next[at];
    benchmark::DoNotOptimize(at);
  }
  state.SetItemsProcessed(state.iterations() * 1024);
}
BENCHMARK(BM_MemoryChase)->Arg(256)->Arg(2048)->Arg(16384)->Arg(131072)->Threads(1)->Threads(2)->UseRealTime();

// one scan from inside a packed swarm: 400 robots at 0.3 m spacing (as the
// scale scenarios start) on the open square map, each robot in turn, so
// a scan tries 105 bodies within reach on average (144 at most)
void BM_ScanCrowd(benchmark::State& state) {
  static const World w = prepare_world(parse_scenario("", "micro", {"robots=1", "map=\"square\""}));
  std::vector<double> x, y;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      x.push_back(2.0 + 0.3 * i);
      y.push_back(2.0 + 0.3 * j);
    }
  }
  const int n = static_cast<int>(x.size());
  SpatialIndex index;
  index.build(x.data(), y.data(), n, 1.0, w.grid.geometry().width_m(), w.grid.geometry().height_m());
  const sensors::RobotBodies bodies{x.data(), y.data(), &index, 0.06};
  Scan scan;
  std::vector<int> scratch;
  const RandomStream r(1, 0, Purpose::range_noise);
  int k = 0;
  for (auto _ : state) {
    const int i = k++ % n;
    sensors::scan(w.sensor, w.grid, bodies, i, {x[i], y[i], 0.1 * i}, r, r, 0, scan, scratch);
    benchmark::DoNotOptimize(scan.end.data());
  }
}
BENCHMARK(BM_ScanCrowd);

// integrating one scan into a local map that already knows the area
void BM_Integrate(benchmark::State& state) {
  const PoseScans& p = pose_scans();
  LocalMap map(caves().grid.geometry());
  for (const Scan& scan : p.scans) map.integrate(scan, nullptr);
  std::size_t k = 0;
  for (auto _ : state) map.integrate(p.scans[k++ % p.scans.size()], nullptr);
  state.SetItemsProcessed(state.iterations() * p.mean_cells);
  state.counters["cells"] = static_cast<double>(p.mean_cells);
}
BENCHMARK(BM_Integrate);

// the same, into a map that tells its complete tiles (every ground-truth
// free cell FREE: the scans from 4,096 more poses have made most of them
// so), which integrating skips; `listed` is the share of cells in tiles
// that are not complete
void BM_IntegrateComplete(benchmark::State& state) {
  const World& w = caves();
  const GridGeometry& g = w.grid.geometry();
  LocalMap map(g);
  map.track_complete(w.tile_free);
  Scan scan;
  std::vector<int> scratch;
  const RandomStream r(1, 0, Purpose::range_noise);
  for (const Pose& pose : random_poses(4096, 11)) {
    sensors::scan(w.sensor, w.grid, sensors::RobotBodies{}, 0, pose, r, r, 0, scan, scratch);
    map.integrate(scan, nullptr);
  }
  const PoseScans& p = pose_scans();
  for (const Scan& one : p.scans) map.integrate(one, nullptr);
  std::int64_t cells = 0, listed = 0;
  for (const Scan& one : p.scans) {
    for_each_scan_cell(one, g, [&](int, int ix, int iy) {
      ++cells;
      listed += g.inside(ix, iy) && !CompleteTilesProbe::complete(map, ix >> Tile::kShift, iy >> Tile::kShift);
    });
  }
  std::size_t k = 0;
  for (auto _ : state) map.integrate(p.scans[k++ % p.scans.size()], nullptr);
  state.SetItemsProcessed(state.iterations() * p.mean_cells);
  state.counters["listed"] = static_cast<double>(listed) / static_cast<double>(cells);
}
BENCHMARK(BM_IntegrateComplete);

// integrating one scan into an empty local map (every cell the beams enter
// changes, and each change is recorded), as while a robot explores
void BM_IntegrateNew(benchmark::State& state) {
  const PoseScans& p = pose_scans();
  std::vector<CellChange> changes;
  std::size_t k = 0;
  for (auto _ : state) {
    LocalMap map(caves().grid.geometry());
    changes.clear();
    map.integrate(p.scans[k++ % p.scans.size()], &changes);
    benchmark::DoNotOptimize(changes.data());
  }
  state.SetItemsProcessed(state.iterations() * p.mean_cells);
}
BENCHMARK(BM_IntegrateNew);

// the join of one 32 x 32 tile from a map that knows more (a receiver that
// knows part of it, so the join makes a new tile)
void BM_JoinTile(benchmark::State& state) {
  const GridGeometry g{512, 512, 0.02};
  LocalMap a(g), b(g);
  std::mt19937 rng(1);
  std::vector<CellUpdate> ups;
  for (int k = 0; k < 100000; ++k) ups.push_back({static_cast<std::int32_t>(rng() % g.cell_count()), static_cast<std::uint8_t>(1 + rng() % 3)});
  b.apply(ups.data(), ups.size(), nullptr);
  ups.resize(20000);
  for (auto& u : ups) u.value = kFrontier;
  a.apply(ups.data(), ups.size(), nullptr);
  int tile = 0;
  for (auto _ : state) {
    const Tile* best = a.tile(tile);
    TileRef made;
    join_tile(best, made, b.tile(tile));
    benchmark::DoNotOptimize(best);
    tile = (tile + 1) % a.tile_count();
  }
  state.SetItemsProcessed(state.iterations() * Tile::kCells);
}
BENCHMARK(BM_JoinTile);

// the attraction of N frontier cells scattered over a map, walked from the
// map's tiles, or (listed) from the list of their centres, as with the
// global map, which lists them once a step for all robots
void frontier_force_bench(benchmark::State& state, bool listed) {
  const GridGeometry g{500, 500, 0.02};
  LocalMap map(g);
  std::mt19937 rng(2);
  std::vector<CellUpdate> ups;
  for (int k = 0; k < state.range(0); ++k) ups.push_back({static_cast<std::int32_t>(rng() % g.cell_count()), kFrontier});
  map.apply(ups.data(), ups.size(), nullptr);
  agents::FrontierCentres centres;
  centres.collect(map);
  agents::ControlInput in;
  in.pose = {5, 5, 0};
  in.map = &map;
  if (listed) in.frontiers = &centres;
  const agents::ForceParams p;
  for (auto _ : state) benchmark::DoNotOptimize(agents::frontier_force(in, p));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(centres.x.size()));
}
void BM_FrontierForce(benchmark::State& state) { frontier_force_bench(state, false); }
BENCHMARK(BM_FrontierForce)->Arg(100)->Arg(1000)->Arg(10000);
void BM_FrontierForceListed(benchmark::State& state) { frontier_force_bench(state, true); }
BENCHMARK(BM_FrontierForceListed)->Arg(10000);

}  // namespace

BENCHMARK_MAIN();
