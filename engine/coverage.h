#pragma once
// The swarm's coverage: reachable free cells that the join of all local maps
// knows as FREE or FRONTIER. The join shows a cell FREE/FRONTIER when some
// map knows it and none holds it WALL. Known-ness only ever spreads from a
// robot's own scan (a merge copies what another map knew already, and no
// cell becomes UNKNOWN again), so one flag a cell records it; WALL can come
// and go, so a count a cell says how many maps hold it.

#include <cstdint>
#include <vector>

#include "engine/big_vector.h"
#include "agents/local_map.h"

namespace swarmex {

class SwarmCoverage {
 public:
  explicit SwarmCoverage(const std::vector<std::uint8_t>& reachable)
      : reachable_(&reachable),
        wall_(big_vector<std::uint16_t>(reachable.size(), 0)),
        known_(big_vector<std::uint8_t>(reachable.size(), 0)) {}

  /// One map's cell changed. Every change of a scan must come here, and of
  /// a merge at least every cell that became WALL.
  void update(const CellChange& c) {
    if (!(*reachable_)[c.cell]) return;
    const bool was = covered(c.cell);
    wall_[c.cell] += static_cast<std::int32_t>(c.after == kWall) - static_cast<std::int32_t>(c.before == kWall);
    if (c.after != kUnknown) known_[c.cell] = 1;
    covered_ += static_cast<std::int64_t>(covered(c.cell)) - static_cast<std::int64_t>(was);
  }
  [[nodiscard]] std::size_t memory_bytes() const { return wall_.size() * (sizeof(std::uint16_t) + 1); }

  /// Reachable cells the swarm's joined map knows as FREE or FRONTIER.
  [[nodiscard]] std::int64_t covered() const { return covered_; }

 private:
  [[nodiscard]] bool covered(std::int32_t cell) const { return wall_[cell] == 0 && known_[cell] != 0; }

  const std::vector<std::uint8_t>* reachable_;
  std::vector<std::uint16_t> wall_;  // (cells) maps holding the cell WALL (robots <= 65535)
  std::vector<std::uint8_t> known_;  // (cells) some map knows the cell
  std::int64_t covered_ = 0;
};

}  // namespace swarmex
