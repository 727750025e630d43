#include "engine/png_io.h"

#include <spng.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>

namespace swarmex {
namespace {

struct CtxDeleter {
  void operator()(spng_ctx* c) const { spng_ctx_free(c); }
};
using Ctx = std::unique_ptr<spng_ctx, CtxDeleter>;

void check(int err, const std::string& what) {
  if (err != 0) throw std::runtime_error(what + ": " + spng_strerror(err));
}

std::vector<unsigned char> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open file");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_file(const std::string& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw std::runtime_error("cannot write " + path);
}

void encode(const std::string& path, int width, int height, std::uint8_t color_type,
            const std::vector<std::uint8_t>& pixels) {
  Ctx ctx(spng_ctx_new(SPNG_CTX_ENCODER));
  spng_set_option(ctx.get(), SPNG_ENCODE_TO_BUFFER, 1);
  spng_ihdr ihdr{};
  ihdr.width = static_cast<std::uint32_t>(width);
  ihdr.height = static_cast<std::uint32_t>(height);
  ihdr.bit_depth = 8;
  ihdr.color_type = color_type;
  check(spng_set_ihdr(ctx.get(), &ihdr), "png header");
  check(spng_encode_image(ctx.get(), pixels.data(), pixels.size(), SPNG_FMT_PNG,
                          SPNG_ENCODE_FINALIZE),
        "png encode");
  std::size_t len = 0;
  int err = 0;
  void* buf = spng_get_png_buffer(ctx.get(), &len, &err);
  check(err, "png buffer");
  std::unique_ptr<void, decltype(&std::free)> owned(buf, &std::free);
  write_file(path, buf, len);
}

}  // namespace

GreyImage read_png_grey(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file(path);
  Ctx ctx(spng_ctx_new(0));
  check(spng_set_png_buffer(ctx.get(), bytes.data(), bytes.size()), "not a PNG");
  spng_ihdr ihdr{};
  check(spng_get_ihdr(ctx.get(), &ihdr), "not a valid PNG");
  std::size_t size = 0;
  check(spng_decoded_image_size(ctx.get(), SPNG_FMT_RGBA8, &size), "PNG size");
  std::vector<std::uint8_t> rgba(size);
  check(spng_decode_image(ctx.get(), rgba.data(), size, SPNG_FMT_RGBA8, SPNG_DECODE_TRNS),
        "corrupt PNG");
  GreyImage img;
  img.width = static_cast<int>(ihdr.width);
  img.height = static_cast<int>(ihdr.height);
  img.grey.resize(static_cast<std::size_t>(img.width) * img.height);
  for (std::size_t i = 0; i < img.grey.size(); ++i) {
    const std::uint8_t* p = &rgba[4 * i];
    // mean of the channels, alpha composited over white
    const int grey = (p[0] + p[1] + p[2]) / 3;
    img.grey[i] = static_cast<std::uint8_t>((grey * p[3] + 255 * (255 - p[3])) / 255);
  }
  return img;
}

OccupancyGrid grid_from_image(const GreyImage& image, const GridGeometry& geometry) {
  OccupancyGrid grid(geometry);
  for (int iy = 0; iy < geometry.height; ++iy) {
    // world row iy (from the bottom) samples image row py (from the top)
    const int py = image.height - 1 -
                   static_cast<int>((static_cast<std::int64_t>(iy) * 2 + 1) * image.height /
                                    (2 * static_cast<std::int64_t>(geometry.height)));
    for (int ix = 0; ix < geometry.width; ++ix) {
      const int px = static_cast<int>((static_cast<std::int64_t>(ix) * 2 + 1) * image.width /
                                      (2 * static_cast<std::int64_t>(geometry.width)));
      grid.set_wall(ix, iy, image.grey[static_cast<std::size_t>(py) * image.width + px] <= 127);
    }
  }
  return grid;
}

void write_png_rgb(const std::string& path, int width, int height,
                   const std::vector<std::uint8_t>& rgb) {
  encode(path, width, height, SPNG_COLOR_TYPE_TRUECOLOR, rgb);
}

void write_grid_png(const std::string& path, const OccupancyGrid& grid) {
  const GridGeometry& g = grid.geometry();
  std::vector<std::uint8_t> grey(static_cast<std::size_t>(g.cell_count()));
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      grey[static_cast<std::size_t>(g.height - 1 - iy) * g.width + ix] =
          grid.is_wall(ix, iy) ? 0 : 255;
    }
  }
  encode(path, g.width, g.height, SPNG_COLOR_TYPE_GRAYSCALE, grey);
}

}  // namespace swarmex
