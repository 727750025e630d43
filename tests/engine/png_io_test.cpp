#include "engine/png_io.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "test_paths.h"
#include "test_support.h"

using namespace swarmex;

using test::wall_fraction;

TEST_CASE("a grid written as PNG reads back cell for cell", "[png]") {
  OccupancyGrid g(GridGeometry{37, 23, 0.02});
  for (int iy = 0; iy < 23; ++iy) {
    for (int ix = 0; ix < 37; ++ix) g.set_wall(ix, iy, (ix * 7 + iy * 3) % 5 == 0);
  }
  const std::string path = test::temp_dir("png") + "/g.png";
  write_grid_png(path, g);
  const GreyImage img = read_png_grey(path);
  REQUIRE(img.width == 37);
  REQUIRE(img.height == 23);
  const OccupancyGrid back = grid_from_image(img, g.geometry());
  CHECK(back.cells() == g.cells());
}

TEST_CASE("an image is stretched to the world and its first row is the top", "[png]") {
  GreyImage img{2, 2, {0, 255, 255, 255}};  // top-left pixel dark
  const OccupancyGrid g = grid_from_image(img, GridGeometry{4, 6, 0.5});
  CHECK(g.is_wall(0, 5));
  CHECK(g.is_wall(1, 3));
  CHECK_FALSE(g.is_wall(2, 5));
  CHECK_FALSE(g.is_wall(0, 2));
}

TEST_CASE("a corrupt or missing PNG is reported, not crashed on", "[png]") {
  const std::string dir = test::temp_dir("png-bad");
  CHECK_THROWS_AS(read_png_grey(dir + "/missing.png"), std::runtime_error);
  std::ofstream(dir + "/bad.png") << "\x89PNG\r\n\x1a\n not really";
  CHECK_THROWS_AS(read_png_grey(dir + "/bad.png"), std::runtime_error);
}

TEST_CASE("Stage's bitmaps load in every format they ship in", "[png][stage]") {
  const std::string dir = test::stage_maps_dir();
  if (dir.empty()) {
    WARN("../shared/maps/stage is absent: skipping");
    return;
  }
  struct Case { const char* file; int w, h; };
  for (const Case c : {Case{"cave.png", 500, 500}, Case{"simple_rooms.png", 400, 300},
                       Case{"frieburg.png", 1000, 898}, Case{"SFU_1200x615.png", 1200, 615}}) {
    INFO(c.file);
    const GreyImage img = read_png_grey(dir + "/" + c.file);
    CHECK(img.width == c.w);
    CHECK(img.height == c.h);
    const OccupancyGrid g = grid_from_image(img, GridGeometry{500, 500, 0.02});
    const double f = wall_fraction(g);
    CHECK(f > 0.01);
    CHECK(f < 0.9);
  }
}
