#pragma once
// A robot's local map: one cell state a grid cell (UNKNOWN, FRONTIER, FREE,
// WALL). A robot's own scans update it by model.md's rules, beam by beam
// (so a later beam passing a cell a noisy reading marked WALL frees it
// again); maps received from other robots are merged by the join
// UNKNOWN < FRONTIER < FREE < WALL, which commutes. No rule makes a cell
// UNKNOWN again, so a cell becomes FRONTIER at most once.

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

  /// Changed cells remembered for delta sharing: at most 2 x this many, at
  /// least this many of the most recent.
  static constexpr std::size_t kCellLogKeep = 4096;

  LocalMap() = default;
  explicit LocalMap(const GridGeometry& geometry, std::size_t cell_log_keep = kCellLogKeep);

  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  /// Whether changed cells and tiles are logged for delta sharing (on by
  /// default; a map nobody merges from turns it off, and then must not be
  /// asked what changed).
  void set_cell_log(bool on) {
    cell_log_on_ = on;
    if (!on) {
      cell_log_.clear();
      cell_log_from_ = version_ + 2;  // nothing is remembered from here on
    }
  }
  [[nodiscard]] std::uint8_t at(std::int32_t cell) const { return cells_[cell]; }
  [[nodiscard]] const std::vector<std::uint8_t>& cells() const { return cells_; }

  /// The update rules of model.md for one scan, for each beam in index
  /// order: the cells from the robot to the end point (exclusive) become FREE;
  /// a wall hit's end cell becomes WALL; a max-range beam's end cell becomes
  /// FRONTIER if it was UNKNOWN. Dropped beams change nothing. Appends every
  /// cell that changed to `changes` if given.
  void integrate(const Scan& scan, std::vector<CellChange>* changes);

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
  /// Calls f(tile) once for every tile where a cell fell (WALL freed by a
  /// scan) after `version`: there a receiver may know less than a sender it
  /// already merged.
  template <class F>
  void for_each_tile_dropped_since(std::uint64_t version, F&& f) const {
    for (auto it = drop_log_.rbegin(); it != drop_log_.rend() && it->version > version; ++it) {
      f(it->tile);
    }
  }
  /// Calls f(cell) for every cell changed after `version` (a cell may come
  /// more than once) and returns true, or returns false without calling f
  /// when the map no longer remembers that far back.
  template <class F>
  bool for_each_cell_changed_since(std::uint64_t version, F&& f) const {
    if (version + 1 < cell_log_from_) return false;
    std::size_t lo = 0, hi = cell_log_.size();
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (cell_log_[mid].version <= version) lo = mid + 1; else hi = mid;
    }
    for (std::size_t k = lo; k < cell_log_.size(); ++k) f(cell_log_[k].cell);
    return true;
  }
  [[nodiscard]] int tile_count() const { return tiles_x_ * tiles_y_; }
  /// Tiles holding at least one known (not UNKNOWN) cell.
  [[nodiscard]] int known_tiles() const { return known_tiles_; }
  /// Heap bytes this map holds (cells, tile bookkeeping, logs, frontiers).
  [[nodiscard]] std::size_t memory_bytes() const {
    return cells_.capacity() + tile_version_.capacity() * sizeof(std::uint64_t) +
           tile_known_.capacity() * sizeof(std::uint16_t) +
           (change_log_.capacity() + drop_log_.capacity()) * sizeof(TileStamp) +
           cell_log_.capacity() * sizeof(CellStamp) + frontier_.capacity() * sizeof(std::int32_t) +
           (frontier_x_.capacity() + frontier_y_.capacity()) * sizeof(double);
  }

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
  void trim_logs();
  // records one cell's change: frontier list, tile stamps, known counts
  void note_change(std::int32_t cell, std::uint8_t before, std::uint8_t after);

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
  std::vector<TileStamp> drop_log_;         // (drops) ascending version
  struct CellStamp {
    std::uint64_t version;
    std::int32_t cell;
  };
  std::vector<CellStamp> cell_log_;         // (recent changes) ascending version
  std::uint64_t cell_log_from_ = 1;         // the log holds every change from this version on
  std::size_t cell_log_keep_ = kCellLogKeep;
  bool cell_log_on_ = true;
  std::uint64_t version_ = 0;
};

}  // namespace swarmex
