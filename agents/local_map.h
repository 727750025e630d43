#pragma once
// A robot's local map: one cell state a grid cell (UNKNOWN, FRONTIER, FREE,
// WALL). A robot's own scans update it by model.md's rules, beam by beam
// (so a later beam passing a cell a noisy reading marked WALL frees it
// again); maps received from other robots are merged by the join
// UNKNOWN < FRONTIER < FREE < WALL, which commutes. No rule makes a cell
// UNKNOWN again, so a cell becomes FRONTIER at most once.
//
// Storage is sparse: 32 x 32-cell tiles at 2 bits a cell (agents/tile.h),
// allocated when a cell in them becomes known and shared copy-on-write with
// the maps that merged them, under blocks of 16 x 16 tiles allocated on
// first use. A map of a 300 m world that knows nothing costs a few KiB.

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "agents/tile.h"
#include "engine/beams.h"
#include "engine/grid.h"
#include "engine/types.h"

namespace swarmex {

/// A value to join into one cell.
struct CellUpdate {
  std::int32_t cell;
  std::uint8_t value;
};

/// A cell whose state changed, as applied.
struct CellChange {
  std::int32_t cell;
  std::uint8_t before;
  std::uint8_t after;
};

/// A tile's new content, to install with LocalMap::install: `ref`, or
/// `lent`, a tile whose reference someone counts in a batch before the
/// install (RangeSharing), which the install then adopts.
struct TileUpdate {
  std::int32_t key;  // the tile's (LocalMap::key_of)
  TileRef ref;
  const Tile* lent = nullptr;
  std::uint32_t mark = 0;  // 1 + the content's number in its sharing round, or 0 (LocalMap::InstallRecord)

  TileUpdate(std::int32_t k, TileRef r, const Tile* l = nullptr, std::uint32_t m = 0)
      : key(k), ref(std::move(r)), lent(l), mark(m) {}
  // moved, never copied: a lent reference is adopted once
  TileUpdate(TileUpdate&& o) noexcept
      : key(o.key), ref(std::move(o.ref)), lent(std::exchange(o.lent, nullptr)), mark(o.mark) {}
  TileUpdate& operator=(TileUpdate&& o) noexcept {
    key = o.key;
    ref = std::move(o.ref);
    lent = std::exchange(o.lent, nullptr);
    mark = o.mark;
    return *this;
  }
};

static_assert(SensorView::kShift == Tile::kShift);

struct CompleteTilesProbe;  // tests' and benchmarks' view of complete tiles (complete_tiles_probe.h)

class LocalMap {
 public:
  static constexpr int kBlockShift = 4;  ///< blocks of 16 x 16 tiles
  static constexpr int kBlockTiles = 1 << (2 * kBlockShift);
  /// Recent tile changes remembered for delta sharing: up to twice this
  /// (plus one version's worth) before older versions are dropped. A map
  /// that nobody reads changes from keeps none (kNoChangeLog), and then
  /// tells its changes by the blocks' stamps alone.
  static constexpr std::size_t kChangeLogKeep = 2048;
  static constexpr std::size_t kNoChangeLog = 0;

  LocalMap() = default;
  explicit LocalMap(const GridGeometry& geometry, std::size_t change_log_keep = kChangeLogKeep);
  /// A copy shares every tile.
  LocalMap(const LocalMap& other);
  LocalMap& operator=(const LocalMap& other);
  LocalMap(LocalMap&&) noexcept = default;
  LocalMap& operator=(LocalMap&&) noexcept = default;
  ~LocalMap() = default;

  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  /// Tiles across and up the grid (the last ones may stick out past its edge).
  [[nodiscard]] int tiles_x() const { return tiles_x_; }
  [[nodiscard]] int tiles_y() const { return tiles_y_; }
  [[nodiscard]] std::uint8_t at(std::int32_t cell) const;
  /// Every cell, dense, in grid order.
  [[nodiscard]] std::vector<std::uint8_t> dense() const;

  /// The update rules of model.md for one scan, for each beam in index
  /// order: the cells from the robot to the end point (exclusive) become FREE;
  /// a wall hit's end cell becomes WALL; a max-range beam's end cell becomes
  /// FRONTIER if it was UNKNOWN. Dropped beams change nothing. Appends every
  /// cell that changed to `changes` if given.
  void integrate(const Scan& scan, std::vector<CellChange>* changes);

  /// Joins single cell values into the map; appends what rose to `changes`.
  void apply(const CellUpdate* updates, std::size_t count, std::vector<CellChange>* changes);

  /// Sets tiles to the given content, which must be the join of what the
  /// tile held and something else (so no cell falls). Appends to `changes`
  /// the cells that became WALL: the only changes of a merge that matter to
  /// the swarm's coverage (every cell it makes known was known already in
  /// the map it came from). With `replaced`, the references to the tiles
  /// replaced go there, released, for the caller to drop (drop_references).
  /// In a sharing round (not 0), the updates' marks become the install's
  /// record (InstallRecord).
  void install(TileUpdate* updates, std::size_t count, std::vector<CellChange>* changes,
               std::vector<const Tile*>* replaced = nullptr, std::uint32_t round = 0);

  /// Appends to `changes` the cells of the tile with key `key` that are WALL
  /// in `next` and not in `old` (null: all UNKNOWN), as install tells them
  /// when `next` replaces `old`.
  void append_new_walls(int key, const Tile* old, const Tile& next, std::vector<CellChange>& changes) const;

  /// Joins all of `other` into this map (install's rules for `changes`).
  void join(const LocalMap& other, std::vector<CellChange>* changes);

  // --- tiles ---
  [[nodiscard]] int tile_count() const { return tiles_x_ * tiles_y_; }
  /// The tile with this index (ty * tiles_x + tx), or null while all UNKNOWN.
  [[nodiscard]] const Tile* tile(int index) const {
    const Block* b = blocks_[block_of(index)].get();
    return b == nullptr ? nullptr : b->tiles[slot_of(index)].get();
  }
  /// Tiles holding at least one known (not UNKNOWN) cell.
  [[nodiscard]] int known_tiles() const {
    int n = 0;
    for_each_tile([&](int, const Tile&) { ++n; });  // a tile is made when a cell in it becomes known
    return n;
  }
  /// Calls f(tile index, tile) for every tile held, in a fixed order.
  template <class F>
  void for_each_tile(F&& f) const {
    for (int b : block_list_) {
      const Block& blk = *blocks_[b];
      for (int s = 0; s < kBlockTiles; ++s) {
        if (blk.tiles[s]) f(tile_index(b, s), *blk.tiles[s].get());
      }
    }
  }

  /// Calls f(x_m, y_m) for every FRONTIER cell, in a fixed order (by block,
  /// tile, row, column): the order depends on the map's content only.
  template <class F>
  void for_each_frontier(F&& f) const {
    for_each_frontier_near_far(0.0, 0.0, std::numeric_limits<double>::infinity(), f,
                               [](double, double, int) {});
  }
  [[nodiscard]] std::int64_t frontier_count() const {
    std::int64_t n = 0;
    for_each_tile([&](int, const Tile& t) { n += t.frontiers; });
    return n;
  }

  /// As for_each_frontier, except that a tile whose nearest point lies
  /// farther than `far_m` from (x, y) comes as one call far(cx, cy, n): its
  /// n FRONTIER cells at their centroid (exact, from integer sums).
  template <class Near, class Far>
  void for_each_frontier_near_far(double x, double y, double far_m, Near&& near, Far&& far) const {
    const double res = geometry_.resolution_m, side = Tile::kSize * res, far2 = far_m * far_m;
    // The walk waits on memory: each robot's blocks and tiles are its own,
    // and the caches have let go of them since its last step. So it runs in
    // two passes. The first lists the frontier tiles of every block, in
    // order, from the blocks' masks (fetched a few blocks ahead); the second
    // walks that list, fetching each tile's pointer some tiles ahead and the
    // tile itself fewer tiles ahead, across block boundaries.
    // (`listed` is the thread's own, so a callback must not walk a map too)
    constexpr int kMasksAhead = 4, kPointersAhead = 16, kTilesAhead = 6;
    struct Listed {
      const TileRef* ref;  // the tile's slot in its block
      int x0, y0;          // its first cell
    };
    thread_local std::vector<Listed> listed;
    listed.clear();
    const int blocks = static_cast<int>(block_list_.size());
    for (int bi = 0; bi < blocks; ++bi) {
      if (bi + kMasksAhead < blocks) __builtin_prefetch(blocks_[block_list_[bi + kMasksAhead]]->frontier_mask);
      const int b = block_list_[bi];
      const Block& blk = *blocks_[b];
      const std::pair<int, int> origin = block_xy(b);
      for (int w = 0; w < kBlockTiles / 64; ++w) {
        for (std::uint64_t m = blk.frontier_mask[w]; m != 0; m &= m - 1) {
          const int slot = w * 64 + std::countr_zero(m);
          const auto [x0, y0] = first_cell(origin, slot);
          listed.push_back({&blk.tiles[slot], x0, y0});
        }
      }
    }
    const int n = static_cast<int>(listed.size());
    for (int i = 0; i < std::min(n, kPointersAhead); ++i) __builtin_prefetch(listed[i].ref);
    for (int i = 0; i < std::min(n, kTilesAhead); ++i) __builtin_prefetch(listed[i].ref->get());
    for (int i = 0; i < n; ++i) {
      if (i + kPointersAhead < n) __builtin_prefetch(listed[i + kPointersAhead].ref);
      if (i + kTilesAhead < n) __builtin_prefetch(listed[i + kTilesAhead].ref->get());
      const int x0 = listed[i].x0, y0 = listed[i].y0;
      const Tile& tile = *listed[i].ref->get();
      const double dx = std::max({0.0, x0 * res - x, x - (x0 * res + side)});
      const double dy = std::max({0.0, y0 * res - y, y - (y0 * res + side)});
      if (dx * dx + dy * dy > far2) {
        const double count = tile.frontiers;
        far((x0 + tile.frontier_col_sum / count + 0.5) * res, (y0 + tile.frontier_row_sum / count + 0.5) * res,
            tile.frontiers);
        continue;
      }
      for (std::uint32_t rm = tile.frontier_rows; rm != 0; rm &= rm - 1) {
        const int row = std::countr_zero(rm);
        for (std::uint64_t l = frontier_lanes(tile.rows[row]); l != 0; l &= l - 1) {
          near(geometry_.center_x(x0 + std::countr_zero(l) / 2), geometry_.center_y(y0 + row));
        }
      }
    }
  }

  // --- complete tiles ---
  /// Starts telling complete tiles: those where each cell that is free in
  /// the ground truth (`free_cells[tile]` of them, one a tile: World's
  /// tile_free) is FREE here. Before its end point a beam passes only free
  /// cells, so it changes nothing in a complete tile, and integrate() skips
  /// those cells. That holds while every FREE cell here is free in the
  /// ground truth, which an exact sensor keeps (RangeSensorModel::exact)
  /// and so do merges of maps that it fed; range noise does not (a noisy
  /// reading frees the cells up to its end point, walls included), nor
  /// would apply() of a WALL on a free cell. Call it
  /// before the first change; copies of the map keep telling them. Which
  /// tiles are complete is the simulator's knowledge, not the robot's, so
  /// no public accessor tells it (the tests and benchmarks ask through
  /// CompleteTilesProbe).
  void track_complete(std::span<const std::uint16_t> free_cells) {
    assert(static_cast<int>(free_cells.size()) == tile_count());
    free_cells_ = free_cells.data();
  }

  /// For the sensor: what a scan this map takes need not list
  /// (sensors::scan): the cells of its complete tiles, and the cells it
  /// holds FREE. Only for exact scans, in which a FREE cell stays FREE
  /// (with range noise a beam's end can make it WALL, and a later beam of
  /// the same scan free it again). Read without locks, so only while no
  /// other thread changes the map (a map that changes while its scans are
  /// taken gets scans that list no cell: SensorView::all).
  [[nodiscard]] SensorView sensor_view() const {
    return {this, [](const void* m, int tx, int ty) { return static_cast<const LocalMap*>(m)->rows_unless_complete(tx, ty); }};
  }

  // --- change tracking for delta sharing ---
  /// Incremented by every integrate(), apply(), install() and join(); tiles
  /// remember the value of their last change.
  [[nodiscard]] std::uint32_t version() const { return version_; }
  /// Where a reader of the changes left off: the version, and the position
  /// in the change log (counted from the map's first change) it had reached.
  struct LogCursor {
    std::uint32_t version = 0;
    std::uint64_t at = 0;
  };
  [[nodiscard]] LogCursor cursor() const { return {version_, log_base_ + change_log_.size()}; }
  /// Calls f(this map's tile, its key) once for every tile changed after
  /// `from` (a cursor of this map), from the recent-change log while it
  /// reaches back that far, else by the blocks' stamps (also for a cursor
  /// past the log's end, which no cursor of this map is).
  template <class F>
  void for_each_tile_changed_since(LogCursor from, F&& f) const {
    if (logged_since(from) >= 0) {
      for_each_tile_changed_since(
          from, f, [](const InstallRecord&) { return false; }, [](std::size_t) {});
      return;
    }
    for (int b : block_list_) {
      const Block& blk = *blocks_[b];
      if (blk.max_version <= from.version) continue;
      for (int s = 0; s < kBlockTiles; ++s) {
        if (blk.version[s] > from.version) f(blk.tiles[s].get(), make_key(b, s));
      }
    }
  }
  /// An install of a sharing round, as a bitset over the numbers that the
  /// round gave the tiles it handed out (comms::RangeSharing): bit i is set
  /// while this map still holds, from this install, the tile numbered i.
  /// Its log entries lie at [log_begin, log_end). A reader of this map's
  /// changes may take the bitset instead of reading those entries: many
  /// maps install the same few tiles in a round, and the bitsets of all of
  /// them are read in a few words.
  struct InstallRecord {
    std::uint32_t round = 0;
    std::uint64_t log_begin = 0;
    std::uint64_t log_end = 0;
    std::int64_t live = 0;  // bits set
    std::vector<std::uint64_t> bits;
  };
  /// Records kept: those of the last installs.
  static constexpr std::size_t kKeepRecords = 8;
  [[nodiscard]] std::size_t install_records() const { return records_.size(); }
  /// The records of the last installs, oldest first (in log order), kept
  /// in the map itself: a reader finds those after its cursor without first
  /// fetching where they are.
  class Records {
   public:
    [[nodiscard]] std::size_t size() const { return n_; }
    [[nodiscard]] bool empty() const { return n_ == 0; }
    [[nodiscard]] bool full() const { return n_ == kKeepRecords; }
    [[nodiscard]] const InstallRecord* begin() const { return r_.data(); }
    [[nodiscard]] const InstallRecord* end() const { return r_.data() + n_; }
    [[nodiscard]] InstallRecord* begin() { return r_.data(); }
    [[nodiscard]] InstallRecord* end() { return r_.data() + n_; }
    [[nodiscard]] InstallRecord& front() { return r_[0]; }
    /// Drops the oldest.
    void pop_front() {
      std::rotate(r_.begin(), r_.begin() + 1, r_.begin() + static_cast<std::ptrdiff_t>(n_));
      --n_;
    }
    void push_back(InstallRecord&& r) {
      assert(!full() && (n_ == 0 || r_[n_ - 1].log_end <= r.log_begin));
      r_[n_++] = std::move(r);
    }
    /// The first record whose entries lie at or after log position `at`.
    [[nodiscard]] const InstallRecord* first_from(std::uint64_t at) const {
      const InstallRecord* r = end();
      while (r != begin() && (r - 1)->log_begin >= at) --r;
      return r;
    }

   private:
    std::array<InstallRecord, kKeepRecords> r_;
    std::size_t n_ = 0;
  };
  /// As for_each_tile_changed_since(from), from the log (logged_since(from)
  /// >= 0), except that the entries of each install record after `from`
  /// that take(record) accepts are not read. Returns the number of entries
  /// that tell what their tile holds now, those of the records taken too.
  /// Before each stretch of entries it reads, it calls room(n): f is called
  /// at most n times before the next room.
  template <class F, class Take, class Room>
  std::int64_t for_each_tile_changed_since(LogCursor from, F&& f, Take&& take, Room&& room) const {
    assert(logged_since(from) >= 0);
    std::int64_t live = 0;
    auto walk = [&](std::uint64_t begin, std::uint64_t end) {
      if (begin == end) return;
      room(static_cast<std::size_t>(end - begin));
      for (std::size_t k = begin - log_base_; k < end - log_base_; ++k) {
        const LogEntry& e = change_log_[k];
        if (e.content != nullptr) {  // (null: the tile changed again later)
          ++live;
          f(e.content, e.key);
        }
      }
    };
    std::uint64_t at = from.at;
    for (const InstallRecord* r = records_.first_from(at); r != records_.end(); ++r) {
      if (!take(*r)) continue;
      walk(at, r->log_begin);
      live += r->live;
      at = r->log_end;
    }
    walk(at, log_base_ + change_log_.size());
    return live;
  }
  /// A tile's key: its block and slot, as block << 8 | slot. Every map of one
  /// geometry keys its tiles alike, and a key finds its tile without the
  /// division a tile index takes.
  [[nodiscard]] int key_of(int tile) const { return make_key(block_of(tile), slot_of(tile)); }
  [[nodiscard]] int index_of(int key) const { return tile_index(key_block(key), key_slot(key)); }
  /// How many entries of the recent-change log come after `from`, so at
  /// most how many tiles for_each_tile_changed_since(from) gives (-1: the
  /// log does not reach back that far, and it walks the blocks).
  [[nodiscard]] std::ptrdiff_t logged_since(LogCursor from) const {
    if (change_log_keep_ == kNoChangeLog || from.at < log_base_ || from.at > log_base_ + change_log_.size()) return -1;
    return static_cast<std::ptrdiff_t>(log_base_ + change_log_.size() - from.at);
  }
  /// The tile with this key, or null.
  [[nodiscard]] const Tile* tile_by_key(int key) const {
    const Block* b = blocks_[key_block(key)].get();
    return b == nullptr ? nullptr : b->tiles[key_slot(key)].get();
  }
  /// Whether the tile with this key changed after `version`.
  [[nodiscard]] bool changed_since_by_key(int key, std::uint32_t version) const {
    const Block* b = blocks_[key_block(key)].get();
    return b != nullptr && b->version[key_slot(key)] > version;
  }
  /// Calls f(tile key) for every tile where a cell fell (WALL freed by a
  /// scan) after `version`: there a receiver may know less than a sender it
  /// already merged. A tile may come more than once.
  template <class F>
  void for_each_tile_dropped_since(std::uint32_t version, F&& f) const {
    for (auto it = drop_log_.rbegin(); it != drop_log_.rend() && it->version > version; ++it) {
      f(it->key);
    }
  }

  /// Heap bytes this map holds, each tile counted as its share among the
  /// maps that hold it.
  [[nodiscard]] double memory_bytes() const;

 private:
  struct Block {
    TileRef tiles[kBlockTiles];
    std::uint32_t version[kBlockTiles] = {};  // version of each tile's last change
    std::uint32_t max_version = 0;
    std::uint64_t frontier_mask[kBlockTiles / 64] = {};  // tiles holding a FRONTIER
    std::uint64_t complete_mask[kBlockTiles / 64] = {};  // complete tiles (track_complete)
    std::uint32_t log_at[kBlockTiles] = {};  // 1 + the index of each tile's change log entry, 0 if none
    std::uint32_t log_mark[kBlockTiles] = {};  // (log_at's entry) 1 + the number of an install's tile, else 0
  };
  struct DropStamp {
    std::uint32_t version;
    std::int32_t key;  // the tile's (key_of)
  };
  // a tile's change, with the tile as it is now: so a sender's changes
  // are read from its log alone, without its blocks
  struct LogEntry {
    std::uint32_t version;
    std::int32_t key;     // the tile's (key_of)
    const Tile* content;  // null once the tile changed in a later version
  };
  class Writer;  // integrate's and apply's cell writes
  friend struct CompleteTilesProbe;

  // a tile key's parts (key_of)
  [[nodiscard]] static int make_key(int block, int slot) { return (block << (2 * kBlockShift)) | slot; }
  [[nodiscard]] static int key_block(int key) { return key >> (2 * kBlockShift); }
  [[nodiscard]] static int key_slot(int key) { return key & (kBlockTiles - 1); }
  [[nodiscard]] int block_of(int tile) const { return block_at(tile % tiles_x_, tile / tiles_x_); }
  [[nodiscard]] static int slot_of_xy(int tx, int ty) {
    constexpr int m = (1 << kBlockShift) - 1;
    return ((ty & m) << kBlockShift) | (tx & m);
  }
  [[nodiscard]] int slot_of(int tile) const { return slot_of_xy(tile % tiles_x_, tile / tiles_x_); }
  // the tile column and row of a block's first tile, and a slot's place in its block
  [[nodiscard]] std::pair<int, int> block_xy(int block) const {
    return {(block % blocks_x_) << kBlockShift, (block / blocks_x_) << kBlockShift};
  }
  [[nodiscard]] static std::pair<int, int> slot_xy(int slot) {
    return {slot & ((1 << kBlockShift) - 1), slot >> kBlockShift};
  }
  // the first cell of the tile at `slot` of the block whose first tile is `origin` (block_xy)
  [[nodiscard]] static std::pair<int, int> first_cell(std::pair<int, int> origin, int slot) {
    const auto [sx, sy] = slot_xy(slot);
    return {(origin.first + sx) << Tile::kShift, (origin.second + sy) << Tile::kShift};
  }
  [[nodiscard]] int tile_index(int block, int slot) const {
    const auto [bx, by] = block_xy(block);
    const auto [sx, sy] = slot_xy(slot);
    return (by + sy) * tiles_x_ + bx + sx;
  }
  Block& block(int b);
  // the index of the block holding tile (tx, ty)
  [[nodiscard]] int block_at(int tx, int ty) const { return (ty >> kBlockShift) * blocks_x_ + (tx >> kBlockShift); }
  // the rows of tile (tx, ty), or null while it is all UNKNOWN
  [[nodiscard]] const std::uint64_t* peek_rows(int tx, int ty) const {
    const Block* b = blocks_[block_at(tx, ty)].get();
    const Tile* t = b == nullptr ? nullptr : b->tiles[slot_of_xy(tx, ty)].get();
    return t == nullptr ? nullptr : t->rows.data();
  }
  // the rows of a tile not yet made
  static constexpr std::array<std::uint64_t, Tile::kSize> kUnknownRows{};
  // the rows of tile (tx, ty) (kUnknownRows while it is not made), or null
  // when it is complete
  [[nodiscard]] const std::uint64_t* rows_unless_complete(int tx, int ty) const {
    if (complete(tx, ty)) return nullptr;
    const std::uint64_t* r = peek_rows(tx, ty);
    return r != nullptr ? r : kUnknownRows.data();
  }
  // whether every tile a beam from `origin` to `end` passes is complete
  [[nodiscard]] bool complete_between(GridRay::Origin origin, BeamEnd end) const;
  // whether tile (tx, ty) is complete (never, unless tracked)
  [[nodiscard]] bool complete(int tx, int ty) const {
    const Block* b = blocks_[block_at(tx, ty)].get();
    const int s = slot_of_xy(tx, ty);
    return b != nullptr && ((b->complete_mask[s >> 6] >> (s & 63)) & 1u) != 0;
  }
  // bookkeeping after tile `slot` of block `b` changed: version stamps, the
  // change log, the block's frontier and complete masks; `mark`, an
  // install's record's number for the tile's content (InstallRecord), or 0
  void note_tile(int b, int slot, std::uint32_t mark = 0);
  // (from note_tile, before the tile's version stamp is set)
  void log_change(int b, int slot, std::uint32_t mark);
  void trim_change_log();
  void note_drop(int key);

  GridGeometry geometry_;
  const std::uint16_t* free_cells_ = nullptr;  // (tiles) ground-truth free cells, when tracking
  int tiles_x_ = 0;
  int tiles_y_ = 0;
  int blocks_x_ = 0;
  std::vector<std::unique_ptr<Block>> blocks_;  // (blocks) null until first used
  std::vector<int> block_list_;                 // allocated blocks, ascending
  std::uint32_t version_ = 0;
  // recent tile changes, ascending version (whole versions), each tile's
  // latest with the tile it holds
  std::vector<LogEntry> change_log_;
  Records records_;
  std::vector<std::uint64_t> spare_bits_;  // (install) the words of the last record dropped, for the next
  std::uint64_t log_base_ = 0;  // the position of change_log_[0] among every change logged
  std::size_t change_log_keep_ = kChangeLogKeep;
  std::vector<DropStamp> drop_log_;  // ascending version
  std::size_t drop_log_compacted_ = 0;
};

}  // namespace swarmex
