#pragma once
// A tile of a local map: 32 x 32 cells at 2 bits a cell, one 64-bit word a
// row. Tiles are shared between maps copy-on-write: a map writes a tile in
// place only while it is the tile's one holder, and copies it first
// otherwise. So a robot that merges a neighbour's tile holds a reference,
// not a copy, until one of them changes it.
//
// Thread safety: holders on different threads may take and drop references
// at once (the count is atomic). A tile's cells change only through a holder
// that found itself alone, and the acquire/release pair on the count orders
// that write after every other holder's last read. That needs one more
// thing of the caller: while anyone may write tiles (writable()), nobody
// may take a new reference to a tile it does not hold (share() of a
// borrowed pointer). The trial's phases keep the two apart: borrowing
// happens only while maps are read (collect), writing only after. A count
// may be low for a while (references lent during a sharing round, counted
// in a batch at its end_collect, see add_references): nothing may write or
// drop tiles then. It may be high for a while (references given up and
// dropped in a batch at the round's end, drop_references): then a write
// copies a tile it could have written in place, which changes nothing but
// the object.

#include <array>
#include <atomic>
#include <cstdint>
#include <utility>

#include "engine/slab_pool.h"
#include "engine/types.h"

namespace swarmex {

// Per-row lane masks: bit 2c is set where cell c has the property.
inline constexpr std::uint64_t kLaneLow = 0x5555555555555555ULL;
[[nodiscard]] inline std::uint64_t known_lanes(std::uint64_t r) { return (r | (r >> 1)) & kLaneLow; }
[[nodiscard]] inline std::uint64_t frontier_lanes(std::uint64_t r) { return r & ~(r >> 1) & kLaneLow; }
[[nodiscard]] inline std::uint64_t free_lanes(std::uint64_t r) { return (r >> 1) & ~r & kLaneLow; }
[[nodiscard]] inline std::uint64_t wall_lanes(std::uint64_t r) { return r & (r >> 1) & kLaneLow; }

struct Tile {
  static constexpr int kShift = 5;
  static constexpr int kSize = 1 << kShift;  ///< cells a side
  static constexpr int kCells = kSize * kSize;

  mutable std::atomic<std::int32_t> refs{1};  // holders (counted through const pointers too)
  std::uint16_t known = 0;      ///< cells not UNKNOWN
  std::uint16_t frontiers = 0;  ///< FRONTIER cells
  std::uint16_t frontier_col_sum = 0;  ///< sums of the FRONTIER cells' columns and rows
  std::uint16_t frontier_row_sum = 0;  ///< (at most 31 x 1,024: they fit)
  std::uint32_t frontier_rows = 0;     ///< bit r: row r holds a FRONTIER cell
  std::array<std::uint64_t, kSize> rows{};  ///< cell (col, row) at bits 2 col of rows[row]

  Tile() = default;
  Tile(const Tile& o)
      : known(o.known),
        frontiers(o.frontiers),
        frontier_col_sum(o.frontier_col_sum),
        frontier_row_sum(o.frontier_row_sum),
        frontier_rows(o.frontier_rows),
        rows(o.rows) {}
  Tile& operator=(const Tile&) = delete;

  // tiles come from a pool of huge-page chunks (engine/slab_pool.h)
  static void* operator new(std::size_t);
  static void operator delete(void* p) noexcept;

  [[nodiscard]] std::uint8_t get(int col, int row) const {
    return static_cast<std::uint8_t>((rows[row] >> (2 * col)) & 3u);
  }
  void set(int col, int row, std::uint8_t v) {
    rows[row] = (rows[row] & ~(std::uint64_t{3} << (2 * col))) | (std::uint64_t{v} << (2 * col));
  }
  /// Recomputes the counts and sums from the cells (in local_map.cpp,
  /// built twice, as join_all_rows is).
  void recount();
  /// Keeps the counts and sums when cell (col, row) went from `before` to
  /// `after` (call it after the cell is set).
  void count_change(int col, int row, std::uint8_t before, std::uint8_t after) {
    if (before == kUnknown) ++known;
    if (before == kFrontier) {
      --frontiers;
      frontier_col_sum = static_cast<std::uint16_t>(frontier_col_sum - col);
      frontier_row_sum = static_cast<std::uint16_t>(frontier_row_sum - row);
      if (frontier_lanes(rows[row]) == 0) frontier_rows &= ~(std::uint32_t{1} << row);
    }
    if (after == kFrontier) {
      ++frontiers;
      frontier_col_sum = static_cast<std::uint16_t>(frontier_col_sum + col);
      frontier_row_sum = static_cast<std::uint16_t>(frontier_row_sum + row);
      frontier_rows |= std::uint32_t{1} << row;
    }
  }
};

/// Tiles needed to cover `cells` cells along one axis.
[[nodiscard]] constexpr int tiles_across(int cells) { return (cells + Tile::kSize - 1) >> Tile::kShift; }

using TilePool = SlabPool<(sizeof(Tile) + 15) / 16 * 16>;
inline void* Tile::operator new(std::size_t) { return TilePool::allocate(); }
inline void Tile::operator delete(void* p) noexcept { TilePool::deallocate(p); }

/// Cell-wise maximum of two rows (the join UNKNOWN < FRONTIER < FREE < WALL
/// is the maximum of the 2-bit codes).
[[nodiscard]] inline std::uint64_t join_rows(std::uint64_t a, std::uint64_t b) {
  const std::uint64_t ah = (a >> 1) & kLaneLow, al = a & kLaneLow;
  const std::uint64_t bh = (b >> 1) & kLaneLow, bl = b & kLaneLow;
  const std::uint64_t a_greater = (ah & ~bh) | (~(ah ^ bh) & al & ~bl);
  const std::uint64_t m = a_greater | (a_greater << 1);
  return (a & m) | (b & ~m);
}

/// One counted reference to a tile (or none).
class TileRef {
 public:
  TileRef() = default;
  /// A new tile of all UNKNOWN cells, or a copy of `from`.
  static TileRef make() { return TileRef(new Tile()); }
  static TileRef copy_of(const Tile& from) { return TileRef(new Tile(from)); }
  /// Another reference to a tile someone holds.
  static TileRef share(const Tile* t) {
    if (t != nullptr) t->refs.fetch_add(1, std::memory_order_relaxed);
    return TileRef(const_cast<Tile*>(t));
  }
  /// Takes over a reference already counted (add_references).
  static TileRef adopt(const Tile* t) { return TileRef(const_cast<Tile*>(t)); }
  TileRef(const TileRef& o) : TileRef(share(o.p_)) {}
  TileRef(TileRef&& o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
  TileRef& operator=(TileRef o) noexcept {
    std::swap(p_, o.p_);
    return *this;
  }
  ~TileRef() { reset(); }

  void reset() {
    if (p_ != nullptr && p_->refs.fetch_sub(1, std::memory_order_acq_rel) == 1) delete p_;
    p_ = nullptr;
  }
  /// Gives the reference up without dropping it: the caller drops it later
  /// (drop_references).
  [[nodiscard]] const Tile* release() { return std::exchange(p_, nullptr); }
  [[nodiscard]] const Tile* get() const { return p_; }
  [[nodiscard]] const Tile* operator->() const { return p_; }
  explicit operator bool() const { return p_ != nullptr; }
  /// The tile, to write: copied first unless this is its only reference.
  Tile& writable() {
    if (p_->refs.load(std::memory_order_acquire) != 1) *this = copy_of(*p_);
    return *p_;
  }

 private:
  explicit TileRef(Tile* p) : p_(p) {}
  Tile* p_ = nullptr;
};

/// Counts `n` more references to `t` at once (for TileRef::adopt), or drops
/// `n` (from TileRef::release), deleting the tile with its last. One atomic
/// for many holders: see RangeSharing, whose receivers on all threads take
/// up the same tiles.
inline void add_references(const Tile* t, int n) { t->refs.fetch_add(n, std::memory_order_relaxed); }
inline void drop_references(const Tile* t, int n) {
  if (t->refs.fetch_sub(n, std::memory_order_acq_rel) == n) delete t;
}

/// The cell-wise join of two tiles' rows, and what it gained over each
/// (local_map.cpp: built for AVX2 and for the baseline).
void join_all_rows(const std::uint64_t* a, const std::uint64_t* b, std::uint64_t* joined,
                   std::uint64_t& gain_a, std::uint64_t& gain_b);

/// One step of joining tiles into `best`: afterwards `best` points to a
/// tile holding the cell-wise maximum of what it held and `src`. Where that
/// is `best` or `src` itself, it stays or becomes that tile (borrowed: the
/// caller keeps both alive); otherwise the join is written into `made`, a
/// tile only this caller holds, and `best` points there. (Null is all
/// UNKNOWN.) Borrowing matters: taking and dropping references to tiles
/// that other threads read contends for their cache lines.
inline void join_tile(const Tile*& best, TileRef& made, const Tile* src) {
  if (src == nullptr || src == best) return;
  if (best == nullptr) {
    best = src;
    return;
  }
  std::array<std::uint64_t, Tile::kSize> joined;
  std::uint64_t gain_best, gain_src;
  join_all_rows(best->rows.data(), src->rows.data(), joined.data(), gain_best, gain_src);
  if (gain_best == 0) return;
  if (gain_src == 0) {
    best = src;
    return;
  }
  if (!made) made = TileRef::make();
  Tile& t = made.writable();
  t.rows = joined;
  t.recount();
  best = &t;
}

/// The reference to keep for a join's result `best`: `made` if it is that.
[[nodiscard]] inline TileRef keep_joined(const Tile* best, TileRef& made) {
  return best == made.get() ? std::move(made) : TileRef::share(best);
}

}  // namespace swarmex
