#pragma once
// The swarm's coverage: reachable free cells that the join of all local maps
// knows as FREE or FRONTIER. Kept exact from the maps' changes by counting,
// per cell, how many maps hold it WALL and how many hold it FREE or FRONTIER:
// the join shows a cell FREE/FRONTIER when some map does and none holds WALL.

#include <cstdint>
#include <vector>

#include "agents/local_map.h"

namespace swarmex {

class SwarmCoverage {
 public:
  explicit SwarmCoverage(const std::vector<std::uint8_t>& reachable)
      : reachable_(&reachable), wall_(reachable.size(), 0), seen_(reachable.size(), 0) {}

  /// One map's cell changed.
  void update(const CellChange& c) {
    if (!(*reachable_)[c.cell]) return;
    const bool was = covered(c.cell);
    wall_[c.cell] += static_cast<std::int32_t>(c.after == kWall) - static_cast<std::int32_t>(c.before == kWall);
    seen_[c.cell] += static_cast<std::int32_t>(is_seen(c.after)) - static_cast<std::int32_t>(is_seen(c.before));
    covered_ += static_cast<std::int64_t>(covered(c.cell)) - static_cast<std::int64_t>(was);
  }
  [[nodiscard]] std::size_t memory_bytes() const { return 2 * sizeof(std::uint16_t) * wall_.size(); }

  /// Reachable cells the swarm's joined map knows as FREE or FRONTIER.
  [[nodiscard]] std::int64_t covered() const { return covered_; }

 private:
  static bool is_seen(std::uint8_t s) { return s == kFrontier || s == kFree; }
  [[nodiscard]] bool covered(std::int32_t cell) const { return wall_[cell] == 0 && seen_[cell] > 0; }

  const std::vector<std::uint8_t>* reachable_;
  std::vector<std::uint16_t> wall_;  // (cells) maps holding the cell WALL (robots <= 65535)
  std::vector<std::uint16_t> seen_;  // (cells) maps holding it FREE or FRONTIER
  std::int64_t covered_ = 0;
};

}  // namespace swarmex
