// Micro benchmarks (Google Benchmark) for the three inner loops: the grid
// traversal of one scan, the map join of a tile, the frontier force sum.
//
//   build/bench/micro [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>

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

// one 35-beam scan of the caves map from a free spot; items = cells entered
void BM_Scan(benchmark::State& state) {
  const World& w = caves();
  Scan scan;
  std::vector<int> scratch;
  const RandomStream r(1, 0, Purpose::range_noise);
  double theta = 0;
  std::int64_t cells = 0;
  for (auto _ : state) {
    theta += 0.1;
    sensors::scan(w.sensor, w.grid, sensors::RobotBodies{}, 0, {1.0, 1.0, theta}, r, r, 0, scan, scratch);
    cells += static_cast<std::int64_t>(scan.cells.size());
    benchmark::DoNotOptimize(scan.cells.data());
  }
  state.SetItemsProcessed(cells);
}
BENCHMARK(BM_Scan);

// integrating one scan into a local map that already knows the area
void BM_Integrate(benchmark::State& state) {
  const World& w = caves();
  Scan scan;
  std::vector<int> scratch;
  const RandomStream r(1, 0, Purpose::range_noise);
  sensors::scan(w.sensor, w.grid, sensors::RobotBodies{}, 0, {1.0, 1.0, 0.3}, r, r, 0, scan, scratch);
  LocalMap map(w.grid.geometry());
  map.integrate(scan, nullptr);
  for (auto _ : state) map.integrate(scan, nullptr);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(scan.cells.size()));
}
BENCHMARK(BM_Integrate);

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

// the attraction of N frontier cells
void BM_FrontierForce(benchmark::State& state) {
  const GridGeometry g{500, 500, 0.02};
  LocalMap map(g);
  std::mt19937 rng(2);
  std::vector<CellUpdate> ups;
  for (int k = 0; k < state.range(0); ++k) ups.push_back({static_cast<std::int32_t>(rng() % g.cell_count()), kFrontier});
  map.apply(ups.data(), ups.size(), nullptr);
  agents::ControlInput in;
  in.pose = {5, 5, 0};
  in.map = &map;
  const agents::ForceParams p;
  for (auto _ : state) benchmark::DoNotOptimize(agents::frontier_force(in, p));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(map.frontier_count()));
}
BENCHMARK(BM_FrontierForce)->Arg(100)->Arg(1000)->Arg(10000);

}  // namespace

BENCHMARK_MAIN();
