// Seeded map generators. Every random draw comes from one RandomStream keyed
// by the map seed, with the generator phase as the tick and a draw number as
// the index, so a map is a pure function of (geometry, seed).
//
// square: a boundary wall.
// rooms:  a grid of rooms with jittered walls; a seeded spanning tree of
//         doorways plus a few extra doors for loops.
// caves:  thresholded value noise; tiny rocks dropped; then a robot-sized
//         disc is swept from the start square (erode, flood, join cut-off
//         regions by short tunnels along the rock saddles, dilate), so the
//         free space is one region with passages at least kMinPassageM wide.
#include "scenarios/generators/map_generators.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/big_vector.h"
#include "engine/random.h"

namespace swarmex {
namespace {

// lengths and areas below are in metres (kTunnelDepth is in noise-field
// units); cell counts come from the resolution, so a map looks the same at
// any resolution
constexpr double kWallThicknessM = 0.1;

// rooms: target room pitch, wall jitter, doorway width and corner clearance
constexpr double kRoomPitchM = 3.0;
constexpr double kRoomJitterM = 0.25;
constexpr double kDoorWidthM = 0.8;
constexpr double kDoorCornerClearanceM = 0.3;
constexpr double kExtraDoorProbability = 0.25;

// caves: start square kept clear, how far the clearing fades out, the target
// obstacle fraction before cleanup, the smallest rock kept and the narrowest
// passage kept (the diameter of a disc that must fit through)
constexpr double kStartLoM = 0.1;
constexpr double kStartHiM = 1.6;
constexpr double kStartBlendM = 1.0;
constexpr double kCaveObstacleFraction = 0.28;
constexpr double kMinRockAreaM2 = 0.05;
constexpr double kMinPassageM = 0.3;
// cut-off regions whose disc centres cover at least this area are joined by a
// tunnel; the tunnel search spends 1 a cell of free space and 1 to
// 1 + kTunnelRockCost a cell of rock (the most where the noise field lies
// kTunnelDepth or more above the threshold), up to the cost of kTunnelBudgetM
// of free space
constexpr double kMinPocketM2 = 0.1;
constexpr int kTunnelRockCost = 6;
constexpr double kTunnelDepth = 0.3;
constexpr double kTunnelBudgetM = 3.0;

// one noise octave: lattice spacing and amplitude
struct Octave {
  double spacing_m;
  double amplitude;
};
// a broad octave clumps the rocks, the middle one shapes them and the fine
// ones roughen their edges
constexpr std::array<Octave, 4> kCaveOctaves{{
    {3.0, 0.45},
    {1.1, 1.00},
    {0.55, 0.50},
    {0.27, 0.25},
}};

// tick numbers of the random draws, one per phase, so phases never share
// numbers; the index is a running draw number within the phase
enum Phase : std::uint64_t {
  rooms_wall_x = 1,
  rooms_wall_y = 2,
  rooms_tree_order = 3,
  rooms_extra_door = 4,
  rooms_door_place = 5,
  caves_lattice_offset = 10,
  caves_lattice = 11,  // + octave number
  field_obstacles = 30,
};

// field: obstacles a square metre of open ground, and their size range
constexpr double kFieldDensityPerM2 = 0.08;
constexpr double kFieldMinSizeM = 0.2;
constexpr double kFieldMaxSizeM = 1.2;
constexpr double kFieldStartClearM = 1.6;

RandomStream map_stream(std::uint64_t seed) { return RandomStream(seed, 0, Purpose::map_generator); }

// a length in metres as a whole number of cells, at least one
int cells_for(double metres, double resolution_m) {
  return std::max(1, static_cast<int>(std::lround(metres / resolution_m)));
}

// sets the cells of the half-open box [x0, x1) x [y0, y1), clipped to the grid
void fill_box(OccupancyGrid& grid, int x0, int y0, int x1, int y1, bool wall) {
  const GridGeometry& g = grid.geometry();
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, g.width);
  y1 = std::min(y1, g.height);
  for (int iy = y0; iy < y1; ++iy) {
    for (int ix = x0; ix < x1; ++ix) grid.set_wall(ix, iy, wall);
  }
}

// the outer wall, `t` cells thick, along all four edges
void draw_boundary(OccupancyGrid& grid, int t) {
  const GridGeometry& g = grid.geometry();
  fill_box(grid, 0, 0, g.width, t, true);
  fill_box(grid, 0, g.height - t, g.width, g.height, true);
  fill_box(grid, 0, 0, t, g.height, true);
  fill_box(grid, g.width - t, 0, g.width, g.height, true);
}

// ---------------------------------------------------------------------------
// rooms

// positions (in cells) where the walls along one axis start: the boundary at
// both ends, and interior walls near multiples of the room pitch, jittered
std::vector<int> room_wall_starts(int cells, double resolution_m, int t, const RandomStream& rng,
                                  std::uint64_t tick) {
  const double extent_m = cells * resolution_m;
  const int rooms = std::max(1, static_cast<int>(std::lround(extent_m / kRoomPitchM)));
  const double pitch_m = extent_m / rooms;
  const double jitter_m = std::min(kRoomJitterM, 0.1 * pitch_m);
  std::vector<int> starts{0};
  for (int k = 1; k < rooms; ++k) {
    const double centre_m = k * pitch_m + jitter_m * (2.0 * rng.uniform(tick, k) - 1.0);
    starts.push_back(static_cast<int>(std::lround(centre_m / resolution_m - 0.5 * t)));
  }
  starts.push_back(cells - t);
  return starts;
}

// the root of a's union-find set, halving the path on the way
int find_root(std::vector<int>& parent, int a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}

}  // namespace

OccupancyGrid generate_square(const GridGeometry& geometry) {
  OccupancyGrid grid(geometry);
  if (geometry.cell_count() == 0) return grid;
  draw_boundary(grid, cells_for(kWallThicknessM, geometry.resolution_m));
  return grid;
}

namespace {

// a rooms map before it is drawn: its wall lines and its doorways (cells)
struct RoomsPlan {
  int t = 1;                // wall thickness
  std::vector<int> vx, vy;  // vx[i] / vy[j]: the first cell of the wall left of column i / below row j
  struct Door {
    bool vertical;   // cut through a wall along y
    int wall;        // the wall's first cell across it
    int start, end;  // the opening along it, [start, end)
  };
  std::vector<Door> doors;
};

RoomsPlan plan_rooms(const GridGeometry& geometry, std::uint64_t seed) {
  RoomsPlan plan;
  const double res = geometry.resolution_m;
  const int t = plan.t = cells_for(kWallThicknessM, res);
  const RandomStream rng = map_stream(seed);

  // room (i, j) is free over [vx[i] + t, vx[i + 1])
  const std::vector<int>& vx = plan.vx = room_wall_starts(geometry.width, res, t, rng, rooms_wall_x);
  const std::vector<int>& vy = plan.vy = room_wall_starts(geometry.height, res, t, rng, rooms_wall_y);
  const int nx = static_cast<int>(vx.size()) - 1;
  const int ny = static_cast<int>(vy.size()) - 1;

  // the interior wall segments between neighbouring rooms, in a fixed order
  struct Edge {
    int a, b;       // room numbers, i + j * nx
    bool vertical;  // a wall along y, between (i, j) and (i + 1, j)
    int i, j;       // the room left of / below the wall
  };
  std::vector<Edge> edges;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (i + 1 < nx) edges.push_back({i + j * nx, i + 1 + j * nx, true, i, j});
      if (j + 1 < ny) edges.push_back({i + j * nx, i + (j + 1) * nx, false, i, j});
    }
  }

  // a random spanning tree of doorways (kruskal over seeded edge keys) makes
  // every room reachable; a quarter of the other walls get a door for loops
  std::vector<std::pair<std::uint64_t, int>> order;
  for (int e = 0; e < static_cast<int>(edges.size()); ++e) {
    order.emplace_back(rng.words(rooms_tree_order, e)[0], e);
  }
  std::sort(order.begin(), order.end());
  std::vector<int> parent(static_cast<std::size_t>(nx * ny));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<bool> door(edges.size(), false);
  for (const auto& [key, e] : order) {
    const int ra = find_root(parent, edges[e].a);
    const int rb = find_root(parent, edges[e].b);
    if (ra == rb) continue;
    parent[std::max(ra, rb)] = std::min(ra, rb);
    door[e] = true;
  }
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (!door[e] && rng.uniform(rooms_extra_door, e) < kExtraDoorProbability) door[e] = true;
  }

  // place each doorway in its wall, clear of the corners where possible
  const int dw = cells_for(kDoorWidthM, res);
  const int margin = cells_for(kDoorCornerClearanceM, res);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (!door[e]) continue;
    const Edge& d = edges[e];
    // the free span along the wall, between the walls that cross it
    const int lo = d.vertical ? vy[d.j] + t : vx[d.i] + t;
    const int hi = d.vertical ? vy[d.j + 1] : vx[d.i + 1];
    int start = lo + std::max(0, (hi - lo - dw) / 2);
    if (hi - lo >= dw + 2 * margin) {
      start = static_cast<int>(rng.integer(rooms_door_place, e, lo + margin, hi - margin - dw));
    }
    plan.doors.push_back({d.vertical, d.vertical ? vx[d.i + 1] : vy[d.j + 1], start, std::min(hi, start + dw)});
  }
  return plan;
}

}  // namespace

OccupancyGrid generate_rooms(const GridGeometry& geometry, std::uint64_t seed) {
  OccupancyGrid grid(geometry);
  if (geometry.cell_count() == 0) return grid;
  const RoomsPlan plan = plan_rooms(geometry, seed);
  const int t = plan.t;
  draw_boundary(grid, t);
  for (std::size_t i = 1; i + 1 < plan.vx.size(); ++i) fill_box(grid, plan.vx[i], 0, plan.vx[i] + t, geometry.height, true);
  for (std::size_t j = 1; j + 1 < plan.vy.size(); ++j) fill_box(grid, 0, plan.vy[j], geometry.width, plan.vy[j] + t, true);
  // cut each doorway through its wall
  for (const RoomsPlan::Door& d : plan.doors) {
    if (d.vertical) {
      fill_box(grid, d.wall, d.start, d.wall + t, d.end, false);
    } else {
      fill_box(grid, d.start, d.wall, d.end, d.wall + t, false);
    }
  }
  return grid;
}

namespace {

// the rooms map's doorways, in the order it cuts them
std::vector<Doorway> rooms_doorways(const GridGeometry& geometry, std::uint64_t seed) {
  std::vector<Doorway> out;
  if (geometry.cell_count() == 0) return out;
  const RoomsPlan plan = plan_rooms(geometry, seed);
  const double res = geometry.resolution_m;
  for (const RoomsPlan::Door& d : plan.doors) {
    const double across = (d.wall + 0.5 * plan.t) * res;  // the wall's centre line
    const double a = d.start * res;
    const double b = d.end * res;
    out.push_back(d.vertical ? Doorway{across, a, across, b} : Doorway{a, across, b, across});
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------
// caves

namespace {

// a smooth step from 0 at t <= 0 to 1 at t >= 1
double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// seeded value noise: a sum of octaves, each a lattice of uniform values in
// [-1, 1] blended with smooth interpolation; evaluated a row at a time so a
// cell costs two lookups and a blend per octave
class CaveField {
 public:
  CaveField(const GridGeometry& g, const RandomStream& rng) : g_(g) {
    for (std::size_t o = 0; o < kCaveOctaves.size(); ++o) {
      Lattice& l = lattice_[o];
      l.spacing_m = kCaveOctaves[o].spacing_m;
      l.amplitude = kCaveOctaves[o].amplitude;
      // offset each lattice by a random fraction so octaves do not line up
      l.offset_x = l.spacing_m * rng.uniform(caves_lattice_offset, o, 0);
      l.offset_y = l.spacing_m * rng.uniform(caves_lattice_offset, o, 1);
      l.nx = static_cast<int>(std::floor((g.width_m() + l.offset_x) / l.spacing_m)) + 2;
      l.ny = static_cast<int>(std::floor((g.height_m() + l.offset_y) / l.spacing_m)) + 2;
      // lattice values keyed by (column, row) alone, independent of map size;
      // one draw gives four neighbouring columns
      l.values.resize(static_cast<std::size_t>(l.nx) * l.ny);
      for (int j = 0; j < l.ny; ++j) {
        for (int i = 0; i < l.nx; i += 4) {
          const std::uint64_t key = (static_cast<std::uint64_t>(j) << 32) | static_cast<std::uint64_t>(i / 4);
          const auto words = rng.words(caves_lattice + o, key);
          for (int k = 0; k < 4 && i + k < l.nx; ++k) {
            l.values[static_cast<std::size_t>(j) * l.nx + i + k] =
                2.0 * RandomStream::to_unit(words[k]) - 1.0;
          }
        }
      }
      // per column: the lattice cell and the blend weight within it
      l.column.resize(static_cast<std::size_t>(g.width));
      l.weight.resize(static_cast<std::size_t>(g.width));
      for (int x = 0; x < g.width; ++x) {
        const double u = (g.center_x(x) + l.offset_x) / l.spacing_m;
        const double fu = std::floor(u);
        l.column[x] = static_cast<int>(fu);
        l.weight[x] = smoothstep(u - fu);
      }
      lowest_ -= l.amplitude;
    }
  }

  // the field at one cell, as row() computes it with clear_start
  [[nodiscard]] double at(int x, int y) const {
    double value = 0.0;
    for (const Lattice& l : lattice_) {
      const double v = (g_.center_y(y) + l.offset_y) / l.spacing_m;
      const int j = static_cast<int>(std::floor(v));
      const double fy = smoothstep(v - j);
      const double* r0 = &l.values[static_cast<std::size_t>(j) * l.nx];
      const double* r1 = r0 + l.nx;
      const int i = l.column[x];
      const double a = r0[i] + (r1[i] - r0[i]) * fy;
      const double b = r0[i + 1] + (r1[i + 1] - r0[i + 1]) * fy - a;
      value += l.amplitude * (a + b * l.weight[x]);
    }
    const double s = start_weight(x, y);
    return s > 0.0 ? value * (1.0 - s) + lowest_ * s : value;
  }

  // the field over row y, written to out[0 .. width); with clear_start the
  // start corner is pulled down to the field's lowest value so it stays clear.
  // `blend` is the caller's scratch, so rows can be made on several threads
  void row(int y, double* out, bool clear_start, std::vector<double>& blend) const {
    std::fill(out, out + g_.width, 0.0);
    for (const Lattice& l : lattice_) {
      // blend the two lattice rows around y once for the whole grid row
      const double v = (g_.center_y(y) + l.offset_y) / l.spacing_m;
      const int j = static_cast<int>(std::floor(v));
      const double fy = smoothstep(v - j);
      const double* r0 = &l.values[static_cast<std::size_t>(j) * l.nx];
      const double* r1 = r0 + l.nx;
      blend.resize(static_cast<std::size_t>(l.nx));
      for (int i = 0; i < l.nx; ++i) blend[i] = r0[i] + (r1[i] - r0[i]) * fy;
      // then along the row, one lattice cell's run of columns at a time
      for (int x = 0; x < g_.width;) {
        const int i = l.column[x];
        const double a = blend[i];
        const double b = blend[i + 1] - a;
        for (; x < g_.width && l.column[x] == i; ++x) out[x] += l.amplitude * (a + b * l.weight[x]);
      }
    }
    // fade towards the lowest value near the start square
    if (!clear_start || g_.center_y(y) >= kStartHiM + kStartBlendM) return;
    const int x_end = std::min(g_.width, g_.cell_x(kStartHiM + kStartBlendM) + 1);
    for (int x = 0; x < x_end; ++x) {
      const double s = start_weight(x, y);
      if (s > 0.0) out[x] = out[x] * (1.0 - s) + lowest_ * s;
    }
  }

 private:
  // how strongly the start clearing holds at a cell: 1 on the start square,
  // fading smoothly to 0 at kStartBlendM from it
  [[nodiscard]] double start_weight(int x, int y) const {
    const double cx = g_.center_x(x);
    const double cy = g_.center_y(y);
    const double dx = std::max({kStartLoM - cx, 0.0, cx - kStartHiM});
    const double dy = std::max({kStartLoM - cy, 0.0, cy - kStartHiM});
    return 1.0 - smoothstep(std::sqrt(dx * dx + dy * dy) / kStartBlendM);
  }

  struct Lattice {
    double spacing_m = 0, amplitude = 0, offset_x = 0, offset_y = 0;
    int nx = 0, ny = 0;
    std::vector<double> values;  // (ny x nx), row-major
    std::vector<int> column;     // lattice column left of each grid column
    std::vector<double> weight;  // smoothed blend weight of each grid column
  };
  const GridGeometry& g_;
  std::array<Lattice, kCaveOctaves.size()> lattice_;
  double lowest_ = 0.0;
};

// f(y) for y in [y0, y1), rows in parallel blocks (f must touch only row y's
// own output)
template <class F>
void for_rows(int y0, int y1, F&& f) {
  if (y1 <= y0) return;
  tbb::parallel_for(tbb::blocked_range<int>(y0, y1, 64), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y) f(y);
  });
}

// turns obstacle components smaller than min_cells back into free space
void remove_specks(std::vector<std::uint8_t>& v, const GridGeometry& g, std::int64_t min_cells) {
  std::vector<std::int32_t> speck;
  for (std::int32_t c = 0; c < static_cast<std::int32_t>(v.size()); ++c) {
    if (v[c] != 1) continue;
    speck.clear();
    // mark the component 2 and remember its first min_cells cells
    const std::int64_t n = flood_fill(v, g, c, 1, 2, [&](std::int32_t cell) {
      if (static_cast<std::int64_t>(speck.size()) < min_cells) speck.push_back(cell);
    });
    if (n < min_cells) {
      for (const std::int32_t cell : speck) v[cell] = 0;
    }
  }
  for (std::uint8_t& c : v) c = c == 2 ? 1 : c;
}

// per row, the distance along the row from each cell to the nearest cell for
// which hit(value) holds (0 on such a cell), capped at kDistanceCap; the
// grid's left and right edges count as hits when edge_hits
constexpr int kDistanceCap = 127;
template <class Hit>
void row_distances(const std::uint8_t* src, std::uint8_t* dst, int w, bool edge_hits, Hit hit) {
  int run = edge_hits ? 0 : kDistanceCap;
  for (int x = 0; x < w; ++x) {
    run = hit(src[x]) ? 0 : std::min(run + 1, kDistanceCap);
    dst[x] = static_cast<std::uint8_t>(run);
  }
  run = edge_hits ? 0 : kDistanceCap;
  for (int x = w - 1; x >= 0; --x) {
    run = hit(src[x]) ? 0 : std::min(run + 1, kDistanceCap);
    dst[x] = static_cast<std::uint8_t>(std::min<int>(dst[x], run));
  }
}

// out[x] = 1 where dist[x] > limit on every row listed, else 0. Distances
// are at most 127, so eight cells go through one 64-bit word: byte
// d + (127 - limit) has its top bit set exactly when d > limit, and no byte
// carries into the next.
void all_rows_beyond(const std::vector<const std::uint8_t*>& rows,
                     const std::vector<std::uint8_t>& limits, int w, std::uint8_t* out) {
  constexpr std::uint64_t ones = 0x0101010101010101ULL;
  constexpr std::uint64_t tops = 0x8080808080808080ULL;
  int x = 0;
  for (; x + 8 <= w; x += 8) {
    std::uint64_t acc = tops;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      std::uint64_t d;
      std::memcpy(&d, rows[r] + x, sizeof d);
      acc &= d + (kDistanceCap - limits[r]) * ones;
    }
    const std::uint64_t bits = acc >> 7;
    std::memcpy(out + x, &bits, sizeof bits);
  }
  // the last few cells one at a time
  for (; x < w; ++x) {
    bool beyond = true;
    for (std::size_t r = 0; r < rows.size(); ++r) beyond = beyond && rows[r][x] > limits[r];
    out[x] = beyond ? 1 : 0;
  }
}

// cell values while the disc sweeps the cave: free and rock as in the grid,
// and the states of a disc centre (always a free cell)
enum Sweep : std::uint8_t {
  free_cell = 0,
  rock = 1,
  unvisited = 2,  // a disc centre not yet looked at
  reached = 3,    // a centre joined to the start
  current = 4,    // a centre in the component being joined now
  deferred = 5,   // a centre that could not be joined on this pass
};

// joins every sizeable component of disc centres to the reached ones by the
// cheapest path (a free cell costs 1, a rock cell rock_cost(cell) >= 1, up to
// budget), whose cells become reached centres, so the later dilation carves a
// tunnel one disc wide through the narrow gap (or thin rock) that cut it off.
// Dial's bucket queue keeps each search linear in the cells it touches;
// scratch (all zero on entry and exit) holds the settled parent directions.
template <class RockCost>
void join_centre_components(std::vector<std::uint8_t>& v, std::vector<std::uint8_t>& scratch,
                            const GridGeometry& g, int margin, std::int64_t min_component,
                            RockCost&& rock_cost, int budget) {
  const int w = g.width;
  const std::int32_t step[4] = {1, -1, w, -w};
  // scratch: 0 unsettled, 1 + k came from step k, 5 a source
  constexpr std::uint8_t source = 5;
  auto usable = [&](std::int32_t c) {
    const int x = c % w;
    const int y = c / w;
    return x >= margin && y >= margin && x < w - margin && y < g.height - margin;
  };
  std::vector<std::vector<std::pair<std::int32_t, std::uint8_t>>> buckets(
      static_cast<std::size_t>(budget) + 1);
  std::vector<std::int32_t> settled;

  // cheapest path from the current component to a reached centre; returns
  // whether one was found within the budget
  auto join = [&](const std::vector<std::int32_t>& sources) {
    for (const std::int32_t c : sources) buckets[0].emplace_back(c, source);
    bool found = false;
    for (int cost = 0; cost <= budget && !found; ++cost) {
      for (std::size_t k = 0; k < buckets[cost].size() && !found; ++k) {
        const auto [c, from] = buckets[cost][k];
        if (scratch[c] != 0) continue;
        scratch[c] = from;
        settled.push_back(c);
        if (v[c] == reached) {
          // walk back to the component, making the path reached centres
          std::int32_t p = c;
          while (scratch[p] != source) {
            p -= step[scratch[p] - 1];
            if (v[p] != current) v[p] = reached;
          }
          found = true;
          break;
        }
        for (int d = 0; d < 4; ++d) {
          const std::int32_t n = c + step[d];
          if (!usable(n) || scratch[n] != 0 || v[n] == current) continue;
          const int next = cost + (v[n] == rock ? rock_cost(n) : 1);
          if (next <= budget) buckets[next].emplace_back(n, static_cast<std::uint8_t>(1 + d));
        }
      }
    }
    for (auto& b : buckets) b.clear();
    for (const std::int32_t c : settled) scratch[c] = 0;
    settled.clear();
    return found;
  };

  // a component may only reach the start through one joined after it, so
  // retry the deferred ones while a pass still joins something
  std::vector<std::int32_t> sources;
  for (bool progress = true; progress;) {
    progress = false;
    bool any_deferred = false;
    for (std::int32_t c = 0; c < static_cast<std::int32_t>(v.size()); ++c) {
      if (v[c] != unvisited) continue;
      // the component's cells beside a non-centre cell start the search
      sources.clear();
      const std::int64_t size = flood_fill(v, g, c, unvisited, current, [&](std::int32_t cell) {
        for (const std::int32_t s : step) {
          if (v[cell + s] <= rock) {
            sources.push_back(cell);
            break;
          }
        }
      });
      const bool joined = size >= min_component && join(sources);
      flood_fill(v, g, c, current, joined ? reached : deferred, [](std::int32_t) {});
      progress = progress || joined;
      any_deferred = any_deferred || !joined;
    }
    if (!progress || !any_deferred) break;
    for (std::uint8_t& c : v) {
      if (c == deferred) c = unvisited;
    }
  }
}

// keeps the free space that a disc of the given radius can sweep while
// rolling from `seed` (a morphological opening restricted to what the disc
// can reach), after tunnelling through the narrow gaps that would cut off
// sizeable regions: every free cell ends up on a path at least one disc wide
// from the start, and cracks and small pockets too narrow for it become rock.
// The disc is the cells with dx^2 + dy^2 <= r^2; erosion and dilation both
// work on per-row distances, so a cell costs one compare per disc row, and
// the sweep states live in the grid's own cells to save memory.
template <class RockCost>
void keep_disc_reachable(OccupancyGrid& grid, std::int32_t seed, double radius_cells,
                         int boundary_cells, RockCost&& rock_cost) {
  const GridGeometry& g = grid.geometry();
  const double res = g.resolution_m;
  const int w = g.width;
  const int h = g.height;
  const int rmax = static_cast<int>(std::floor(radius_cells));
  // half-width of the disc on each row offset
  std::vector<std::uint8_t> half(static_cast<std::size_t>(rmax) + 1);
  for (int dy = 0; dy <= rmax; ++dy) {
    half[dy] = static_cast<std::uint8_t>(
        std::floor(std::sqrt(radius_cells * radius_cells - dy * dy) + 1e-9));
  }
  std::vector<std::uint8_t>& v = grid.cells();
  std::vector<std::uint8_t> dist = big_vector<std::uint8_t>(v.size(), 0);
  auto row_of = [w](std::vector<std::uint8_t>& a, int y) { return &a[static_cast<std::size_t>(y) * w]; };
  // the rows of `dist` the disc centred on row y spans, with their limits
  auto disc_rows = [&](int y, std::vector<const std::uint8_t*>& rows, std::vector<std::uint8_t>& limits) {
    rows.clear();
    limits.clear();
    for (int dy = std::max(-rmax, -y); dy <= rmax && y + dy < h; ++dy) {
      rows.push_back(row_of(dist, y + dy));
      limits.push_back(half[std::abs(dy)]);
    }
  };

  // erosion: a cell can hold the disc when on every disc row the nearest wall
  // lies beyond the disc's half-width there (rows off the grid are wall)
  // (rows are independent: each pass runs them in parallel, the disc rows
  // it reads written by the pass before)
  for_rows(0, h, [&](int y) {
    row_distances(row_of(v, y), row_of(dist, y), w, true, [](std::uint8_t c) { return c != 0; });
  });
  for_rows(rmax, h - rmax, [&](int y) {
    std::vector<const std::uint8_t*> rows;
    std::vector<std::uint8_t> limits;
    disc_rows(y, rows, limits);
    std::vector<std::uint8_t> hit(static_cast<std::size_t>(w));
    all_rows_beyond(rows, limits, w, hit.data());
    std::uint8_t* out = row_of(v, y);
    for (int x = 0; x < w; ++x) {
      if (hit[x] != 0) out[x] = unvisited;
    }
  });

  // the disc centres reachable from the seed, then every sizeable region
  // joined to them (tunnels stay a disc clear of the boundary wall)
  flood_fill(v, g, seed, unvisited, reached, [](std::int32_t) {});
  std::fill(dist.begin(), dist.end(), 0);
  join_centre_components(v, dist, g, boundary_cells + rmax + 1,
                         static_cast<std::int64_t>(std::ceil(kMinPocketM2 / (res * res))),
                         rock_cost, cells_for(kTunnelBudgetM, res));

  // dilation: a cell is rock unless some reached centre's disc covers it,
  // that is unless on some disc row a reached centre lies within the limit
  for_rows(0, h, [&](int y) {
    row_distances(row_of(v, y), row_of(dist, y), w, false, [](std::uint8_t c) { return c == reached; });
  });
  for_rows(0, h, [&](int y) {
    std::vector<const std::uint8_t*> rows;
    std::vector<std::uint8_t> limits;
    disc_rows(y, rows, limits);
    all_rows_beyond(rows, limits, w, row_of(v, y));
  });
}

}  // namespace

OccupancyGrid generate_caves(const GridGeometry& geometry, std::uint64_t seed) {
  OccupancyGrid grid(geometry);
  if (geometry.cell_count() == 0) return grid;
  const GridGeometry& g = geometry;
  const double res = g.resolution_m;
  const int t = cells_for(kWallThicknessM, res);
  const RandomStream rng = map_stream(seed);
  CaveField field(g, rng);
  std::vector<double> row(static_cast<std::size_t>(g.width)), blend;

  // pick the threshold as a quantile of the natural field (without the start
  // clearing, which would skew it on small maps) over the interior, sampled
  // on a sparse sub-lattice of about a million cells on big maps
  const int stride = std::max<int>(1, static_cast<int>(std::ceil(std::sqrt(g.cell_count() / 1.0e6))));
  std::vector<double> samples;
  for (int y = t; y < g.height - t; y += stride) {
    field.row(y, row.data(), false, blend);
    for (int x = t; x < g.width - t; x += stride) samples.push_back(row[x]);
  }
  double threshold = 0.0;
  if (!samples.empty()) {
    const auto k = static_cast<std::size_t>((1.0 - kCaveObstacleFraction) * (samples.size() - 1));
    std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(k), samples.end());
    threshold = samples[k];
  }
  samples = {};

  // rock wherever the field rises above the threshold
  for_rows(0, g.height, [&](int y) {
    thread_local std::vector<double> values, scratch;
    values.resize(static_cast<std::size_t>(g.width));
    field.row(y, values.data(), true, scratch);
    std::uint8_t* out = &grid.cells()[static_cast<std::size_t>(y) * g.width];
    for (int x = 0; x < g.width; ++x) out[x] = values[x] > threshold ? 1 : 0;
  });
  draw_boundary(grid, t);

  // the start square, clipped to the interior, and a seed cell at its centre
  const int s0 = std::max(t, g.cell_x(kStartLoM));
  const int s1x = std::min(g.width - t, g.cell_x(kStartHiM));
  const int s1y = std::min(g.height - t, g.cell_y(kStartHiM));
  if (s1x <= s0 || s1y <= s0) return grid;  // too small for a cave
  fill_box(grid, s0, s0, s1x, s1y, false);
  const std::int32_t start = g.index((s0 + s1x) / 2, (s0 + s1y) / 2);

  // cleanup: drop tiny rocks, then keep only the free space a robot-sized
  // disc can reach from the start through passages at least kMinPassageM wide
  const auto min_rock = static_cast<std::int64_t>(std::ceil(kMinRockAreaM2 / (res * res)));
  remove_specks(grid.cells(), g, min_rock);
  // tunnels follow the saddles between rocks: rock costs more the further
  // the field there rises above the threshold
  auto rock_cost = [&](std::int32_t cell) {
    const double depth = (field.at(cell % g.width, cell / g.width) - threshold) / kTunnelDepth;
    return 1 + static_cast<int>(std::lround(kTunnelRockCost * std::clamp(depth, 0.0, 1.0)));
  };
  keep_disc_reachable(grid, start, std::min(120.0, 0.5 * kMinPassageM / res), t, rock_cost);
  // the disc rounds the corners of the start square; give them back
  fill_box(grid, s0, s0, s1x, s1y, false);
  // the sweep can strand single rock cells where the edges of two discs meet
  remove_specks(grid.cells(), g, min_rock);
  // the free space is now one 4-connected region holding the start: the
  // reached centres are 4-connected, each disc is connected and holds its
  // centre, the start square holds the seed, and a removed speck was wholly
  // surrounded by free cells; no disc reaches into the boundary wall
  return grid;
}

OccupancyGrid generate_field(const GridGeometry& geometry, std::uint64_t seed) {
  OccupancyGrid grid(geometry);
  if (geometry.cell_count() == 0) return grid;
  const double res = geometry.resolution_m;
  draw_boundary(grid, cells_for(kWallThicknessM, res));
  const RandomStream rng = map_stream(seed);
  const double w = geometry.width_m(), h = geometry.height_m();
  const auto count = static_cast<std::uint64_t>(std::llround(kFieldDensityPerM2 * w * h));
  for (std::uint64_t k = 0; k < count; ++k) {
    const auto u = rng.words(field_obstacles, k);
    const double cx = RandomStream::to_unit(u[0]) * w;
    const double cy = RandomStream::to_unit(u[1]) * h;
    const double size = kFieldMinSizeM + RandomStream::to_unit(u[2]) * (kFieldMaxSizeM - kFieldMinSizeM);
    const bool round = (u[3] & 1) != 0;
    // the start corner stays open
    if (cx - size < kFieldStartClearM && cy - size < kFieldStartClearM) continue;
    const int x0 = geometry.cell_x(cx - size / 2), x1 = geometry.cell_x(cx + size / 2);
    const int y0 = geometry.cell_y(cy - size / 2), y1 = geometry.cell_y(cy + size / 2);
    for (int iy = std::max(0, y0); iy <= std::min(geometry.height - 1, y1); ++iy) {
      for (int ix = std::max(0, x0); ix <= std::min(geometry.width - 1, x1); ++ix) {
        const double dx = geometry.center_x(ix) - cx, dy = geometry.center_y(iy) - cy;
        if (!round || dx * dx + dy * dy <= size * size / 4) grid.set_wall(ix, iy, true);
      }
    }
  }
  return grid;
}

const std::vector<std::string>& builtin_map_names() {
  static const std::vector<std::string> names{"square", "rooms", "caves", "field"};
  return names;
}

const std::vector<std::string>& seed_map_names() {
  static const std::vector<std::string> names{"square", "rooms", "caves"};
  return names;
}

bool is_builtin_map(const std::string& name) {
  const auto& names = builtin_map_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

OccupancyGrid generate_map(const std::string& name, const GridGeometry& geometry,
                           std::uint64_t seed) {
  if (name == "square") return generate_square(geometry);
  if (name == "rooms") return generate_rooms(geometry, seed);
  if (name == "caves") return generate_caves(geometry, seed);
  if (name == "field") return generate_field(geometry, seed);
  throw std::invalid_argument("unknown map '" + name + "'");
}

std::vector<Doorway> map_doorways(const std::string& name, const GridGeometry& geometry,
                                  std::uint64_t seed) {
  if (name == "rooms") return rooms_doorways(geometry, seed);
  return {};
}

}  // namespace swarmex
