#pragma once
// A robot's local map: one cell state a grid cell (UNKNOWN, FRONTIER, FREE,
// WALL), updated from scans and merged with other maps by the join of
// model.md. Every update is a join, so a map only ever rises in the order
// UNKNOWN < FRONTIER < FREE < WALL: merges commute, and a cell that leaves
// FRONTIER never returns to it.

#include <cstdint>
#include <vector>

#include "engine/beams.h"
#include "engine/grid.h"
#include "engine/types.h"

namespace swarmex {

/// A value to join into one cell.
struct CellUpdate {
  std::int32_t cell;
  std::uint8_t value;
};

/// A cell whose state rose, as applied.
struct CellChange {
  std::int32_t cell;
  std::uint8_t before;
  std::uint8_t after;
};

class LocalMap {
 public:
  static constexpr int kTileShift = 4;  ///< tiles of 16 x 16 cells
  static constexpr int kTileSize = 1 << kTileShift;

  LocalMap() = default;
  explicit LocalMap(const GridGeometry& geometry);

  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] std::uint8_t at(std::int32_t cell) const { return cells_[cell]; }
  [[nodiscard]] const std::vector<std::uint8_t>& cells() const { return cells_; }

  /// The update rules of model.md for one scan, as joins, without touching the
  /// map: appends to `out` every cell the scan would raise. Beams: cells from
  /// the robot to the end point (exclusive) FREE; a wall hit's end cell WALL; a
  /// max-range end cell FRONTIER (if UNKNOWN). Dropped beams are skipped.
  void observe(const Scan& scan, std::vector<CellUpdate>& out) const;

  /// Joins the updates into the map; appends what rose to `changes` if given.
  void apply(const CellUpdate* updates, std::size_t count, std::vector<CellChange>* changes);

  /// Appends to `out` every cell of `tile` where `other` knows more.
  void collect_join(const LocalMap& other, int tile, std::vector<CellUpdate>& out) const;

  /// Calls f(x_m, y_m) for every FRONTIER cell, in a deterministic order.
  template <class F>
  void for_each_frontier(F&& f) const {
    for (std::size_t k = 0; k < frontier_.size(); ++k) {
      if (cells_[frontier_[k]] == kFrontier) f(frontier_x_[k], frontier_y_[k]);
    }
  }
  [[nodiscard]] std::size_t frontier_count() const { return frontier_.size() - frontier_dead_; }

  // --- change tracking for delta sharing ---
  /// Incremented by every apply(); tiles remember the value of their last change.
  [[nodiscard]] std::uint64_t version() const { return version_; }
  /// Calls f(tile) once for every tile changed after `version`.
  template <class F>
  void for_each_tile_changed_since(std::uint64_t version, F&& f) const {
    std::size_t lo = 0, hi = change_log_.size();
    while (lo < hi) {  // first entry with version > `version`
      const std::size_t mid = (lo + hi) / 2;
      if (change_log_[mid].version <= version) lo = mid + 1; else hi = mid;
    }
    for (std::size_t k = lo; k < change_log_.size(); ++k) {
      const TileStamp& e = change_log_[k];
      if (tile_version_[e.tile] == e.version) f(e.tile);
    }
  }
  [[nodiscard]] int tile_count() const { return tiles_x_ * tiles_y_; }
  /// Tiles holding at least one known (not UNKNOWN) cell.
  [[nodiscard]] int known_tiles() const { return known_tiles_; }

 private:
  struct TileStamp {
    std::uint64_t version;
    std::int32_t tile;
  };
  [[nodiscard]] int tile_of(std::int32_t cell) const {
    const int ix = cell % geometry_.width;
    const int iy = cell / geometry_.width;
    return (iy >> kTileShift) * tiles_x_ + (ix >> kTileShift);
  }
  void compact_frontiers();

  GridGeometry geometry_;
  std::vector<std::uint8_t> cells_;         // (height x width) cell states
  std::vector<std::int32_t> frontier_;      // (ever-frontier cells) in order of marking
  std::vector<double> frontier_x_;          // (same) cell centre x
  std::vector<double> frontier_y_;          // (same) cell centre y
  std::size_t frontier_dead_ = 0;           // entries no longer FRONTIER
  int tiles_x_ = 0;
  int tiles_y_ = 0;
  std::vector<std::uint64_t> tile_version_; // (tiles) version of the last change
  std::vector<std::uint16_t> tile_known_;   // (tiles) known cells in the tile
  int known_tiles_ = 0;
  std::vector<TileStamp> change_log_;       // (changes) ascending version
  std::uint64_t version_ = 0;
};

}  // namespace swarmex
