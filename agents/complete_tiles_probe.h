#pragma once
// What the simulator knows of a map's complete tiles (LocalMap::
// track_complete), for tests and benchmarks only: the robots' code has no
// way to ask it.

#include "agents/local_map.h"

namespace swarmex {

struct CompleteTilesProbe {
  static bool complete(const LocalMap& m, int tx, int ty) { return m.complete(tx, ty); }
};

}  // namespace swarmex
