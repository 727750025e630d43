#pragma once
// PNG maps (Stage convention) and RGB image output, via libspng.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/grid.h"

namespace swarmex {

/// A decoded image: grey value (0..255, alpha composited on white) a pixel,
/// row-major from the top row.
struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> grey;
};

/// Reads any PNG (1/8/16-bit grey, palette, RGB, RGBA). Throws
/// std::runtime_error with libspng's reason when the file is missing or corrupt.
[[nodiscard]] GreyImage read_png_grey(const std::string& path);

/// Stage convention: a pixel with grey <= 127 is an obstacle. The image is
/// stretched to the geometry by nearest-pixel sampling at each cell centre.
[[nodiscard]] OccupancyGrid grid_from_image(const GreyImage& image, const GridGeometry& geometry);

/// Writes an RGB image (3 bytes a pixel, top row first).
void write_png_rgb(const std::string& path, int width, int height,
                   const std::vector<std::uint8_t>& rgb);

/// Writes a grid as a 1-byte grey PNG (wall black, free white), top row first.
void write_grid_png(const std::string& path, const OccupancyGrid& grid);

}  // namespace swarmex
