#include "engine/coverage.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <random>
#include <thread>
#include <vector>

using namespace swarmex;

namespace {

// the covered count straight from the definition: reachable cells some map
// knows and no map holds WALL
std::int64_t brute_covered(const std::vector<std::vector<std::uint8_t>>& maps,
                           const std::vector<std::uint8_t>& reachable) {
  std::int64_t n = 0;
  for (std::size_t c = 0; c < reachable.size(); ++c) {
    bool known = false, wall = false;
    for (const auto& m : maps) {
      known = known || m[c] != kUnknown;
      wall = wall || m[c] == kWall;
    }
    n += reachable[c] && known && !wall;
  }
  return n;
}

}  // namespace

TEST_CASE("coverage counts equal the joined maps' coverage, updated by several threads at once",
          "[coverage]") {
  constexpr int cells = 500, maps = 6, rounds = 40;
  std::mt19937 rng(5);
  std::vector<std::uint8_t> reachable(cells);
  for (auto& r : reachable) r = rng() % 4 != 0;
  std::vector<std::vector<std::uint8_t>> state(maps, std::vector<std::uint8_t>(cells, kUnknown));
  SwarmCoverage coverage(reachable);
  for (int round = 0; round < rounds; ++round) {
    // each map's changes of one step: cells learnt, and (as noisy beams do)
    // FREE and WALL trading places; a few cells are changed by every map
    std::vector<std::vector<CellChange>> changes(maps);
    for (int m = 0; m < maps; ++m) {
      for (int k = 0; k < 60; ++k) {
        const int c = k < 5 ? k : static_cast<int>(rng() % cells);
        const std::uint8_t before = state[m][c];
        const std::uint8_t after = before == kUnknown ? static_cast<std::uint8_t>(1 + rng() % 3)
                                                      : static_cast<std::uint8_t>(before == kWall ? kFree : kWall);
        state[m][c] = after;
        changes[m].push_back({c, before, after});
      }
      // merges from other maps, as range sharing installs them: a cell a
      // map learns from another changes silently, except to WALL
      for (int k = 0; k < 30; ++k) {
        const int c = k < 3 ? k : static_cast<int>(rng() % cells);
        const int from = static_cast<int>(rng() % maps);
        const std::uint8_t before = state[m][c];
        const std::uint8_t joined = std::max(before, state[from][c]);
        if (joined == before) continue;
        state[m][c] = joined;
        if (joined == kWall) changes[m].push_back({c, before, kWall});
      }
    }
    std::vector<std::int64_t> delta(2, 0);
    std::vector<std::thread> threads;
    for (int t = 0; t < 2; ++t) {
      threads.emplace_back([&, t] {
        for (int m = t; m < maps; m += 2)
          for (const CellChange& c : changes[m]) delta[t] += coverage.update(c);
      });
    }
    for (auto& th : threads) th.join();
    coverage.add_covered(delta[0] + delta[1]);
    REQUIRE(coverage.covered() == brute_covered(state, reachable));
  }
  CHECK(coverage.covered() > 0);
}
