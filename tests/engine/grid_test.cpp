#include "engine/grid.h"

#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdlib>
#include <random>
#include <utility>
#include <vector>

using namespace swarmex;

TEST_CASE("disc overlap with wall cells is exact at the cell corner", "[grid]") {
  OccupancyGrid g(GridGeometry{10, 10, 1.0});
  g.set_wall(5, 5, true);  // square [5,6] x [5,6]
  CHECK(g.disc_hits_wall(4.5, 5.5, 0.6));       // 0.5 from the left face
  CHECK_FALSE(g.disc_hits_wall(4.5, 5.5, 0.4));
  // diagonal from the corner (5, 5): distance sqrt(0.5) ~ 0.707
  CHECK(g.disc_hits_wall(4.5, 4.5, 0.71));
  CHECK_FALSE(g.disc_hits_wall(4.5, 4.5, 0.70));
  CHECK(g.disc_hits_wall(0.2, 5.0, 0.3));  // leaves the grid
}

TEST_CASE("reachable cells are the 4-connected free component of the seeds", "[grid]") {
  OccupancyGrid g(GridGeometry{5, 5, 1.0});
  for (int i = 0; i < 5; ++i) g.set_wall(2, i, true);  // a full wall column
  const auto reach = reachable_free_cells(g, {g.geometry().index(0, 0)});
  int count = 0;
  for (auto r : reach) count += r;
  CHECK(count == 10);
  CHECK(reach[g.geometry().index(1, 4)] == 1);
  CHECK(reach[g.geometry().index(3, 0)] == 0);
}

TEST_CASE("a cell's clearance is its chessboard distance to the nearest wall or the edge, at most 255", "[grid]") {
  // sparse walls (distances grow past the 255 cap on the wide grid) and
  // dense ones, on grids of odd shapes
  struct Case {
    int w, h;
    unsigned one_in;  // a cell is a wall with probability 1 / one_in
  };
  for (const Case c : {Case{1, 1, 2}, Case{7, 3, 3}, Case{64, 40, 5}, Case{600, 560, 60000}, Case{40, 700, 50000}}) {
    OccupancyGrid g(GridGeometry{c.w, c.h, 0.02});
    std::mt19937 rng(static_cast<unsigned>(c.w * 1000 + c.h));
    std::vector<std::pair<int, int>> walls;
    for (int iy = 0; iy < c.h; ++iy) {
      for (int ix = 0; ix < c.w; ++ix) {
        if (rng() % c.one_in == 0) {
          g.set_wall(ix, iy, true);
          walls.emplace_back(ix, iy);
        }
      }
    }
    g.refresh_clearance();
    for (int iy = 0; iy < c.h; ++iy) {
      for (int ix = 0; ix < c.w; ++ix) {
        // the edge: the cells just outside the grid are walls
        int want = std::min({ix + 1, iy + 1, c.w - ix, c.h - iy});
        for (const auto& [wx, wy] : walls) want = std::min(want, std::max(std::abs(wx - ix), std::abs(wy - iy)));
        INFO(c.w << " x " << c.h << " cell " << ix << ", " << iy);
        REQUIRE(g.clearance()[static_cast<std::size_t>(g.geometry().index(ix, iy))] == std::min(want, 255));
      }
    }
  }
}
