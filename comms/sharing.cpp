#include "comms/sharing.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cstdint>
#include <cstring>

#include <tbb/parallel_for.h>
#include <xxhash.h>

#include "engine/parallel.h"
#include "engine/random.h"

namespace swarmex::comms {

thread_local RangeSharing::Offers RangeSharing::offers_;
thread_local std::vector<const Tile*> RangeSharing::seen_;
thread_local std::vector<int> RangeSharing::dropped_;
thread_local std::vector<std::int32_t> RangeSharing::group_of_;
thread_local std::vector<RangeSharing::Group> RangeSharing::groups_;
thread_local std::vector<std::pair<const Tile*, int>> RangeSharing::count_table_;
thread_local std::vector<std::uint64_t> RangeSharing::taken_[RangeSharing::kRounds];
thread_local std::vector<RangeSharing::Numbered> RangeSharing::t_numbered_;
std::atomic<std::uint64_t> RangeSharing::round_ids_{0};

namespace {
// a slot of a power-of-two open-addressing table
std::size_t slot_hash(std::uint64_t key, std::size_t slots) {
  return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> 32) & (slots - 1);
}
// slots for a table of up to n entries (at most half full)
std::size_t slots_for(std::size_t n) {
  std::size_t slots = 64;
  while (slots < 2 * n) slots *= 2;
  return slots;
}
// the slot, from key's, that is empty or holds what is looked for
template <class Slot, class Empty, class Holds>
Slot& probe(std::vector<Slot>& table, std::uint64_t key, Empty empty, Holds holds) {
  for (std::size_t h = slot_hash(key, table.size());; h = (h + 1) & (table.size() - 1)) {
    if (empty(table[h]) || holds(table[h])) return table[h];
  }
}
// makes room in an open-addressing table for one entry more than `used`
// (keeping it at most half full, with at least `least` slots), moving
// over the entries that are not `free`, each placed by key(entry)
template <class Slot, class Free, class Key>
void make_room(std::vector<Slot>& table, std::size_t used, std::size_t least, Free free, Key key) {
  if (2 * (used + 1) <= table.size()) return;
  std::vector<Slot> old(std::max(least, 2 * table.size()));
  old.swap(table);
  for (const Slot& e : old) {
    if (!free(e)) probe(table, key(e), free, [](const Slot&) { return false; }) = e;
  }
}
// tile objects hashed by address (they are at least 64 bytes apart)
std::uint64_t address_key(const Tile* t) { return reinterpret_cast<std::uintptr_t>(t) >> 6; }
}  // namespace

void hear(const Radio& radio, std::uint64_t seed, std::uint64_t tick, int self, const double* x,
          const double* y, const std::vector<int>& in_range, std::vector<int>& heard) {
  heard.clear();
  if (radio.loss > 0.0) {
    const RandomStream draw(seed, static_cast<std::uint64_t>(self), Purpose::message_loss);
    for (int j : in_range) {
      if (!(draw.uniform(tick, static_cast<std::uint64_t>(j)) < radio.loss)) heard.push_back(j);
    }
  } else {
    heard.assign(in_range.begin(), in_range.end());
  }
  const auto most = static_cast<std::size_t>(std::max(0, radio.max_partners));
  if (most == 0 || heard.size() <= most) return;
  thread_local std::vector<std::pair<double, int>> by_distance;
  by_distance.clear();
  for (int j : heard) {
    const double dx = x[j] - x[self];
    const double dy = y[j] - y[self];
    by_distance.emplace_back(dx * dx + dy * dy, j);
  }
  const auto nth = by_distance.begin() + static_cast<std::ptrdiff_t>(most);
  std::nth_element(by_distance.begin(), nth, by_distance.end());
  heard.clear();
  for (auto e = by_distance.begin(); e != nth; ++e) heard.push_back(e->second);
  std::sort(heard.begin(), heard.end());
}

void RangeSharing::begin_round() {
  assert(phase_ == Phase::idle);
  pool_.begin_round();
  const std::size_t last = tables_[round_no_ % kRounds].tiles.size();
  if (numbering_) {
    numbering_ = handed_.load(std::memory_order_relaxed) >= kMinRepeats * std::max<std::size_t>(1, last);
    rounds_unnumbered_ = 0;
  } else {
    numbering_ = ++rounds_unnumbered_ % kSampleRounds == 0;
  }
  handed_.store(0, std::memory_order_relaxed);
  ++round_no_;
  round_id_ = round_ids_.fetch_add(1, std::memory_order_relaxed) + 1;
  RoundTable& table = tables_[round_no_ % kRounds];
  table.round = round_no_;
  table.tiles.clear();
  phase_ = Phase::collecting;
}

void RangeSharing::end_collect() {
  assert(phase_ == Phase::collecting);
  count_all(lent_, 1);  // before any install can drop a lent tile's last other holder
  phase_ = Phase::installing;
}

void RangeSharing::install(LocalMap& map, std::vector<TileUpdate>& updates) {
  assert(phase_ == Phase::installing);
  map.install(updates.data(), updates.size(), nullptr, &replaced_.local(), numbering_ ? round_no_ : 0);
}

void RangeSharing::end_round() {
  assert(phase_ == Phase::installing);
  count_all(replaced_, -1);
  phase_ = Phase::idle;
}

std::uint32_t RangeSharing::mark_of(std::int32_t key, const Tile* t) {
  if (t_numbered_.empty()) t_numbered_.resize(kNumberCache);
  Numbered& cached = t_numbered_[slot_hash(address_key(t), kNumberCache)];
  if (cached.round == round_id_ && cached.tile == t) return cached.number + 1;
  std::uint32_t number;
  {
    std::lock_guard<std::mutex> guard(number_lock_);
    auto& tiles = tables_[round_no_ % kRounds].tiles;  // (as many as this round's entries)
    auto past = [this](const Numbered& e) { return e.round != round_id_; };
    make_room(numbered_, tiles.size(), 1024, past, [](const Numbered& e) { return address_key(e.tile); });
    Numbered& e = probe(numbered_, address_key(t), past, [t](const Numbered& e) { return e.tile == t; });
    if (past(e)) {
      e = {t, round_id_, static_cast<std::uint32_t>(tiles.size())};
      tiles.emplace_back(key, t);
    }
    number = e.number;
  }
  cached = {t, round_id_, number};
  return number + 1;
}

void RangeSharing::count_all(tbb::enumerable_thread_specific<std::vector<const Tile*>>& lists, int sign) {
  auto count = [sign](std::vector<const Tile*>& tiles) {
    if (tiles.empty()) return;
    // repeats summed first (a small open-addressing table), then one
    // atomic a tile
    auto& table = count_table_;
    table.assign(slots_for(tiles.size()), {nullptr, 0});
    for (const Tile* t : tiles) {
      auto& e = probe(table, address_key(t), [](const auto& e) { return e.first == nullptr; },
                      [t](const auto& e) { return e.first == t; });
      e.first = t;
      ++e.second;
    }
    // (a locked add lets no other load or store past it, so each count's
    // cache line, which the other threads' receivers often hold too, would
    // be waited for one after another: they are fetched for writing ahead)
    std::size_t used = 0;
    for (const auto& e : table) {
      if (e.first != nullptr) table[used++] = e;
    }
    constexpr std::size_t kAhead = 8;
    for (std::size_t k = 0; k < std::min(used, kAhead); ++k) prefetch_for_write(&table[k].first->refs);
    for (std::size_t k = 0; k < used; ++k) {
      if (k + kAhead < used) prefetch_for_write(&table[k + kAhead].first->refs);
      const auto [t, n] = table[k];
      if (sign > 0) add_references(t, n);
      else drop_references(t, n);
    }
    tiles.clear();
    if (tiles.capacity() > (1u << 16)) std::vector<const Tile*>().swap(tiles);
  };
  if (std::all_of(lists.begin(), lists.end(), [](const auto& tiles) { return tiles.empty(); })) return;
  if (lists.size() <= 1) {
    for (auto& tiles : lists) count(tiles);
    return;
  }
  tbb::parallel_for(lists.range(1), [&](const auto& r) {
    for (auto& tiles : r) count(tiles);
  });
}

void RangeSharing::RoundPool::begin_round() { ++round_; }

const Tile* RangeSharing::RoundPool::intern(std::int32_t key, const Tile* t) {
  const std::uint64_t hash = XXH3_64bits_withSeed(t->rows.data(), sizeof t->rows, static_cast<std::uint64_t>(key));
  Shard& shard = shards_[hash % kShards];
  std::lock_guard<std::mutex> guard(shard.lock);
  if (shard.round != round_) {  // the shard's entries are all from rounds past
    shard.round = round_;
    shard.used = 0;
  }
  // a slot holding an entry of a round past is free
  auto stale = [this](const Entry& e) { return e.round != round_; };
  auto none = [](const Entry&) { return false; };
  if (!shard.slots.empty()) {
    const Entry& e = probe(shard.slots, hash, stale, [&](const Entry& e) {
      return e.hash == hash && e.key == key && std::memcmp(e.content->rows.data(), t->rows.data(), sizeof t->rows) == 0;
    });
    if (!stale(e)) return e.content;
  }
  make_room(shard.slots, shard.used, 64, stale, [](const Entry& e) { return e.hash; });  // (keeping this round's)
  probe(shard.slots, hash, stale, none) = {round_, key, hash, t};
  ++shard.used;
  return t;
}

RangeSharing::Contact& RangeSharing::contact_of(std::vector<Contact>& seen, std::size_t& at, int sender,
                                                int left) {
  // one walk along the contacts (the senders ascend too), which reads them
  // in order, not by halves; by halves where the contacts left far
  // outnumber the senders left
  if (seen.size() - at > 16 * static_cast<std::size_t>(left)) {
    at = static_cast<std::size_t>(std::lower_bound(seen.begin() + static_cast<std::ptrdiff_t>(at), seen.end(), sender,
                                                   [](const Contact& e, int id) { return e.sender < id; }) -
                                  seen.begin());
  } else {
    while (at < seen.size() && seen[at].sender < sender) ++at;
  }
  if (at == seen.size() || seen[at].sender != sender) {
    seen.insert(seen.begin() + static_cast<std::ptrdiff_t>(at), Contact{sender, 0, {}});
  }
  return seen[at++];
}

void RangeSharing::collect(int self, const std::vector<LocalMap>& maps, const int* neighbours,
                           int count, std::vector<TileUpdate>& out, ShareStats& stats,
                           std::vector<CellChange>* changes) {
  auto& seen = last_seen_[self];
  auto& offers = offers_;
  std::vector<int>& dropped = dropped_;
  const LocalMap& mine = maps[self];
  offers.clear();
  const bool in_round = phase_ == Phase::collecting;
  // the tables of the rounds whose install records a receiver may take:
  // those before this one, still kept
  auto usable = [&](std::uint32_t round) {
    return in_round && round != round_no_ && round_no_ - round < kRounds && tables_[round % kRounds].round == round;
  };
  for (std::uint32_t k = 0; k < kRounds; ++k) {
    taken_[k].assign(usable(tables_[k].round) ? (tables_[k].tiles.size() + 63) / 64 : 0, 0);
  }
  auto take = [&](const LocalMap::InstallRecord& r) {
    if (!usable(r.round)) return false;
    std::vector<std::uint64_t>& bits = taken_[r.round % kRounds];
    for (std::size_t w = 0; w < r.bits.size(); ++w) bits[w] |= r.bits[w];
    return true;
  };
  std::size_t at = 0;  // (contact_of's place in `seen`)
  for (int n = 0; n < count; ++n) {
    const int j = neighbours[n];
    Contact& contact = contact_of(seen, at, j, count - n);
    const LocalMap& theirs = maps[j];
    // the tiles the sender changed since the last contact, and those where
    // the receiver's own knowledge fell since (a tile in both is sent once);
    // a tile the receiver holds already, the very object, needs no join
    std::int64_t sent = 0;
    // (from the log without a branch on whether the receiver holds the
    // tile, which follows no pattern the processor could learn; entries
    // changed again later come in runs); room is made for the entries read
    // only, not those of the install records taken
    if (theirs.logged_since(contact.sender_at) >= 0) {
      std::size_t kept = offers.size();
      sent += theirs.for_each_tile_changed_since(
          contact.sender_at,
          [&](const Tile* c, int key) {
            offers[kept] = {key, c};
            kept += static_cast<std::size_t>(mine.tile_by_key(key) != c);
          },
          take, [&](std::size_t entries) { offers.resize(kept + entries); });
      offers.resize(kept);
    } else {  // (the blocks' walk, whose count is not known ahead, appends)
      theirs.for_each_tile_changed_since(contact.sender_at, [&](const Tile* c, int key) {
        ++sent;
        if (mine.tile_by_key(key) != c) offers.push_back({key, c});
      });
    }
    dropped.clear();
    mine.for_each_tile_dropped_since(contact.receiver_version, [&](int key) { dropped.push_back(key); });
    std::sort(dropped.begin(), dropped.end());
    dropped.erase(std::unique(dropped.begin(), dropped.end()), dropped.end());
    for (int key : dropped) {
      const Tile* c = theirs.tile_by_key(key);
      if (c == nullptr || theirs.changed_since_by_key(key, contact.sender_at.version)) continue;
      ++sent;
      if (mine.tile_by_key(key) != c) offers.push_back({key, c});
    }
    stats.messages += 1;
    stats.bytes += kHeaderBytes + sent * kTileBytes;
    contact.sender_at = theirs.cursor();
    contact.receiver_version = mine.version();  // (the install that follows lowers no cell)
  }
  // the tiles of the install records taken, each once
  for (std::uint32_t k = 0; k < kRounds; ++k) {
    const std::vector<std::uint64_t>& bits = taken_[k];
    for (std::size_t w = 0; w < bits.size(); ++w) {
      for (std::uint64_t m = bits[w]; m != 0; m &= m - 1) {
        const auto& [key, c] = tables_[k].tiles[64 * w + static_cast<std::size_t>(std::countr_zero(m))];
        if (mine.tile_by_key(key) != c) offers.push_back({key, c});
      }
    }
  }
  // each tile joined once over the distinct contents offered for it (the
  // join's result does not depend on their order). Many senders offer the
  // same tile object; a tile object only ever sits at one index, so the
  // object alone says which offers are repeats.
  seen_.assign(slots_for(offers.size()), nullptr);
  std::size_t kept = 0;
  for (const Offer& o : offers) {
    const Tile*& e = probe(seen_, address_key(o.content), [](const Tile* e) { return e == nullptr; },
                           [&o](const Tile* e) { return e == o.content; });
    if (e == nullptr) {
      e = o.content;
      offers[kept++] = o;
    }
  }
  offers.resize(kept);
  // group the offers by tile (joins within a tile commute, and tiles are
  // installed independently, so no order is needed): a small open-addressing
  // table from tile key to its group
  group_of_.assign(slots_for(kept), -1);
  groups_.clear();
  for (std::size_t k = 0; k < kept; ++k) {
    const Offer& o = offers[k];
    // the offered tiles sit in other robots' memory: fetch ahead
    if (k + 2 < kept) {
      const char* next = reinterpret_cast<const char*>(offers[k + 2].content->rows.data());
      for (int line = 0; line < static_cast<int>(sizeof(Tile::rows)); line += 64) __builtin_prefetch(next + line);
    }
    std::int32_t& at = probe(group_of_, static_cast<std::uint64_t>(o.key), [](std::int32_t at) { return at < 0; },
                             [&o](std::int32_t at) { return groups_[static_cast<std::size_t>(at)].key == o.key; });
    if (at < 0) {
      at = static_cast<std::int32_t>(groups_.size());
      const Tile* had = mine.tile_by_key(o.key);
      groups_.push_back({o.key, had, had, TileRef()});
    }
    Group& g = groups_[static_cast<std::size_t>(at)];
    join_tile(g.best, g.made, o.content);
  }
  const bool numbered = in_round && numbering_;
  std::uint64_t handed = 0;
  for (Group& g : groups_) {
    if (g.best == g.had) continue;
    if (changes != nullptr) mine.append_new_walls(g.key, g.had, *g.best, *changes);
    // a tile made here is pooled (it is finished, so others may share it
    // from now on); one borrowed is someone's already, which other
    // receivers borrow alike
    const Tile* pooled = in_round && g.best == g.made.get() ? pool_.intern(g.key, g.best) : g.best;
    const std::uint32_t mark = numbered ? mark_of(g.key, pooled) : 0;
    if (in_round && pooled != g.made.get()) {  // lent: counted at end_collect
      lent_.local().push_back(pooled);
      out.push_back({g.key, TileRef(), pooled, mark});
    } else {
      out.push_back({g.key, keep_joined(pooled, g.made), nullptr, mark});
    }
    handed += numbered;
  }
  if (handed > 0) handed_.fetch_add(handed, std::memory_order_relaxed);
  groups_.clear();  // drops the tiles made and not kept
  if (offers.capacity() > (1u << 14)) Offers().swap(offers);
  if (seen_.capacity() > (1u << 15)) std::vector<const Tile*>().swap(seen_);
}

}  // namespace swarmex::comms
