#pragma once
// Map sharing between robots (model.md): `range` sends a robot's local map to
// every robot within R that hears it (Radio), merged by the join; `global`
// gives all robots one map.
// Range sharing sends deltas: after a merge the receiver knows at least what
// the sender knew, cell by cell, so the join can only add something in the
// tiles the sender changed since, or where the receiver's own knowledge fell
// (a scan freed a WALL). Joining just those tiles gives exactly the full-map
// join. A joined tile that equals the sender's is shared, not copied
// (agents/tile.h), and one the receiver already shares costs nothing. What
// a sender installed in one of the last rounds is read as a bitset over the
// round's numbered tiles, not entry by entry (LocalMap::InstallRecord).

#include <atomic>
#include <cstdint>
#include <mutex>
#include <utility>
#include <vector>

#include <tbb/enumerable_thread_specific.h>

#include "agents/local_map.h"
#include "engine/no_init_allocator.h"

namespace swarmex::comms {

/// Message accounting, per robot.
struct ShareStats {
  std::int64_t messages = 0;
  std::int64_t bytes = 0;
};

/// Bytes of a message header and of one tile (2 bits a cell, plus its index).
constexpr std::int64_t kHeaderBytes = 8;
constexpr std::int64_t kTileBytes = Tile::kCells / 4 + 4;

/// Bytes a robot uploads to the global map per scan: its pose and ranges.
[[nodiscard]] constexpr std::int64_t global_upload_bytes(int beams) {
  return kHeaderBytes + 3 * 8 + 4 * static_cast<std::int64_t>(beams);
}

/// Range mode's radio (docs/scenario.md): which of the robots in range a
/// receiver hears at one of its control steps. By default, every one.
struct Radio {
  int max_partners = 0;  ///< at most this many, the nearest (0: no bound)
  double loss = 0.0;     ///< probability that a message is lost
  [[nodiscard]] bool hears_all() const { return max_partners <= 0 && loss <= 0.0; }
};

/// Of `in_range`, the robots within range of receiver `self` (ids
/// ascending), puts in `heard` (ascending) those it hears at tick `tick`:
/// each message is lost with probability `radio.loss` (the trial's stream
/// for `self`, drawn at the tick and the sender's id, so no other draw or
/// thread moves it), and of those that arrive the `radio.max_partners`
/// nearest stay (by squared distance from x, y, the robots' positions;
/// equal distances, lower id first).
void hear(const Radio& radio, std::uint64_t seed, std::uint64_t tick, int self, const double* x,
          const double* y, const std::vector<int>& in_range, std::vector<int>& heard);

class RangeSharing {
 public:
  explicit RangeSharing(int robots)
      : last_seen_(static_cast<std::size_t>(robots)) {}
  RangeSharing(const RangeSharing&) = delete;
  RangeSharing& operator=(const RangeSharing&) = delete;
  /// (drops what a round cut short had replaced)
  ~RangeSharing() { count_all(replaced_, -1); }

  /// A sharing round, each step on no thread while another runs:
  ///   begin_round(); collect() each receiver at most once (in parallel);
  ///   end_collect(); install() each receiver's `out` (in parallel);
  ///   end_round(), before any map changes otherwise.
  /// In a round, receivers that join a tile alike hold one tile object (a
  /// tile made for one receiver is pooled and lent to the others), and the
  /// references that receivers take up and give up are counted in a batch,
  /// once per tile a thread, at end_collect() and end_round(): receivers on
  /// all threads take up the same tiles, and counting each holder moves the
  /// count's cache line between the cores every time. Collects outside a
  /// round pool nothing and count at once (install with LocalMap::install).
  void begin_round();
  void end_collect();
  void install(LocalMap& map, std::vector<TileUpdate>& updates);
  void end_round();

  /// For receiver `self`, appends to `out` the new content of every tile
  /// where its neighbours (ids ascending) know more than it does, and
  /// records the contacts. Reads the maps only and touches only the
  /// receiver's bookkeeping, so receivers can run in parallel. The caller
  /// then installs `out` into the receiver's map once no receiver is
  /// collecting any more: in a round with install() after end_collect(),
  /// every `out` of the round (a tile lent to one receiver may be held by
  /// another's `out` alone, and each lent tile's count is taken up only by
  /// its install); outside a round with LocalMap::install.
  /// With `changes`, it also appends there the cells that installing `out`
  /// will make WALL (LocalMap::install's `changes`, which the round's
  /// install() does not tell): here the tiles are still in the caches.
  void collect(int self, const std::vector<LocalMap>& maps, const int* neighbours, int count,
               std::vector<TileUpdate>& out, ShareStats& stats, std::vector<CellChange>* changes = nullptr);

 private:
  struct Contact {
    int sender;
    std::uint32_t receiver_version;  // receiver's map at the last merge (its install drops nothing)
    LocalMap::LogCursor sender_at;   // sender's map then
  };
  struct Offer {
    std::int32_t key;  // the tile's (LocalMap::key_of)
    const Tile* content;
  };
  // per receiver: its contacts, by sender id
  std::vector<std::vector<Contact>> last_seen_;
  // the contact with `sender` (made if new), looked for from `at` on,
  // which then moves past it: for senders in ascending order, `left` of
  // them still to come
  static Contact& contact_of(std::vector<Contact>& seen, std::size_t& at, int sender, int left);
  // scratch of one collect (thread-local: receivers collect in parallel)
  using Offers = std::vector<Offer, NoInitAllocator<Offer>>;  // (room made for a log's entries is not cleared)
  static thread_local Offers offers_;
  static thread_local std::vector<const Tile*> seen_;
  static thread_local std::vector<int> dropped_;
  struct Group {
    std::int32_t key;
    const Tile* had;   // the receiver's tile
    const Tile* best;  // the join so far (borrowed, or `made`)
    TileRef made;
  };
  static thread_local std::vector<std::int32_t> group_of_;
  static thread_local std::vector<Group> groups_;
  static thread_local std::vector<std::pair<const Tile*, int>> count_table_;

  // The tiles made in this round, by tile key and content: a receiver
  // whose join equals one already pooled takes that tile instead. Only the
  // round's tiles are pooled, which nobody writes while collects run (a
  // made tile is pooled once finished), so sharing them is safe (tile.h).
  // The key is part of the match, so a pooled object still sits at one
  // tile only (which collect's pointer dedupe relies on).
  class RoundPool {
   public:
    void begin_round();
    /// The pooled tile with key `key` and the content of `t`, pooling `t`
    /// if there is none yet.
    const Tile* intern(std::int32_t key, const Tile* t);

   private:
    struct Entry {
      std::uint64_t round = 0;  // the round it was pooled in (none is 0)
      std::int32_t key = 0;
      std::uint64_t hash = 0;
      const Tile* content = nullptr;
    };
    struct alignas(64) Shard {  // (a line apiece: the threads lock different shards)
      std::mutex lock;
      std::vector<Entry> slots;  // open addressing, a power of two (empty until first used)
      std::size_t used = 0;      // this round's entries
      std::uint64_t round = 0;
    };
    static constexpr int kShards = 64;
    Shard shards_[kShards];
    std::uint64_t round_ = 0;  // (never wraps)
  };
  RoundPool pool_;

  // The round's numbers for the tiles collects hand out, one a tile
  // object, which each install keeps as a bitset
  // (LocalMap::InstallRecord). A receiver then takes each
  // neighbour's install of one of the last rounds as a few words, instead
  // of reading its log entries: in a dense swarm the receivers of a round
  // install thousands of tiles but only a few hundred tile objects. A
  // round's table names its numbered tiles for kRounds rounds; a bit set
  // in a record names a tile its map still holds, so the table's pointer
  // is good while any bit for it is set.
  static constexpr std::uint32_t kRounds = LocalMap::kKeepRecords;
  struct RoundTable {
    std::uint32_t round = 0;
    std::vector<std::pair<std::int32_t, const Tile*>> tiles;  // (key, tile) by number
  };
  // the numbers given this round, by tile object (open addressing; an
  // entry of a round past is free), and each thread's cache of them
  struct Numbered {
    const Tile* tile = nullptr;
    std::uint64_t round = 0;  // (round_id_)
    std::uint32_t number = 0;
  };
  std::mutex number_lock_;
  std::vector<Numbered> numbered_;
  // this round's id among the rounds of every RangeSharing in the process:
  // the threads' caches outlive an instance, and tile addresses are reused
  std::uint64_t round_id_ = 0;
  static std::atomic<std::uint64_t> round_ids_;
  static constexpr std::size_t kNumberCache = 4096;  // (direct-mapped)
  static thread_local std::vector<Numbered> t_numbered_;
  // 1 + the number of tile t (with key `key`) in this round
  std::uint32_t mark_of(std::int32_t key, const Tile* t);
  std::uint32_t round_no_ = 0;  // rounds begun (a trial has fewer than 2^32)
  // Numbering pays where receivers install each tile object many times (a
  // dense swarm), and costs where they do not: a round numbers its tiles
  // if the last numbered round handed out at least kMinRepeats tiles a
  // number, and otherwise one round in kSampleRounds still numbers, to
  // see whether it pays again.
  static constexpr std::uint64_t kMinRepeats = 8;
  static constexpr std::uint32_t kSampleRounds = 16;
  bool numbering_ = true;
  std::uint32_t rounds_unnumbered_ = 0;
  std::atomic<std::uint64_t> handed_{0};  // tiles handed out with a number, this round
  RoundTable tables_[kRounds];  // round r's at r % kRounds
  static thread_local std::vector<std::uint64_t> taken_[kRounds];  // a collect's bits, by table
  // what a round lends (collect) and replaces (install), per thread
  enum class Phase { idle, collecting, installing };
  Phase phase_ = Phase::idle;
  tbb::enumerable_thread_specific<std::vector<const Tile*>> lent_;
  tbb::enumerable_thread_specific<std::vector<const Tile*>> replaced_;
  // adds (sign 1) or drops (sign -1) the references in every thread's list
  static void count_all(tbb::enumerable_thread_specific<std::vector<const Tile*>>& lists, int sign);
};

}  // namespace swarmex::comms
