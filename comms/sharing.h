#pragma once
// Map sharing between robots (model.md): `range` sends a robot's local map to
// every robot within R, merged by the join; `global` gives all robots one map.
// Range sharing sends deltas: after a merge the receiver knows at least what
// the sender knew, cell by cell, so the join can only add something where
// the sender changed a cell since, or where the receiver's own knowledge fell
// (a scan freed a WALL). Joining just those cells (or, when the sender no
// longer remembers its changes that far back, the tiles it changed) gives
// exactly the full-map join.

#include <cstdint>
#include <utility>
#include <vector>

#include "agents/local_map.h"

namespace swarmex::comms {

/// Message accounting, per robot.
struct ShareStats {
  std::int64_t messages = 0;
  std::int64_t bytes = 0;
};

/// Bytes of a message header and of one tile (2 bits a cell, plus its index).
constexpr std::int64_t kHeaderBytes = 8;
constexpr std::int64_t kTileBytes = LocalMap::kTileSize * LocalMap::kTileSize / 4 + 4;
/// Bytes of one changed cell sent on its own (index and state in 32 bits).
constexpr std::int64_t kCellBytes = 4;

/// Bytes a robot uploads to the global map per scan: its pose and ranges.
[[nodiscard]] constexpr std::int64_t global_upload_bytes(int beams) {
  return kHeaderBytes + 3 * 8 + 4 * static_cast<std::int64_t>(beams);
}

class RangeSharing {
 public:
  explicit RangeSharing(int robots) : last_seen_(static_cast<std::size_t>(robots)) {}

  /// For receiver `self`, appends to `out` what its neighbours (ids ascending)
  /// know beyond its own map, and records the contact. Reads the maps only;
  /// touches only the receiver's own bookkeeping, so receivers can run in
  /// parallel. The caller then applies `out` to the receiver's map, in one
  /// LocalMap::apply call.
  void collect(int self, const std::vector<LocalMap>& maps, const int* neighbours, int count,
               std::vector<CellUpdate>& out, ShareStats& stats);

 private:
  struct Contact {
    int sender;
    std::uint64_t sender_version;    // sender's map when last merged
    std::uint64_t receiver_version;  // receiver's map just after that merge
  };
  // per receiver: its contacts, by sender id
  std::vector<std::vector<Contact>> last_seen_;
};

}  // namespace swarmex::comms
