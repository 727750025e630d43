#include "engine/grid.h"

#include <catch2/catch.hpp>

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
