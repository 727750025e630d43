#include "comms/sharing.h"

#include <algorithm>

namespace swarmex::comms {

void RangeSharing::collect(int self, const std::vector<LocalMap>& maps, const int* neighbours,
                           int count, std::vector<CellUpdate>& out, ShareStats& stats) {
  auto& seen = last_seen_[self];
  const LocalMap& mine = maps[self];
  for (int n = 0; n < count; ++n) {
    const int j = neighbours[n];
    auto it = std::lower_bound(seen.begin(), seen.end(), j,
                               [](const auto& e, int id) { return e.first < id; });
    if (it == seen.end() || it->first != j) it = seen.insert(it, {j, 0});
    const LocalMap& theirs = maps[j];
    std::int64_t tiles = 0;
    theirs.for_each_tile_changed_since(it->second, [&](int tile) {
      mine.collect_join(theirs, tile, out);
      ++tiles;
    });
    it->second = theirs.version();
    stats.messages += 1;
    stats.bytes += kHeaderBytes + tiles * kTileBytes;
  }
}

}  // namespace swarmex::comms
