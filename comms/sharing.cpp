#include "comms/sharing.h"

#include <algorithm>

namespace swarmex::comms {

void RangeSharing::collect(int self, const std::vector<LocalMap>& maps, const int* neighbours,
                           int count, std::vector<CellUpdate>& out, ShareStats& stats) {
  auto& seen = last_seen_[self];
  const LocalMap& mine = maps[self];
  std::vector<int> tiles;
  for (int n = 0; n < count; ++n) {
    const int j = neighbours[n];
    auto it = std::lower_bound(seen.begin(), seen.end(), j,
                               [](const Contact& e, int id) { return e.sender < id; });
    if (it == seen.end() || it->sender != j) it = seen.insert(it, Contact{j, 0, 0});
    const LocalMap& theirs = maps[j];
    // the cells the sender changed since the last contact, if it still
    // remembers them all; otherwise every tile it changed since
    std::int64_t cells = 0;
    tiles.clear();
    const bool by_cell = theirs.for_each_cell_changed_since(it->sender_version, [&](std::int32_t c) {
      ++cells;
      if (theirs.at(c) > mine.at(c)) out.push_back({c, theirs.at(c)});
    });
    if (!by_cell) {
      theirs.for_each_tile_changed_since(it->sender_version, [&](int t) { tiles.push_back(t); });
    }
    const std::size_t sent = tiles.size();
    mine.for_each_tile_dropped_since(it->receiver_version, [&](int t) { tiles.push_back(t); });
    if (tiles.size() > sent) {  // a tile both sent and dropped is joined once
      std::sort(tiles.begin(), tiles.end());
      tiles.erase(std::unique(tiles.begin(), tiles.end()), tiles.end());
    }
    for (int t : tiles) mine.collect_join(theirs, t, out);
    it->sender_version = theirs.version();
    it->receiver_version = mine.version() + 1;  // the apply that follows
    stats.messages += 1;
    stats.bytes += kHeaderBytes + cells * kCellBytes + static_cast<std::int64_t>(tiles.size()) * kTileBytes;
  }
}

}  // namespace swarmex::comms
