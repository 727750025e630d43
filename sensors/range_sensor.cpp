#include "sensors/range_sensor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "engine/raycast.h"

namespace swarmex::sensors {
namespace {
// The robot bodies of the scan in progress, one a thread: the nearest hit
// on each beam, and each body within reach's offset, bearing and angular
// reach (arrays, so that body_bearings vectorises)
struct BodyScratch {
  std::vector<double> nearest;  // (beams)
  std::vector<double> rx, ry, bearing, reach;  // (bodies within reach)
};
thread_local BodyScratch t_bodies;

// The map's rows of the tiles a scan's beams can enter (SensorView), asked
// for once a scan: tiles [tx0, tx0 + nx) x [ty0, ty0 + ny), row-major
struct MapRows {
  int tx0 = 0, ty0 = 0, nx = 0, ny = 0;
  std::vector<const std::uint64_t*> rows;
  // (a box of more tiles is asked a tile at a time, as the walk enters them)
  static constexpr int kMostTiles = 1024;
  // asks the view for the tiles a scan from `origin` can enter, and starts
  // fetching their rows
  void ask(const SensorView& view, const GridGeometry& g, GridRay::Origin origin, double range_m) {
    nx = ny = 0;
    if (view.rows == nullptr) return;
    const int reach = static_cast<int>(range_m / g.resolution_m) + 2;
    const int ox = static_cast<int>(origin.x >> GridRay::kPosBits), oy = static_cast<int>(origin.y >> GridRay::kPosBits);
    const int x0 = std::max(0, ox - reach) >> SensorView::kShift, x1 = std::min(g.width - 1, ox + reach) >> SensorView::kShift;
    const int y0 = std::max(0, oy - reach) >> SensorView::kShift, y1 = std::min(g.height - 1, oy + reach) >> SensorView::kShift;
    // (an origin off the grid: no box; the walk stops at its first cell)
    if (x0 > x1 || y0 > y1 || (x1 - x0 + 1) * (y1 - y0 + 1) > kMostTiles) return;
    tx0 = x0;
    ty0 = y0;
    nx = x1 - x0 + 1;
    ny = y1 - y0 + 1;
    rows.resize(static_cast<std::size_t>(nx * ny));
    for (int ty = y0, at = 0; ty <= y1; ++ty) {
      for (int tx = x0; tx <= x1; ++tx, ++at) {
        const std::uint64_t* r = view.rows(view.of, tx, ty);
        rows[at] = r;
        if (r != nullptr) {
          // (the 32 rows may start inside a line: five lines)
          for (int row = 0; row < (1 << SensorView::kShift); row += 8) __builtin_prefetch(r + row);
          __builtin_prefetch(r + (1 << SensorView::kShift) - 1);
        }
      }
    }
  }
  [[nodiscard]] const std::uint64_t* of(const SensorView& view, int tx, int ty) const {
    const unsigned i = static_cast<unsigned>(tx - tx0), j = static_cast<unsigned>(ty - ty0);
    return i < static_cast<unsigned>(nx) && j < static_cast<unsigned>(ny) ? rows[j * nx + i] : view.rows(view.of, tx, ty);
  }
};
thread_local MapRows t_map_rows;

// For n bodies of radius r at offsets (rx, ry): each one's bearing, to
// within 0.0038 rad (a rational approximation of atan2), and its angular
// reach asin(r / d) bounded from above (asin(q) <= q + q^3 on [0, 1]) with
// a margin of 0.005 rad over the bearing's error; a negative reach for a
// body the origin lies in (no beam meets it). Branch-free, so that the loop
// vectorises (built for AVX2 and for the baseline). Only used to pick
// candidate beams, never for a reading.
__attribute__((target_clones("avx2", "default"))) void body_bearings(const double* rx, const double* ry, int n,
                                                                    double r, double* bearing, double* reach) {
  constexpr double pi = std::numbers::pi;
  for (int j = 0; j < n; ++j) {
    const double x = rx[j], y = ry[j];
    const double d2 = x * x + y * y;
    const double ax = std::fabs(x), ay = std::fabs(y);
    const double lo = std::min(ax, ay), hi = std::max(ax, ay);
    const double t = lo / (hi > 0.0 ? hi : 1.0);
    double a = t * (pi / 4 + 0.273 * (1 - t));
    a = ay > ax ? pi / 2 - a : a;
    a = x < 0 ? pi - a : a;
    bearing[j] = y < 0 ? -a : a;
    const double q = std::min(1.0, r / std::sqrt(d2));
    reach[j] = d2 <= r * r ? -1.0 : q + q * q * q + 0.005;
  }
}
}  // namespace

double ray_circle(double ox, double oy, double dx, double dy, double cx, double cy, double r) {
  return ray_circle_at(cx - ox, cy - oy, dx, dy, r);
}

double ray_circle_at(double rx, double ry, double dx, double dy, double r) {
  const double c = rx * rx + ry * ry - r * r;
  if (c <= 0.0) return std::numeric_limits<double>::infinity();  // origin inside: ignore
  const double b = rx * dx + ry * dy;
  if (b <= 0.0) return std::numeric_limits<double>::infinity();  // circle behind
  const double disc = b * b - c;
  if (disc < 0.0) return std::numeric_limits<double>::infinity();
  return b - std::sqrt(disc);
}

namespace {

// A ray passes a cell of at least this clearance by a leap over the square
// it clears, and smaller ones a step at a time (a leap costs a few steps).
constexpr int kLeapFrom = 4;

// Walks `ray` over the ground truth to the first wall or the edge (true,
// the ray in that cell) or to its end (false), writing at w the cells it
// leaves that the map (`view`) does not hold FREE, and in tiles the map
// holds complete passing over the squares the clearance says are free. (A
// function of its own, with the ray in a local: inside scan() the walk's
// state did not fit the registers, and the spills doubled the cost a cell.)
[[gnu::noinline]] bool walk_to_wall(const GridGeometry& g, const std::uint8_t* clear, const SensorView& view,
                                    const MapRows& map_rows, GridRay& ray_io, ScanCell*& w_io) {
  constexpr int kLast = (1 << SensorView::kShift) - 1;
  GridRay ray = ray_io;
  ScanCell* w = w_io;
  // (copies: for all the compiler knows, the cells written might alias g)
  const unsigned width = static_cast<unsigned>(g.width), height = static_cast<unsigned>(g.height);
  const auto in_grid = [&](int ix, int iy) {
    return static_cast<unsigned>(ix) < width && static_cast<unsigned>(iy) < height;
  };
  const auto clearance = [&](int ix, int iy) {
    return in_grid(ix, iy) ? clear[static_cast<std::size_t>(iy) * width + static_cast<unsigned>(ix)] : 0;
  };
  const auto finish = [&](bool wall) {
    ray_io = ray;
    w_io = w;
    return wall;
  };
  if (view.rows == nullptr && !view.every) {  // every cell listed, no tile to ask about
    for (;;) {
      const int ix = ray.ix(), iy = ray.iy();
      if (clearance(ix, iy) == 0) return finish(true);
      if (!ray.step()) return finish(false);
      *w++ = ScanCell{static_cast<std::uint16_t>(ix), static_cast<std::uint16_t>(iy)};
    }
  }
  if (view.every) {  // no cell listed: leap over every clear square
    for (;;) {
      const int c = clearance(ray.ix(), ray.iy());
      if (c == 0) return finish(true);
      if (!(c >= kLeapFrom ? ray.leap(c - 1, c - 1) : ray.step())) return finish(false);
    }
  }
  // the cell written, and kept unless the map holds it FREE
  const auto list = [&](const std::uint64_t* rows, int ix, int iy) {
    *w = ScanCell{static_cast<std::uint16_t>(ix), static_cast<std::uint16_t>(iy)};
    w += ((rows[iy & kLast] >> (2 * (ix & kLast))) & 3u) != kFree;
  };
  // a tile at a time: its cells on the ray's way, or leaps across it
  for (;;) {
    if (clearance(ray.ix(), ray.iy()) == 0) return finish(true);  // (and never ask about a tile off the grid)
    const int tx = ray.ix() >> SensorView::kShift, ty = ray.iy() >> SensorView::kShift;
    if (const std::uint64_t* rows = map_rows.of(view, tx, ty); rows != nullptr) {
      // every cell the map does not hold FREE, listed: the ray confined to
      // the tile, so that its own test of the end tells where it leaves the
      // tile, no test a cell
      ray.confine(ray.to_block_edge_x(kLast), ray.to_block_edge_y(kLast));
      for (;;) {
        const int ix = ray.ix(), iy = ray.iy();
        if (clearance(ix, iy) == 0) {
          ray.release();
          return finish(true);
        }
        if (!ray.step()) break;
        list(rows, ix, iy);
      }
      // the tile's last cell on the way (its clearance seen): on, or the end
      ray.release();
      const int ix = ray.ix(), iy = ray.iy();
      if (!ray.step()) return finish(false);
      // (the cell left, so never the end)
      list(rows, ix, iy);
      continue;
    }
    // no cell listed: leap over the clear squares, cut at the tile's far edges
    do {
      const int ix = ray.ix(), iy = ray.iy();
      const int c = clearance(ix, iy);
      if (c == 0) return finish(true);
      const bool go = c >= kLeapFrom
                          ? ray.leap(std::min(c - 1, ray.to_block_edge_x(kLast)), std::min(c - 1, ray.to_block_edge_y(kLast)))
                          : ray.step();
      if (!go) return finish(false);
    } while ((ray.ix() >> SensorView::kShift) == tx && (ray.iy() >> SensorView::kShift) == ty);
  }
}

}  // namespace

void scan(const RangeSensorModel& model, const OccupancyGrid& grid, const RobotBodies& bodies,
          int self, const Pose& pose, const RandomStream& noise, const RandomStream& dropout,
          std::uint64_t tick, Scan& out, std::vector<int>& neighbours, const SensorView& asked) {
  const BeamFan& fan = model.fan;
  const double max_range = fan.range_m;
  // a noisy scan lists every cell: a beam's end can turn a FREE cell WALL
  // that a later beam of the same scan frees again (SensorView)
  const SensorView view = model.exact() || asked.every ? asked : SensorView{};
  const GridGeometry& g = grid.geometry();
  if (grid.clearance().size() != grid.cells().size()) {
    throw std::logic_error("sensors::scan: the grid's clearance is not made (OccupancyGrid::refresh_clearance)");
  }
  const std::uint8_t* clear = grid.clearance().data();
  out.reset(fan.size());
  out.origin = GridRay::origin(g, pose.x, pose.y);
  out.unlisted = view.every;
  // a beam of length L enters at most (|dx| + |dy|) L / res + 3 cells
  const std::size_t most_cells = static_cast<std::size_t>(2.0 * max_range / g.resolution_m) + 4;
  // the map's rows of the tiles within range, asked for and fetched while
  // the bodies are tried: a robot's map is not in the caches between its
  // scans
  MapRows& map_rows = t_map_rows;
  map_rows.ask(view, g, out.origin, max_range);
  // robots whose body can meet a beam
  neighbours.clear();
  if (bodies.index != nullptr) {
    bodies.index->within(pose.x, pose.y, body_reach_m(model, bodies), self, neighbours);
  }
  const double ch = std::cos(pose.theta);
  const double sh = std::sin(pose.theta);
  const int beams = fan.size();
  // the nearest robot body on each beam; a body is tried only on the beams
  // that pass within its angular reach asin(r / d) (bounded from above, with
  // a margin), which gives the same minimum as trying every beam
  BodyScratch& b = t_bodies;
  b.nearest.assign(static_cast<std::size_t>(beams), std::numeric_limits<double>::infinity());
  const double inv_step = 1.0 / fan.step_rad;
  const double last_rad = fan.first_rad + (beams - 1) * fan.step_rad;
  const int near = static_cast<int>(neighbours.size());
  for (std::vector<double>* v : {&b.rx, &b.ry, &b.bearing, &b.reach}) v->resize(neighbours.size());
  for (int n = 0; n < near; ++n) {
    b.rx[n] = bodies.x[neighbours[n]] - pose.x;
    b.ry[n] = bodies.y[neighbours[n]] - pose.y;
  }
  body_bearings(b.rx.data(), b.ry.data(), near, bodies.radius_m, b.bearing.data(), b.reach.data());
  for (int n = 0; n < near; ++n) {
    const double reach = b.reach[n];
    if (reach < 0.0) continue;  // inside: no beam meets it
    const double bearing = b.bearing[n] - pose.theta;
    for (double wrap : {-2 * std::numbers::pi, 0.0, 2 * std::numbers::pi}) {
      // most wraps miss the fan altogether (the margin covers the rounding)
      if (bearing + wrap + reach < fan.first_rad - 0.01 || bearing + wrap - reach > last_rad + 0.01) continue;
      const double lo = std::ceil((bearing + wrap - reach - fan.first_rad) * inv_step);
      const double hi = std::floor((bearing + wrap + reach - fan.first_rad) * inv_step);
      for (int k = std::max(0, static_cast<int>(std::max(lo, -1.0)));
           k <= std::min(beams - 1, static_cast<int>(std::min(hi, static_cast<double>(beams)))); ++k) {
        double dx, dy;
        fan.direction(ch, sh, k, dx, dy);
        b.nearest[k] = std::min(b.nearest[k], ray_circle_at(b.rx[n], b.ry[n], dx, dy, bodies.radius_m));
      }
    }
  }
  for (int k = 0; k < beams; ++k) {
    double dx, dy;
    fan.direction(ch, sh, k, dx, dy);
    const double t_robot = b.nearest[k];
    const double limit = std::min(max_range, t_robot);
    const GridRay::Dir dir = GridRay::dir(dx, dy);
    // walk the ground truth to the first wall (or the edge), listing the
    // cells before it that the view does not leave out (onto the scan, made
    // room for the beam's largest cell count first: no capacity checks in
    // the walk), and in complete tiles passing over the squares the
    // clearance says are free
    const std::size_t first = out.cells.size();
    out.cells.resize(first + most_cells);
    ScanCell* const start = out.cells.data() + first;
    ScanCell* w = start;
    GridRay ray(g, out.origin, dir, limit);
    double d = limit;
    const bool wall_hit = walk_to_wall(g, clear, view, map_rows, ray, w);
    if (wall_hit) d = std::min(ray.t(), limit);  // (t() may round an ulp past the end)
    out.cells.resize(first + static_cast<std::size_t>(w - start));
    BeamEnd end{ray.ix(), ray.iy()};
    std::uint8_t kind = wall_hit ? kHitWall : (t_robot <= max_range ? kHitRobot : kHitNone);
    // noise perturbs returns; a beam that met nothing stays a no-return
    if (!model.exact() && kind != kHitNone) {
      d = std::clamp(d + model.noise_sigma_m * noise.normal(tick, k), 0.0, max_range);
      if (d >= max_range) kind = kHitNone;
      // (noisy readings may pass walls: every cell up to d, or to the edge)
      out.cells.resize(first);
      GridRay to_d(g, out.origin, dir, d);
      for (;;) {
        const int ix = to_d.ix(), iy = to_d.iy();
        if (!g.inside(ix, iy) || !to_d.step()) break;
        if (!view.every) out.cells.push_back(ScanCell{static_cast<std::uint16_t>(ix), static_cast<std::uint16_t>(iy)});
      }
      end = {to_d.ix(), to_d.iy()};
    }
    if (model.dropout > 0.0 && dropout.uniform(tick, k) < model.dropout) {
      kind = kHitDropped;
      out.cells.resize(first);
    }
    out.listed[k] = static_cast<std::int32_t>(out.cells.size());
    out.range_m[k] = d;
    out.hit[k] = kind;
    out.dir[k] = dir;
    out.end[k] = end;
  }
}

}  // namespace swarmex::sensors
