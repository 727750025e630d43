#include "agents/local_map.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cstring>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace swarmex {

// three plain loops over the rows, which the compiler vectorises; built
// for AVX2 (four rows at a time) and for the x86-64 baseline, the loader
// picking one (integer operations: both give the same result)
__attribute__((target_clones("avx2", "default"))) void join_all_rows(
    const std::uint64_t* a, const std::uint64_t* b, std::uint64_t* joined, std::uint64_t& gain_a,
    std::uint64_t& gain_b) {
  for (int r = 0; r < Tile::kSize; ++r) joined[r] = join_rows(a[r], b[r]);
  std::uint64_t ga = 0, gb = 0;
  for (int r = 0; r < Tile::kSize; ++r) ga |= joined[r] ^ a[r];
  for (int r = 0; r < Tile::kSize; ++r) gb |= joined[r] ^ b[r];
  gain_a = ga;
  gain_b = gb;
}

// (built with the processor's popcnt where it has one, and for the x86-64
// baseline, which counts bits in a library call: both count alike)
__attribute__((target_clones("popcnt", "default"))) void Tile::recount() {
  int k = 0, f = 0, cs = 0, rs = 0;
  std::uint32_t fr = 0;
  for (int row = 0; row < kSize; ++row) {
    k += std::popcount(known_lanes(rows[row]));
    const std::uint64_t fl = frontier_lanes(rows[row]);
    const int n = std::popcount(fl);
    f += n;
    rs += n * row;
    if (n > 0) fr |= std::uint32_t{1} << row;
    for (std::uint64_t l = fl; l != 0; l &= l - 1) cs += std::countr_zero(l) / 2;
  }
  known = static_cast<std::uint16_t>(k);
  frontiers = static_cast<std::uint16_t>(f);
  frontier_col_sum = static_cast<std::uint16_t>(cs);
  frontier_row_sum = static_cast<std::uint16_t>(rs);
  frontier_rows = fr;
}

namespace {
// a tile's FREE cells (built like Tile::recount)
__attribute__((target_clones("popcnt", "default"))) int count_free(const Tile& t) {
  int free = 0;
  for (std::uint64_t r : t.rows) free += std::popcount(free_lanes(r));
  return free;
}
}  // namespace

LocalMap::LocalMap(const GridGeometry& geometry, std::size_t change_log_keep)
    : geometry_(geometry),
      tiles_x_(tiles_across(geometry.width)),
      tiles_y_(tiles_across(geometry.height)),
      blocks_x_((tiles_x_ + (1 << kBlockShift) - 1) >> kBlockShift),
      change_log_keep_(change_log_keep) {
  const int blocks_y = (tiles_y_ + (1 << kBlockShift) - 1) >> kBlockShift;
  blocks_.resize(static_cast<std::size_t>(blocks_x_) * blocks_y);
}

LocalMap::LocalMap(const LocalMap& other)
    : geometry_(other.geometry_),
      free_cells_(other.free_cells_),
      tiles_x_(other.tiles_x_),
      tiles_y_(other.tiles_y_),
      blocks_x_(other.blocks_x_),
      blocks_(other.blocks_.size()),
      block_list_(other.block_list_),
      version_(other.version_),
      change_log_(other.change_log_),
      records_(other.records_),
      log_base_(other.log_base_),
      change_log_keep_(other.change_log_keep_),
      drop_log_(other.drop_log_),
      drop_log_compacted_(other.drop_log_compacted_) {
  for (int b : block_list_) blocks_[b] = std::make_unique<Block>(*other.blocks_[b]);
}

LocalMap& LocalMap::operator=(const LocalMap& other) {
  if (this != &other) *this = LocalMap(other);
  return *this;
}

LocalMap::Block& LocalMap::block(int b) {
  if (!blocks_[b]) {
    blocks_[b] = std::make_unique<Block>();
    block_list_.insert(std::lower_bound(block_list_.begin(), block_list_.end(), b), b);
  }
  return *blocks_[b];
}

void LocalMap::note_tile(int b, int slot, std::uint32_t mark) {
  Block& blk = *blocks_[b];
  const Tile& t = *blk.tiles[slot].get();
  if (change_log_keep_ != kNoChangeLog) log_change(b, slot, mark);
  blk.version[slot] = version_;
  blk.max_version = version_;
  const std::uint64_t bit = std::uint64_t{1} << (slot & 63);
  if (t.frontiers > 0) blk.frontier_mask[slot >> 6] |= bit;
  else blk.frontier_mask[slot >> 6] &= ~bit;
  // a complete tile stays complete: under track_complete's condition no
  // FREE cell falls
  if (free_cells_ != nullptr && (blk.complete_mask[slot >> 6] & bit) == 0) {
    const int need = free_cells_[tile_index(b, slot)];
    // (FREE cells are known and not FRONTIER)
    if (t.known - t.frontiers >= need && count_free(t) == need) {
      blk.complete_mask[slot >> 6] |= bit;
    }
  }
}

void LocalMap::log_change(int b, int slot, std::uint32_t mark) {
  Block& blk = *blocks_[b];
  const Tile* t = blk.tiles[slot].get();
  if (blk.version[slot] == version_) {
    // another visit in this version: its first left the tile held by this
    // map alone, so the entry already names it (and is never trimmed yet)
    assert(blk.log_at[slot] != 0 && change_log_[blk.log_at[slot] - 1].content == t);
    return;
  }
  const bool new_version = change_log_.empty() || change_log_.back().version != version_;
  if (new_version && change_log_.size() > 2 * change_log_keep_) trim_change_log();
  // the tile's earlier entry no longer tells what it holds
  if (const std::uint32_t at = blk.log_at[slot]; at != 0) {
    change_log_[at - 1].content = nullptr;
    // and its install record no longer holds it
    // (the mark read only where a record may hold the entry: it is another
    // line to fetch)
    const std::uint64_t pos = log_base_ + at - 1;
    if (const std::uint32_t mark = records_.empty() || pos < records_.front().log_begin ? 0 : blk.log_mark[slot];
        mark != 0) {
      for (InstallRecord* r = records_.end(); r != records_.begin();) {
        if (--r; pos < r->log_begin || pos >= r->log_end) continue;
        std::uint64_t& word = r->bits[(mark - 1) >> 6];
        const std::uint64_t bit = std::uint64_t{1} << ((mark - 1) & 63);
        r->live -= (word & bit) != 0;
        word &= ~bit;
        break;
      }
    }
  }
  change_log_.push_back({version_, make_key(b, slot), t});
  blk.log_at[slot] = static_cast<std::uint32_t>(change_log_.size());
  blk.log_mark[slot] = mark;
}

void LocalMap::trim_change_log() {
  // keep fewer than `keep` of the newest entries: drop every version up to
  // the one `keep` entries from the end, whole (versions before this one
  // are complete)
  const std::uint32_t last_dropped = change_log_[change_log_.size() - change_log_keep_].version;
  const auto cut = std::upper_bound(change_log_.begin(), change_log_.end(), last_dropped,
                                    [](std::uint32_t v, const LogEntry& e) { return v < e.version; });
  auto at = [&](const LogEntry& e) -> std::uint32_t& {
    return blocks_[key_block(e.key)]->log_at[key_slot(e.key)];
  };
  for (auto e = change_log_.begin(); e != cut; ++e) {
    if (e->content != nullptr) at(*e) = 0;
  }
  log_base_ += static_cast<std::uint64_t>(cut - change_log_.begin());
  change_log_.erase(change_log_.begin(), cut);
  while (!records_.empty() && records_.front().log_begin < log_base_) records_.pop_front();
  for (std::size_t k = 0; k < change_log_.size(); ++k) {
    if (change_log_[k].content != nullptr) at(change_log_[k]) = static_cast<std::uint32_t>(k + 1);
  }
}

void LocalMap::note_drop(int key) {
  if (!drop_log_.empty() && drop_log_.back().version == version_ && drop_log_.back().key == key) return;
  drop_log_.push_back({version_, key});
  if (drop_log_.size() <= 2 * drop_log_compacted_ + 256) return;
  // only each tile's latest drop is ever needed
  std::vector<DropStamp> latest = drop_log_;
  std::sort(latest.begin(), latest.end(), [](const DropStamp& a, const DropStamp& b) {
    return a.key != b.key ? a.key < b.key : a.version > b.version;
  });
  latest.erase(std::unique(latest.begin(), latest.end(),
                           [](const DropStamp& a, const DropStamp& b) { return a.key == b.key; }),
               latest.end());
  std::sort(latest.begin(), latest.end(), [](const DropStamp& a, const DropStamp& b) {
    return a.version != b.version ? a.version < b.version : a.key < b.key;
  });
  drop_log_ = std::move(latest);
  drop_log_compacted_ = drop_log_.size();
}

/// Writes cells one at a time, keeping the tile it is in at hand (a beam's
/// cells run through a few tiles in order) and doing the map's per-tile
/// bookkeeping once per visit. A tile is made writable (allocated, or copied
/// if shared) only when a cell in it actually changes.
class LocalMap::Writer {
 public:
  Writer(LocalMap& map, std::vector<CellChange>* changes) : m_(map), changes_(changes) {}
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer() { flush(); }

  std::uint8_t get(int ix, int iy) {
    focus(ix, iy);
    const Tile* t = ref_ == nullptr ? nullptr : ref_->get();
    return t == nullptr ? std::uint8_t{kUnknown} : t->get(ix & (Tile::kSize - 1), iy & (Tile::kSize - 1));
  }

  [[gnu::noinline]] void set(int ix, int iy, std::uint8_t value) {
    const std::uint8_t before = get(ix, iy);
    if (before == value) return;
    if (tile_ == nullptr) make_writable();
    tile_->set(ix & (Tile::kSize - 1), iy & (Tile::kSize - 1), value);
    tile_->count_change(ix & (Tile::kSize - 1), iy & (Tile::kSize - 1), before, value);
    if (value < before) m_.note_drop(make_key(b_, slot_));
    if (changes_ != nullptr) changes_->push_back({m_.geometry_.index(ix, iy), before, value});
  }

 private:
  void focus(int ix, int iy) {
    const int tx = ix >> Tile::kShift, ty = iy >> Tile::kShift;
    if (tx == tx_ && ty == ty_) return;
    flush();
    tx_ = tx;
    ty_ = ty;
    b_ = m_.block_at(tx, ty);
    slot_ = slot_of_xy(tx, ty);
    Block* blk = m_.blocks_[b_].get();
    ref_ = blk == nullptr ? nullptr : &blk->tiles[slot_];
  }
  void make_writable() {
    if (ref_ == nullptr) ref_ = &m_.block(b_).tiles[slot_];
    if (!*ref_) *ref_ = TileRef::make();
    tile_ = &ref_->writable();
  }
  void flush() {
    if (tile_ != nullptr) m_.note_tile(b_, slot_);
    tile_ = nullptr;
  }

  LocalMap& m_;
  std::vector<CellChange>* changes_;
  int tx_ = -1, ty_ = -1, b_ = 0, slot_ = 0;
  TileRef* ref_ = nullptr;  // the focused tile's slot, null while its block is not allocated
  Tile* tile_ = nullptr;    // the focused tile once written in this visit
};

std::uint8_t LocalMap::at(std::int32_t cell) const {
  const int ix = cell % geometry_.width, iy = cell / geometry_.width;
  const Tile* t = tile((iy >> Tile::kShift) * tiles_x_ + (ix >> Tile::kShift));
  return t == nullptr ? std::uint8_t{kUnknown} : t->get(ix & (Tile::kSize - 1), iy & (Tile::kSize - 1));
}

std::vector<std::uint8_t> LocalMap::dense() const {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(geometry_.cell_count()), kUnknown);
  for_each_tile([&](int t, const Tile& tile) {
    const int x0 = (t % tiles_x_) << Tile::kShift, y0 = (t / tiles_x_) << Tile::kShift;
    const int x1 = std::min(x0 + Tile::kSize, geometry_.width);
    const int y1 = std::min(y0 + Tile::kSize, geometry_.height);
    for (int iy = y0; iy < y1; ++iy) {
      for (int ix = x0; ix < x1; ++ix) out[geometry_.index(ix, iy)] = tile.get(ix - x0, iy - y0);
    }
  });
  return out;
}

namespace {

// A cell's word with its in-tile bits masked off: the same for every cell of
// one tile, so it tells the tile by one compare
constexpr std::uint32_t kTileKeyMask = ~((Tile::kSize - 1u) << 16 | (Tile::kSize - 1u));
std::uint32_t tile_key(const ScanCell& c) { return c.word() & kTileKeyMask; }

// The first of cells[c, last) (c < last) outside the tile of cells[c]: a
// beam's listed cells in one tile are a run
int skip_tile(const ScanCell* cells, int c, int last) {
  const std::uint32_t key = tile_key(cells[c]);
  ++c;
#ifdef __SSE2__
  const __m128i mask = _mm_set1_epi32(static_cast<int>(kTileKeyMask));
  const __m128i want = _mm_set1_epi32(static_cast<int>(key));
  for (; c + 4 <= last; c += 4) {
    __m128i v;
    std::memcpy(&v, cells + c, 16);  // four words (ScanCell's layout is asserted)
    const int eq = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(v, mask), want)));
    if (eq != 0xF) return c + std::countr_one(static_cast<unsigned>(eq));
  }
#endif
  while (c < last && tile_key(cells[c]) == key) ++c;
  return c;
}

// The first of cells[c, last) that lies outside the tile with key `key`
// (whose rows are `rows`) or is not FREE there: integrate's run of cells
// with nothing to do. (Four cells at a time with AVX2, their rows gathered,
// was measured slower: map phase 0.84 against 0.73 s, 100 robots.)
int free_run(const ScanCell* cells, int c, int last, const std::uint64_t* rows, std::uint32_t key) {
  for (; c < last && tile_key(cells[c]) == key; ++c) {
    const ScanCell cell = cells[c];
    if (((rows[cell.iy & (Tile::kSize - 1)] >> (2 * (cell.ix & (Tile::kSize - 1)))) & 3u) != kFree) break;
  }
  return c;
}

// whether `next` holds WALL in a cell where `old` (null: all UNKNOWN) does
// not: most merged tiles gain no wall, and this asks without a branch a row
bool gains_walls(const Tile* old, const Tile& next) {
  std::uint64_t gained = 0;
  if (old == nullptr) {
    for (int row = 0; row < Tile::kSize; ++row) gained |= wall_lanes(next.rows[row]);
  } else {
    for (int row = 0; row < Tile::kSize; ++row) gained |= wall_lanes(next.rows[row]) & ~wall_lanes(old->rows[row]);
  }
  return gained != 0;
}

}  // namespace

void LocalMap::append_new_walls(int key, const Tile* old, const Tile& next, std::vector<CellChange>& changes) const {
  if (!gains_walls(old, next)) return;
  const auto [x0, y0] = first_cell(block_xy(key_block(key)), key_slot(key));
  for (int row = 0; row < Tile::kSize; ++row) {
    const std::uint64_t was = old != nullptr ? old->rows[row] : 0;
    for (std::uint64_t l = wall_lanes(next.rows[row]) & ~wall_lanes(was); l != 0; l &= l - 1) {
      const int col = std::countr_zero(l) / 2;
      changes.push_back({geometry_.index(x0 + col, y0 + row), static_cast<std::uint8_t>((was >> (2 * col)) & 3u), kWall});
    }
  }
}

bool LocalMap::complete_between(GridRay::Origin origin, BeamEnd end) const {
  // the tiles of the box from the origin's cell to the end cell (held to
  // the grid: the cells before the end are inside it) hold every cell of
  // the beam; a box of more than 16 tiles is not worth the asking
  const auto tile_of = [](int cell, int cells) { return std::clamp(cell, 0, cells - 1) >> Tile::kShift; };
  const int ox = static_cast<int>(origin.x >> GridRay::kPosBits), oy = static_cast<int>(origin.y >> GridRay::kPosBits);
  const int ax = tile_of(ox, geometry_.width), bx = tile_of(end.ix, geometry_.width);
  const int ay = tile_of(oy, geometry_.height), by = tile_of(end.iy, geometry_.height);
  const int x0 = std::min(ax, bx), x1 = std::max(ax, bx), y0 = std::min(ay, by), y1 = std::max(ay, by);
  if ((x1 - x0 + 1) * (y1 - y0 + 1) > 16) return false;
  for (int ty = y0; ty <= y1; ++ty) {
    for (int tx = x0; tx <= x1; ++tx) {
      if (!complete(tx, ty)) return false;
    }
  }
  return true;
}

void LocalMap::integrate(const Scan& scan, std::vector<CellChange>* changes) {
  ++version_;
  Writer w(*this, changes);
  const int beams = static_cast<int>(scan.hit.size());
  constexpr int kLast = Tile::kSize - 1;
  for (int k = 0; k < beams; ++k) {
    if (scan.hit[k] == kHitDropped) continue;
    if (scan.unlisted && !complete_between(scan.origin, scan.end[k])) {
      GridRay ray = scan.ray(geometry_, k);
      // the cells before the end: most are FREE already, so look at the
      // tile's rows directly and go through the writer only for a cell that
      // changes; leap over a complete tile. A tile not yet made reads as
      // all-UNKNOWN rows
      while (!ray.at_end()) {
        const int tx = ray.ix() >> Tile::kShift, ty = ray.iy() >> Tile::kShift;
        if (complete(tx, ty)) {
          // to the tile's far edges along the ray (cells of a complete tile
          // that lie outside the grid are never walked: the ray ends first)
          ray.leap(ray.to_block_edge_x(kLast), ray.to_block_edge_y(kLast));
          continue;
        }
        const std::uint64_t* r = peek_rows(tx, ty);
        if (r == nullptr) r = kUnknownRows.data();
        do {
          const int ix = ray.ix(), iy = ray.iy();
          if (((r[iy & kLast] >> (2 * (ix & kLast))) & 3u) != kFree) {
            // the write may make or copy the tile
            w.set(ix, iy, kFree);
            r = peek_rows(tx, ty);
          }
          ray.step();
        } while (!ray.at_end() && (ray.ix() >> Tile::kShift) == tx && (ray.iy() >> Tile::kShift) == ty);
      }
    } else {
      // the listed cells before the end (a thin scan left out the cells
      // this map held FREE and its complete tiles; a cell can still be
      // listed twice, and a plain scan lists every cell): look at the
      // tile's rows directly and go through the writer only for a cell that
      // changes; pass over a complete tile's cells (complete since the scan
      // was taken). A tile not yet made reads as all-UNKNOWN rows; the tile
      // is told by one compare of its key
      const ScanCell* cell = scan.cells.data();
      const int last = scan.listed[k];
      for (int c = scan.first_listed(k); c < last;) {
        const int tx = cell[c].ix >> Tile::kShift, ty = cell[c].iy >> Tile::kShift;
        if (complete(tx, ty)) {
          c = skip_tile(cell, c, last);
          continue;
        }
        const std::uint64_t* r = peek_rows(tx, ty);
        const std::uint32_t key = tile_key(cell[c]);
        c = free_run(cell, c, last, r == nullptr ? kUnknownRows.data() : r, key);
        if (c == last || tile_key(cell[c]) != key) continue;  // the run ends at the next tile
        // a cell to free; the write may make or copy the tile, so the next
        // cell looks its tile up again
        w.set(cell[c].ix, cell[c].iy, kFree);
        ++c;
      }
    }
    const int ix = scan.end[k].ix, iy = scan.end[k].iy;
    if (!geometry_.inside(ix, iy)) continue;  // the edge of the world
    if (scan.hit[k] == kHitWall) {
      w.set(ix, iy, kWall);
    } else if (scan.hit[k] == kHitNone && w.get(ix, iy) == kUnknown) {
      w.set(ix, iy, kFrontier);
    }
  }
}

void LocalMap::apply(const CellUpdate* updates, std::size_t count,
                     std::vector<CellChange>* changes) {
  ++version_;
  Writer w(*this, changes);
  for (std::size_t k = 0; k < count; ++k) {
    const int ix = updates[k].cell % geometry_.width, iy = updates[k].cell / geometry_.width;
    if (updates[k].value > w.get(ix, iy)) w.set(ix, iy, updates[k].value);
  }
}

void LocalMap::install(TileUpdate* updates, std::size_t count, std::vector<CellChange>* changes,
                       std::vector<const Tile*>* replaced, std::uint32_t round) {
  ++version_;
  const bool record = round != 0 && change_log_keep_ != kNoChangeLog;
  InstallRecord rec;
  rec.bits = std::move(spare_bits_);  // (a record dropped before lends its words)
  rec.bits.clear();
  rec.round = round;
  bool whole = true;  // every entry of the install is in the record
  for (std::size_t k = 0; k < count; ++k) {
    if (k + 2 < count) {  // the slot two updates on: its lines of the block, fetched now
      const int key = updates[k + 2].key;
      if (const Block* ahead = blocks_[key_block(key)].get(); ahead != nullptr) {
        const int s = key_slot(key);
        __builtin_prefetch(&ahead->tiles[s]);
        __builtin_prefetch(&ahead->version[s]);
        __builtin_prefetch(&ahead->log_at[s]);
        __builtin_prefetch(&ahead->log_mark[s]);
      }
    }
    TileUpdate& u = updates[k];
    TileRef next = u.lent != nullptr ? TileRef::adopt(std::exchange(u.lent, nullptr)) : std::move(u.ref);
    const int b = key_block(u.key), s = key_slot(u.key);
    TileRef& old = block(b).tiles[s];
    if (next.get() == old.get()) continue;
#ifndef NDEBUG
    for (int row = 0; row < Tile::kSize; ++row) {  // a merge lowers no cell
      assert(!old || join_rows(old->rows[row], next->rows[row]) == next->rows[row]);
    }
#endif
    if (changes != nullptr) append_new_walls(u.key, old.get(), *next.get(), *changes);
    std::swap(old, next);  // (next now holds the tile replaced)
    if (replaced != nullptr && next) {
      replaced->push_back(next.get());  // (then released: a failed push drops it as usual)
      static_cast<void>(next.release());
    }
    note_tile(b, s, record ? u.mark : 0);
    whole = whole && (u.mark != 0 || !record);
    if (record && u.mark != 0) {
      if (rec.live == 0) rec.log_begin = log_base_ + change_log_.size() - 1;  // (after any trim)
      const std::size_t w = (u.mark - 1) >> 6;
      if (rec.bits.size() <= w) rec.bits.resize(w + 1, 0);
      rec.bits[w] |= std::uint64_t{1} << ((u.mark - 1) & 63);
      ++rec.live;
      rec.log_end = log_base_ + change_log_.size();
    }
  }
  if (rec.live > 0 && whole) {
    if (records_.full()) {  // the oldest goes
      spare_bits_ = std::move(records_.front().bits);
      records_.pop_front();
    }
    records_.push_back(std::move(rec));
  } else {
    spare_bits_ = std::move(rec.bits);
  }
}

void LocalMap::join(const LocalMap& other, std::vector<CellChange>* changes) {
  std::vector<TileUpdate> ups;
  other.for_each_tile([&](int t, const Tile& theirs) {
    const Tile* best = tile(t);
    TileRef made;
    join_tile(best, made, &theirs);
    if (best != tile(t)) ups.push_back({key_of(t), keep_joined(best, made)});
  });
  install(ups.data(), ups.size(), changes);
}

double LocalMap::memory_bytes() const {
  double bytes = static_cast<double>(blocks_.capacity() * sizeof(blocks_[0]) +
                                     block_list_.capacity() * sizeof(int) +
                                     block_list_.size() * sizeof(Block) +
                                     change_log_.capacity() * sizeof(LogEntry) +
                                     drop_log_.capacity() * sizeof(DropStamp));
  for (const InstallRecord& r : records_) bytes += static_cast<double>(r.bits.capacity() * sizeof(std::uint64_t));
  bytes += static_cast<double>(spare_bits_.capacity() * sizeof(std::uint64_t));
  for_each_tile([&](int, const Tile& t) {
    bytes += static_cast<double>(sizeof(Tile)) / std::max(1, t.refs.load(std::memory_order_relaxed));
  });
  return bytes;
}

}  // namespace swarmex
