#pragma once
// Map sharing between robots (model.md): `range` sends a robot's local map to
// every robot within R, merged by the join; `global` gives all robots one map.
// Range sharing sends deltas: only the tiles that changed since the receiver
// last merged that sender, which gives exactly the full-map join because the
// join is idempotent and maps only rise.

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
  /// parallel. The caller applies `out` to the receiver's map afterwards.
  void collect(int self, const std::vector<LocalMap>& maps, const int* neighbours, int count,
               std::vector<CellUpdate>& out, ShareStats& stats);

 private:
  // per receiver: (sender, sender's map version when last merged), by sender
  std::vector<std::vector<std::pair<int, std::uint64_t>>> last_seen_;
};

}  // namespace swarmex::comms
