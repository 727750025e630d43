#include "engine/render.h"

#include <algorithm>
#include <cmath>

#include "engine/png_io.h"

namespace swarmex {
namespace {

struct Canvas {
  int width, height;
  double px_per_m;
  double world_h_m;
  std::vector<std::uint8_t> rgb;

  void put(int x, int y, const unsigned char* c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
  // world metres -> pixel (top row first)
  [[nodiscard]] double px(double x) const { return x * px_per_m; }
  [[nodiscard]] double py(double y) const { return (world_h_m - y) * px_per_m; }

  void line(double x0, double y0, double x1, double y1, const unsigned char* c) {
    const double a0 = px(x0), b0 = py(y0), a1 = px(x1), b1 = py(y1);
    const int steps = static_cast<int>(std::ceil(std::max(std::fabs(a1 - a0), std::fabs(b1 - b0)))) + 1;
    for (int s = 0; s <= steps; ++s) {
      const double f = static_cast<double>(s) / steps;
      put(static_cast<int>(a0 + f * (a1 - a0)), static_cast<int>(b0 + f * (b1 - b0)), c);
    }
  }
  void disc(double x, double y, double r_m, const unsigned char* c) {
    const double cx = px(x), cy = py(y), r = std::max(2.0, r_m * px_per_m);
    for (int yy = static_cast<int>(cy - r); yy <= static_cast<int>(cy + r); ++yy) {
      for (int xx = static_cast<int>(cx - r); xx <= static_cast<int>(cx + r); ++xx) {
        const double dx = xx + 0.5 - cx, dy = yy + 0.5 - cy;
        if (dx * dx + dy * dy <= r * r) put(xx, yy, c);
      }
    }
  }
};

// a distinct colour for robot i (golden-angle hues)
void robot_colour(int i, unsigned char out[3]) {
  const double h = std::fmod(i * 137.508, 360.0) / 60.0;
  const double x = 1.0 - std::fabs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0: r = 1; g = x; break;
    case 1: r = x; g = 1; break;
    case 2: g = 1; b = x; break;
    case 3: g = x; b = 1; break;
    case 4: r = x; b = 1; break;
    default: r = 1; b = x; break;
  }
  out[0] = static_cast<unsigned char>(40 + 180 * r);
  out[1] = static_cast<unsigned char>(40 + 150 * g);
  out[2] = static_cast<unsigned char>(40 + 180 * b);
}

}  // namespace

void render_trial_png(const std::string& path, const World& world, const TrialResult& result) {
  const GridGeometry& g = world.grid.geometry();
  const int scale = std::max(1, 1000 / std::max(g.width, g.height));
  Canvas cv{g.width * scale, g.height * scale, scale / g.resolution_m, g.height_m(), {}};
  cv.rgb.assign(static_cast<std::size_t>(cv.width) * cv.height * 3, 0);
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      const std::uint8_t state = result.combined_map[g.index(ix, iy)];
      const unsigned char* c = state == kWall       ? Palette::wall
                               : state == kFree     ? Palette::free
                               : state == kFrontier ? Palette::frontier
                                                    : Palette::unknown;
      for (int a = 0; a < scale; ++a) {
        for (int b = 0; b < scale; ++b) cv.put(ix * scale + b, (g.height - 1 - iy) * scale + a, c);
      }
    }
  }
  // trails: consecutive trace rows of each robot
  const Trace& t = result.trace;
  const int n = static_cast<int>(result.final_poses.size());
  std::vector<double> last_x(n, std::nan("")), last_y(n, std::nan(""));
  for (std::size_t k = 0; k < t.tick.size(); ++k) {
    const int i = t.robot[k];
    unsigned char c[3];
    robot_colour(i, c);
    if (!std::isnan(last_x[i])) cv.line(last_x[i], last_y[i], t.x[k], t.y[k], c);
    last_x[i] = t.x[k];
    last_y[i] = t.y[k];
  }
  const unsigned char black[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const Pose& p = result.final_poses[i];
    unsigned char c[3];
    robot_colour(i, c);
    if (!std::isnan(last_x[i])) cv.line(last_x[i], last_y[i], p.x, p.y, c);
    cv.disc(p.x, p.y, world.spec.robot_radius_m, c);
    const double r = world.spec.robot_radius_m * 1.6;
    cv.line(p.x, p.y, p.x + r * std::cos(p.theta), p.y + r * std::sin(p.theta), black);
  }
  write_png_rgb(path, cv.width, cv.height, cv.rgb);
}

}  // namespace swarmex
