#pragma once
// The swarm's coverage: reachable free cells that the join of all local maps
// knows as FREE or FRONTIER. The join shows a cell FREE/FRONTIER when some
// map knows it and none holds it WALL. Known-ness only ever spreads from a
// robot's own scan (a merge copies what another map knew already, and no
// cell becomes UNKNOWN again); WALL can come and go, so one 16-bit state a
// cell records both: whether some map knows it, and how many hold it WALL.

#include <atomic>
#include <cstdint>
#include <vector>

#include "engine/big_vector.h"
#include "agents/local_map.h"

namespace swarmex {

class SwarmCoverage {
 public:
  explicit SwarmCoverage(const std::vector<std::uint8_t>& reachable)
      : reachable_(&reachable), state_(reachable.size()) {}

  /// One map's cell changed. Every change of a scan must come here, and of
  /// a merge at least every reachable cell that became WALL (only reachable
  /// cells are counted; the others change nothing). Threads may call this at
  /// once, each for its own maps' changes in their order: it returns the
  /// change in covered cells, for the caller to add with add_covered() (a
  /// sum, so the total is the same in any order).
  [[nodiscard]] int update(const CellChange& c) {
    if (!(*reachable_)[c.cell]) return 0;
    std::atomic_ref<std::uint16_t> a(state_[c.cell]);
    std::uint16_t s = a.load(std::memory_order_relaxed), n;
    // most changes are a map learning a cell the swarm knows already: they
    // leave the state as it is, and need no write
    if (s != 0 && c.before != kWall && c.after != kWall) return 0;
    do {
      n = s == 0 && c.after != kUnknown ? std::uint16_t{1} : s;
      n = static_cast<std::uint16_t>(n + (c.after == kWall) - (c.before == kWall));
    } while (!a.compare_exchange_weak(s, n, std::memory_order_relaxed));
    return static_cast<int>(n == kCovered) - static_cast<int>(s == kCovered);
  }
  void add_covered(std::int64_t delta) { covered_ += delta; }
  [[nodiscard]] std::size_t memory_bytes() const { return state_.size() * sizeof(std::uint16_t); }

  /// Reachable cells the swarm's joined map knows as FREE or FRONTIER.
  [[nodiscard]] std::int64_t covered() const { return covered_; }

 private:
  // a cell's state: 0 while no map knows it, else 1 + the maps holding it
  // WALL (at most 65,534 robots, which the scenario's limit keeps)
  static constexpr std::uint16_t kCovered = 1;

  const std::vector<std::uint8_t>* reachable_;
  ZeroedArray<std::uint16_t> state_;  // (cells)
  std::int64_t covered_ = 0;
};

}  // namespace swarmex
