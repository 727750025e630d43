#include "engine/trial.h"

#include <xxhash.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <unordered_map>
#include <unordered_set>

#include "agents/controllers.h"
#include "agents/local_map.h"
#include "comms/sharing.h"
#include "engine/big_vector.h"
#include "engine/coverage.h"
#include "engine/parallel.h"
#include "engine/physics.h"
#include "engine/random.h"
#include "engine/settle.h"
#include "engine/spatial_index.h"
#include "sensors/range_sensor.h"

namespace swarmex {

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::explored: return "explored";
    case StopReason::settled: return "settled";
    case StopReason::time_limit: return "time_limit";
  }
  return "?";
}

const char* phase_name(int phase) {
  static const char* names[kPhaseCount] = {"due", "sense", "map", "share",
                                           "control", "move", "observe"};
  return names[phase];
}

namespace {

using Clock = std::chrono::steady_clock;

// per-robot buffers larger than this many entries are freed after use
constexpr std::size_t kBufferKeep = 1 << 14;

// per thread: the scan being taken and integrated (see scan_of below)
thread_local Scan t_scan_;
// the robots a receiver hears, where the radio does not hear all in range
thread_local std::vector<int> t_heard_;

/// Everything that changes during a trial, as flat arrays by robot id.
struct State {
  int n = 0;
  int beams = 0;
  std::vector<double> x, y, theta;    // (robots) pose
  std::vector<double> v, w;           // (robots) command held between control steps
  std::vector<double> px, py, ptheta; // (robots) proposed pose of this tick
  std::vector<std::uint8_t> stalled;  // (robots) this tick's move did not happen
  std::vector<std::uint8_t> was_stalled;
  std::vector<std::int64_t> next_control;  // (robots) tick of the next control step
  std::vector<double> range_m;        // (robots x beams) the latest scan's readings
  std::vector<std::uint8_t> hit;      // (robots x beams) BeamHit
  std::vector<Scan> slot_scans;       // (due robots) with the global map, the scans of a step
  std::vector<std::vector<TileUpdate>> shared;   // (robots) share-phase joins
  std::vector<std::vector<CellChange>> changes;  // (robots) this tick's changes to its map
  std::vector<std::vector<int>> neighbours;      // (robots) the last neighbour query's ids
  std::vector<double> neighbour_r;               // (robots) its radius
  std::vector<std::int64_t> collisions, bumps, control_steps;  // (robots)
  std::vector<comms::ShareStats> share;           // (robots)
  std::vector<LocalMap> maps;          // (robots), or one map shared by all (global)
  std::vector<int> due;
  // (due robots) a step's counts, each due robot's in its own slot, summed
  // after the loop: one atomic sum would move its cache line between the
  // cores for every robot, and a locked add waits for it
  struct Tally {
    std::int64_t cells = 0;    // cells its scan traversed
    std::int64_t covered = 0;  // its map's changes' change in the swarm's coverage
  };
  std::vector<Tally> tally;
  std::vector<std::uint8_t> scratch_stalled;
  // (robots, with doorways) this tick's doorway or -1; the side of its wall
  // line the robot was last clear of while at it (-1, +1; 0: not yet); and
  // whether this tick's move completed a passage
  std::vector<std::int32_t> door_at;
  std::vector<std::int8_t> door_side;
  std::vector<std::uint8_t> door_passed;
  SpatialIndex index;

  [[nodiscard]] LocalMap& map_of(int i) { return maps.size() == 1 ? maps[0] : maps[i]; }
};

// Every map's content into the digest: per map, each tile's index and the
// hash of its cells (a tile shared by many maps is hashed once).
void hash_maps(const std::vector<LocalMap>& maps, XXH3_state_t* h) {
  std::unordered_map<const Tile*, std::uint64_t> memo;
  for (const LocalMap& m : maps) {
    m.for_each_tile([&](int t, const Tile& tile) {
      auto [it, added] = memo.try_emplace(&tile, 0);
      if (added) it->second = XXH3_64bits(tile.rows.data(), sizeof tile.rows);
      const std::uint64_t entry[2] = {static_cast<std::uint64_t>(t), it->second};
      XXH3_64bits_update(h, entry, sizeof entry);
    });
  }
}

// The swarm's map: the join of all maps. Each distinct tile object is
// joined once, a row at a time, into one accumulator a tile; the cells are
// decoded once at the end.
std::vector<std::uint8_t> joined_map(const std::vector<LocalMap>& maps) {
  const GridGeometry& g = maps[0].geometry();
  const int tiles_x = maps[0].tiles_x(), tiles_y = maps[0].tiles_y();
  std::vector<std::uint64_t> rows(static_cast<std::size_t>(tiles_x) * tiles_y * Tile::kSize, 0);
  std::unordered_set<const Tile*> done;
  for (const LocalMap& m : maps) {
    m.for_each_tile([&](int t, const Tile& tile) {
      if (maps.size() > 1 && !done.insert(&tile).second) return;
      std::uint64_t* acc = &rows[static_cast<std::size_t>(t) * Tile::kSize];
      for (int r = 0; r < Tile::kSize; ++r) acc[r] = join_rows(acc[r], tile.rows[r]);
    });
  }
  // decode a tile row at a time; rows all UNKNOWN (most, in a big world)
  // are left as they are
  static_assert(kUnknown == 0);
  std::vector<std::uint8_t> out = big_vector<std::uint8_t>(static_cast<std::size_t>(g.cell_count()), kUnknown);
  for (int iy = 0; iy < g.height; ++iy) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      const std::size_t t = static_cast<std::size_t>(iy >> Tile::kShift) * tiles_x + tx;
      const std::uint64_t row = rows[t * Tile::kSize + (iy & (Tile::kSize - 1))];
      if (row == 0) continue;
      const int x0 = tx << Tile::kShift, x1 = std::min(x0 + Tile::kSize, g.width);
      std::uint8_t* o = &out[static_cast<std::size_t>(g.index(x0, iy))];
      for (int c = 0; c < x1 - x0; ++c) o[c] = static_cast<std::uint8_t>((row >> (2 * c)) & 3u);
    }
  }
  return out;
}

}  // namespace

void summarise_coverage(const std::vector<double>& coverage, double tick_s, TrialSummary& out) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.final_coverage = coverage.empty() ? 0.0 : coverage.back();
  out.t50_s = out.t90_s = out.t99_s = nan;
  for (std::size_t k = 0; k < coverage.size(); ++k) {
    const double t = static_cast<double>(k) * tick_s;
    if (std::isnan(out.t50_s) && coverage[k] >= 0.5) out.t50_s = t;
    if (std::isnan(out.t90_s) && coverage[k] >= 0.9) out.t90_s = t;
    if (std::isnan(out.t99_s) && coverage[k] >= 0.99) out.t99_s = t;
  }
  // least-squares slope of coverage (percent) against time over t <= 40 s;
  // a trial that stopped sooner holds its final coverage to 40 s
  double st = 0, sc = 0, stt = 0, stc = 0;
  std::size_t m = 0;
  const auto samples = static_cast<std::size_t>(std::floor(40.0 / tick_s + 1e-9)) + 1;
  for (std::size_t k = 0; k < samples && !coverage.empty(); ++k) {
    const double t = static_cast<double>(k) * tick_s;
    const double c = 100.0 * coverage[std::min(k, coverage.size() - 1)];
    st += t;
    sc += c;
    stt += t * t;
    stc += t * c;
    ++m;
  }
  const double den = static_cast<double>(m) * stt - st * st;
  out.rate40 = (m >= 2 && den > 0.0) ? (static_cast<double>(m) * stc - st * sc) / den : 0.0;
}

TrialResult run_trial(const World& world, std::uint64_t seed, const TrialOptions& options) {
  const auto wall_start = Clock::now();
  const Spec& spec = world.spec;
  const GridGeometry& geo = world.grid.geometry();
  const SharingMode sharing = spec.sharing();
  const double dt = spec.physics_tick_s;
  // a robot a task: at 100 robots a step's 25 or so scans split into
  // chunks of 8 left one thread waiting on the other's last chunk (grain 1
  // against 8: 2.71 against 2.85 s, 100 robots without sharing)
  const int grain = options.grain > 0 ? options.grain : 1;
  const int move_grain = options.grain > 0 ? options.grain : 512;

  std::unique_ptr<agents::Controller> controller;
  if (spec.controller_kind() == ControllerKind::vf) {
    controller = std::make_unique<agents::VirtualForces>(world.forces, world.motion);
  } else {
    controller = std::make_unique<agents::FrontierForces>(world.forces, world.motion);
  }
  // with the global map every robot sums over the one map's frontier: list
  // its cells once a step (the exact force only; the far option walks tiles)
  const bool list_frontiers = sharing == SharingMode::global && controller->uses_map() &&
                              world.forces.frontier_far_m <= 0.0;
  agents::FrontierCentres global_frontiers;

  State s;
  s.n = static_cast<int>(spec.robots);
  s.beams = world.sensor.fan.size();
  const int n = s.n;
  for (auto* v : {&s.x, &s.y, &s.theta, &s.v, &s.w, &s.px, &s.py, &s.ptheta}) v->assign(n, 0.0);
  s.stalled.assign(n, 0);
  s.was_stalled.assign(n, 0);
  s.next_control.assign(n, 0);
  s.range_m.assign(static_cast<std::size_t>(n) * s.beams, 0.0);
  s.hit.assign(static_cast<std::size_t>(n) * s.beams, kHitNone);
  s.shared.resize(n);
  s.changes.resize(n);
  s.neighbours.resize(n);
  s.neighbour_r.assign(n, 0.0);
  s.collisions.assign(n, 0);
  s.bumps.assign(n, 0);
  s.control_steps.assign(n, 0);
  s.share.assign(n, {});
  const DoorwayFinder& doors = world.doorways;
  if (!doors.empty()) {
    s.door_at.assign(n, -1);
    s.door_side.assign(n, 0);
    s.door_passed.assign(n, 0);
  }
  // (only range sharing reads a map's recent changes)
  LocalMap blank(geo, sharing == SharingMode::range ? LocalMap::kChangeLogKeep : LocalMap::kNoChangeLog);
  // with an exact sensor, maps tell their complete tiles, which scans and
  // integrating them pass over (LocalMap::track_complete)
  if (world.sensor.exact() && options.thin_scans) blank.track_complete(world.tile_free);
  if (sharing == SharingMode::global) {
    s.maps.push_back(std::move(blank));
  } else {
    s.maps.assign(n, blank);
  }
  SwarmCoverage coverage_count(world.reachable);
  comms::RangeSharing range_sharing(sharing == SharingMode::range ? n : 0);
  const comms::Radio radio{static_cast<int>(spec.sharing_max_partners), spec.sharing_loss};

  SettleTracker settle(n, static_cast<int>(std::lround(spec.stop_settle_window_s / dt)));

  // start poses: the nominal lattice plus seeded jitter
  const double deg = std::numbers::pi / 180.0;
  for (int i = 0; i < n; ++i) {
    const RandomStream rs(seed, static_cast<std::uint64_t>(i), Purpose::start_pose);
    const auto u = rs.words(0, 0);
    s.x[i] = world.start[i].x + spec.start_jitter_m * (2.0 * RandomStream::to_unit(u[0]) - 1.0);
    s.y[i] = world.start[i].y + spec.start_jitter_m * (2.0 * RandomStream::to_unit(u[1]) - 1.0);
    s.theta[i] = world.start[i].theta +
                 spec.start_jitter_deg * deg * (2.0 * RandomStream::to_unit(u[2]) - 1.0);
  }

  TrialResult result;
  result.tick_s = dt;
  result.doorway_counts.assign(doors.doors().size(), {});
  TrialSummary& sum = result.summary;
  sum.settle_time_s = std::numeric_limits<double>::quiet_NaN();
  const std::int64_t limit = spec.limit_ticks();
  const std::int64_t need_explored = static_cast<std::int64_t>(
      std::ceil(spec.stop_explored_fraction * static_cast<double>(world.reachable_free) - 1e-9));
  const double reach_free = static_cast<double>(std::max<std::int64_t>(1, world.reachable_free));
  // buckets of half the usual query radius: in a dense swarm a query then
  // looks at about a third of the robots a bucket of the full radius would
  const double index_cell = std::max(0.5 * std::max(spec.sensor_range_m, spec.robot_force_range_m),
                                     4 * spec.robot_radius_m);
  const double max_step = (spec.k_fwd + spec.b_fwd) * dt * 1.0001 + 1e-9;
  // a merge's changes are the cells it makes WALL, which matter to the
  // coverage only on reachable cells; an exact sensor marks WALL only where
  // the ground truth has a wall, so then no merge makes any reachable cell
  // WALL, and range sharing is not asked for them
  const bool merge_walls = !world.sensor.exact();
  const int period = spec.period_ticks();
  const int jitter = spec.jitter_ticks();
  double next_progress = options.progress ? 0.0 : std::numeric_limits<double>::infinity();
  Profile& prof = result.profile;
  // seconds since the last call
  auto elapsed = [t0 = Clock::now()]() mutable {
    const auto t1 = Clock::now();
    const double s = std::chrono::duration<double>(t1 - t0).count();
    t0 = t1;
    return s;
  };
  auto lap = [&](int phase) { prof.seconds[phase] += elapsed(); };
  // Phases that only touch the robot's own state run fused, one task a
  // robot, so a tick needs fewer parallel loops and a scan is still in
  // cache when its map takes it. Each task times its parts, and the loop's
  // wall time is split between the phases in that proportion.
  std::vector<std::array<double, kPhaseCount>> part_s;
  auto fused = [&](int nd, const auto& phases, auto&... steps) {
    part_s.assign(static_cast<std::size_t>(nd), {});
    for_each_index(nd, grain, [&](int d) {
      auto t0 = Clock::now();
      std::size_t p = 0;
      auto run = [&](auto& step) {
        step(d);
        const auto t1 = Clock::now();
        part_s[d][phases[p++]] += std::chrono::duration<double>(t1 - t0).count();
        t0 = t1;
      };
      (run(steps), ...);
    });
    const double wall = elapsed();
    std::array<double, kPhaseCount> sum{};
    double total = 0;
    for (const auto& one : part_s) {
      for (int p = 0; p < kPhaseCount; ++p) sum[p] += one[p];
    }
    for (double v : sum) total += v;
    if (total <= 0) {
      prof.seconds[phases[0]] += wall;
      return;
    }
    for (int p = 0; p < kPhaseCount; ++p) prof.seconds[p] += wall * sum[p] / total;
  };

  std::int64_t k = 0;
  for (;; ++k) {
    const double t = static_cast<double>(k) * dt;

    // due: robots whose jittered control clock has come
    s.due.clear();
    for (int i = 0; i < n; ++i) {
      if (s.next_control[i] == k) s.due.push_back(i);
    }
    s.index.build(s.x.data(), s.y.data(), n, index_cell, geo.width_m(), geo.height_m());
    const int nd = static_cast<int>(s.due.size());
    lap(kDue);

    // sense: raycast against the ground truth and the other robots; map:
    // each robot integrates its scan into its map. With the global map all
    // scans go into the one map in id order, so that step is serial: it
    // takes each scan as soon as it is sensed, while the other threads sense
    // the next ones (its time is reported as the map phase's)
    const sensors::RobotBodies bodies{s.x.data(), s.y.data(), &s.index, spec.robot_radius_m};
    // a scan's cells are read once, by integrate, and go through a buffer
    // the caches still hold instead of the robot's own, which they have let
    // go since its last scan: without the global map a robot integrates its
    // scan right after taking it, on the same thread, which keeps one
    // buffer; the global map's serial step takes the scans in due order a
    // little later, from one buffer a due slot, reused every step
    if (sharing == SharingMode::global && s.slot_scans.size() < s.due.size()) s.slot_scans.resize(s.due.size());
    auto scan_of = [&](int d) -> Scan& { return sharing == SharingMode::global ? s.slot_scans[d] : t_scan_; };
    s.tally.assign(s.due.size(), {});
    auto sense = [&](int d) {
      const int i = s.due[d];
      const RandomStream noise(seed, i, Purpose::range_noise);
      const RandomStream drop(seed, i, Purpose::beam_dropout);
      Scan& out = scan_of(d);
      // the cells the scan need not list: those the robot's map holds FREE
      // or in complete tiles (the sensor lists every cell when noisy); the
      // global map, which changes while the scans are taken, walks the
      // beams itself
      const SensorView view = sharing == SharingMode::global ? SensorView::all()
                              : options.thin_scans           ? s.map_of(i).sensor_view()
                                                             : SensorView{};
      sensors::scan(world.sensor, world.grid, bodies, i, {s.x[i], s.y[i], s.theta[i]}, noise,
                    drop, static_cast<std::uint64_t>(k), out, s.neighbours[i], view);
      s.neighbour_r[i] = sensors::body_reach_m(world.sensor, bodies);  // the sensor's query
      s.tally[d].cells = out.cells_entered();
      // the readings stay for control
      const std::size_t at = static_cast<std::size_t>(i) * s.beams;
      std::copy(out.range_m.begin(), out.range_m.end(), s.range_m.begin() + at);
      std::copy(out.hit.begin(), out.hit.end(), s.hit.begin() + at);
    };
    auto integrate = [&](int d) {
      const int i = s.due[d];
      s.changes[i].clear();
      s.map_of(i).integrate(scan_of(d), &s.changes[i]);
    };
    // control: forces -> command, and the next jittered control time
    auto control = [&](int d) {
      const int i = s.due[d];
      // the robots within force range: the sensor's or the sharing's list
      // filtered when it reached as far, else a query of its own
      std::vector<int>& nb = s.neighbours[i];
      if (s.neighbour_r[i] >= spec.robot_force_range_m) {
        SpatialIndex::keep_within(s.x[i], s.y[i], spec.robot_force_range_m, s.x.data(), s.y.data(), nb);
      } else {
        s.index.within(s.x[i], s.y[i], spec.robot_force_range_m, i, nb);
      }
      s.neighbour_r[i] = spec.robot_force_range_m;
      double nx[64], ny[64];
      std::vector<double> big_x, big_y;
      double* bx = nx;
      double* by = ny;
      if (nb.size() > 64) {
        big_x.resize(nb.size());
        big_y.resize(nb.size());
        bx = big_x.data();
        by = big_y.data();
      }
      for (std::size_t j = 0; j < nb.size(); ++j) {
        bx[j] = s.x[nb[j]];
        by[j] = s.y[nb[j]];
      }
      agents::ControlInput in;
      in.pose = {s.x[i], s.y[i], s.theta[i]};
      in.fan = &world.sensor.fan;
      in.range_m = &s.range_m[static_cast<std::size_t>(i) * s.beams];
      in.hit = &s.hit[static_cast<std::size_t>(i) * s.beams];
      in.map = &s.map_of(i);
      if (list_frontiers) in.frontiers = &global_frontiers;
      in.neighbour_x = bx;
      in.neighbour_y = by;
      in.neighbours = static_cast<int>(nb.size());
      Command c = controller->control(in);
      if (spec.actuation_noise > 0.0) {
        const RandomStream an(seed, i, Purpose::actuation_noise);
        const auto wv = an.words(static_cast<std::uint64_t>(k), 0);
        const double g1 = std::sqrt(-2.0 * std::log(1.0 - RandomStream::to_unit(wv[0])));
        const double a = 2.0 * std::numbers::pi * RandomStream::to_unit(wv[1]);
        c.v *= 1.0 + spec.actuation_noise * g1 * std::cos(a);
        c.w *= 1.0 + spec.actuation_noise * g1 * std::sin(a);
        c.v = std::clamp(c.v, 0.0, spec.k_fwd + spec.b_fwd);
      }
      s.v[i] = c.v;
      s.w[i] = c.w;
      ++s.control_steps[i];
      const RandomStream cj(seed, i, Purpose::control_jitter);
      s.next_control[i] = k + period +
                          (jitter > 0 ? cj.integer(static_cast<std::uint64_t>(k), 0, -jitter, jitter) : 0);
    };
    // observe, a robot's part: the swarm's coverage from its map's changes
    // (any order of robots gives the same sum), in the last loop over the
    // robots where no other map's changes can come later (not with the
    // global map: its changes are spread over every robot's list, and a
    // map's changes must come in their order)
    auto observe = [&](int d) {
      const int i = s.due[d];
      std::int64_t delta = 0;
      for (const CellChange& c : s.changes[i]) delta += coverage_count.update(c);
      s.tally[d].covered += delta;
      if (s.changes[i].capacity() > kBufferKeep) std::vector<CellChange>().swap(s.changes[i]);
    };

    if (sharing == SharingMode::global) {
      double map_s = 0;
      produce_consume_in_order(nd, sense, [&](int d) {
        const auto t0 = Clock::now();
        integrate(d);
        map_s += std::chrono::duration<double>(Clock::now() - t0).count();
      });
      lap(kSense);
      prof.seconds[kSense] -= map_s;
      prof.seconds[kMap] += map_s;
    } else if (sharing == SharingMode::range) {
      fused(nd, std::array{kSense, kMap}, sense, integrate);
    } else {
      fused(nd, std::array{kSense, kMap, kControl, kObserve}, sense, integrate, control, observe);
    }

    // share: receivers join what their neighbours knew at the phase's start
    // (so every collect ends before the first install); then control
    if (sharing == SharingMode::range) {
      range_sharing.begin_round();
      for_each_index(nd, grain, [&](int d) {
        const int i = s.due[d];
        s.shared[i].clear();
        s.index.within(s.x[i], s.y[i], spec.sharing_range_m, i, s.neighbours[i]);
        s.neighbour_r[i] = spec.sharing_range_m;
        // (the list in range stays whole: control takes its neighbours from it)
        const std::vector<int>* heard = &s.neighbours[i];
        if (!radio.hears_all()) {
          comms::hear(radio, seed, static_cast<std::uint64_t>(k), i, s.x.data(), s.y.data(), s.neighbours[i],
                      t_heard_);
          heard = &t_heard_;
        }
        range_sharing.collect(i, s.maps, heard->data(), static_cast<int>(heard->size()), s.shared[i], s.share[i],
                              merge_walls ? &s.changes[i] : nullptr);
      });
      range_sharing.end_collect();
      lap(kShare);
      auto install = [&](int d) {
        const int i = s.due[d];
        range_sharing.install(s.maps[i], s.shared[i]);
        s.shared[i].clear();
        // a first contact can copy a whole map: do not keep that much buffer
        if (s.shared[i].capacity() > kBufferKeep) std::vector<TileUpdate>().swap(s.shared[i]);
      };
      fused(nd, std::array{kShare, kControl, kObserve}, install, control, observe);
      range_sharing.end_round();
      lap(kShare);
    } else if (sharing == SharingMode::global) {
      for (int i : s.due) {
        s.share[i].messages += 1;
        s.share[i].bytes += comms::global_upload_bytes(s.beams);
      }
      lap(kShare);
      if (list_frontiers && nd > 0) global_frontiers.collect(s.map_of(0));
      for_each_index(nd, grain, control);
      lap(kControl);
    }

    // observe: the coverage (with the global map, every robot's part here,
    // in order), settling, trace, stop rules
    if (sharing == SharingMode::global) {
      for (int d = 0; d < nd; ++d) observe(d);
    }
    for (const State::Tally& t : s.tally) {
      coverage_count.add_covered(t.covered);
      prof.cells_traversed += t.cells;
    }
    prof.scans += nd;
    const std::int64_t covered = coverage_count.covered();
    const double coverage = static_cast<double>(covered) / reach_free;
    result.coverage.push_back(coverage);
    settle.record(s.x.data(), s.y.data());
    const bool all_settled = settle.all_settled(spec.stop_settle_radius_m);
    if (all_settled && std::isnan(sum.settle_time_s)) sum.settle_time_s = t;
    if (options.trace) {
      for (int i : s.due) {
        result.trace.tick.push_back(k);
        result.trace.robot.push_back(i);
        result.trace.x.push_back(s.x[i]);
        result.trace.y.push_back(s.y[i]);
        result.trace.theta.push_back(s.theta[i]);
        result.trace.v.push_back(s.v[i]);
        result.trace.w.push_back(s.w[i]);
      }
    }
    if (t >= next_progress) {
      options.progress(t, coverage);
      next_progress += options.progress_interval_s;
    }
    bool stop = false;
    if (spec.stop_when_explored && covered >= need_explored) {
      sum.stop_reason = StopReason::explored;
      stop = true;
    } else if (spec.stop_when_settled && all_settled) {
      sum.stop_reason = StopReason::settled;
      stop = true;
    } else if (k >= limit) {
      sum.stop_reason = StopReason::time_limit;
      stop = true;
    }
    lap(kObserve);
    if (stop) break;

    // move: propose, stall what would overlap, commit
    for_each_index(n, move_grain, [&](int i) {
      const Pose p = physics::integrate_arc({s.x[i], s.y[i], s.theta[i]}, {s.v[i], s.w[i]}, dt);
      s.px[i] = p.x;
      s.py[i] = p.y;
      s.ptheta[i] = p.theta;
      s.stalled[i] = world.grid.disc_hits_wall(p.x, p.y, spec.robot_radius_m) ? 1 : 0;
    });
    physics::MoveSet moves{s.x.data(), s.y.data(), s.px.data(), s.py.data(),
                           s.stalled.data(), &s.index, spec.robot_radius_m,
                           2 * spec.robot_radius_m + 2 * max_step};
    physics::resolve_stalls(moves, n, move_grain, s.scratch_stalled);
    if (!doors.empty()) {
      // the doorway each robot is at after the move, and whether it went
      // through: cleared the wall line on the side opposite the one it was
      // last clear of, without leaving the doorway
      for_each_index(n, move_grain, [&](int i) {
        const double x = s.stalled[i] ? s.x[i] : s.px[i];
        const double y = s.stalled[i] ? s.y[i] : s.py[i];
        const int d = doors.at(x, y);
        if (d != s.door_at[i]) s.door_side[i] = 0;
        s.door_at[i] = d;
        s.door_passed[i] = 0;
        if (d < 0) return;
        const double off = doors.offset(d, x, y);
        if (std::abs(off) <= spec.robot_radius_m) return;
        const std::int8_t side = off > 0 ? 1 : -1;
        s.door_passed[i] = s.door_side[i] == -side ? 1 : 0;
        s.door_side[i] = side;
      });
      for (int i = 0; i < n; ++i) {
        if (s.door_at[i] < 0) continue;
        DoorwayCount& c = result.doorway_counts[s.door_at[i]];
        ++c.ticks;
        c.stalls += s.stalled[i];
        c.crossings += s.door_passed[i];
      }
    }
    for (int i = 0; i < n; ++i) {
      if (s.stalled[i]) {
        ++s.collisions[i];
        if (!s.was_stalled[i]) ++s.bumps[i];
      } else {
        s.x[i] = s.px[i];
        s.y[i] = s.py[i];
        s.theta[i] = s.ptheta[i];
      }
      s.was_stalled[i] = s.stalled[i];
    }
    lap(kMove);
  }

  // results and the digest of the final state
  summarise_coverage(result.coverage, dt, sum);
  sum.stop_time_s = static_cast<double>(k) * dt;
  XXH3_state_t* h = XXH3_createState();
  XXH3_64bits_reset(h);
  XXH3_64bits_update(h, &k, sizeof k);
  for (const std::vector<double>* v : {&s.x, &s.y, &s.theta, &s.v, &s.w}) {
    XXH3_64bits_update(h, v->data(), v->size() * sizeof(double));
  }
  for (const std::vector<std::int64_t>* v : {&s.collisions, &s.bumps, &s.control_steps, &s.next_control}) {
    XXH3_64bits_update(h, v->data(), v->size() * sizeof(std::int64_t));
  }
  hash_maps(s.maps, h);
  const std::int64_t covered = coverage_count.covered();
  XXH3_64bits_update(h, &covered, sizeof covered);
  result.robot_collisions = s.collisions;
  for (int i = 0; i < n; ++i) {
    sum.collisions += s.collisions[i];
    sum.bumps += s.bumps[i];
    sum.control_steps += s.control_steps[i];
    sum.messages += s.share[i].messages;
    sum.bytes += s.share[i].bytes;
  }
  // (the doorway counts are observations of the poses, not state: not in the digest)
  sum.doorways = static_cast<std::int64_t>(doors.doors().size());
  std::vector<std::int64_t> passages;
  for (const DoorwayCount& c : result.doorway_counts) {
    sum.door_ticks += c.ticks;
    sum.door_stalls += c.stalls;
    sum.door_crossings += c.crossings;
    if (c.crossings > 0) passages.push_back(c.crossings);
  }
  sum.doorways_passed = static_cast<std::int64_t>(passages.size());
  std::sort(passages.begin(), passages.end(), std::greater<>());
  for (std::int64_t carried = 0; 2 * carried < sum.door_crossings; ++sum.doorways_half) {
    carried += passages[static_cast<std::size_t>(sum.doorways_half)];
  }
  const std::int64_t totals[] = {sum.messages, sum.bytes};
  XXH3_64bits_update(h, totals, sizeof totals);
  XXH3_64bits_update(h, result.coverage.data(), result.coverage.size() * sizeof(double));
  sum.digest = XXH3_64bits_digest(h);
  XXH3_freeState(h);
  result.combined_map = joined_map(s.maps);
  for (int i = 0; i < n; ++i) result.final_poses.push_back({s.x[i], s.y[i], s.theta[i]});
  // where the memory goes
  double map_bytes = 0, scan_bytes = 0, buffer_bytes = 0;
  for (const LocalMap& m : s.maps) map_bytes += m.memory_bytes();
  auto bytes_of = [](const Scan& sc) {
    return static_cast<double>(sc.dir.capacity() * sizeof(GridRay::Dir) + sc.end.capacity() * sizeof(BeamEnd) +
                               sc.cells.capacity() * sizeof(ScanCell) + sc.listed.capacity() * 4 +
                               sc.range_m.capacity() * 8 + sc.hit.capacity());
  };
  for (const Scan& sc : s.slot_scans) scan_bytes += bytes_of(sc);  // (a thread's scratch not counted)
  scan_bytes += static_cast<double>(s.range_m.capacity() * sizeof(double) + s.hit.capacity());
  for (int i = 0; i < n; ++i) {
    buffer_bytes += static_cast<double>(s.shared[i].capacity() * sizeof(TileUpdate) +
                                        s.changes[i].capacity() * sizeof(CellChange) +
                                        s.neighbours[i].capacity() * sizeof(int));
  }
  prof.map_bytes_per_robot = map_bytes / n;
  prof.scan_bytes_per_robot = scan_bytes / n;
  prof.state_bytes_per_robot = buffer_bytes / n + 8.0 * 8 + 4 * 8 + 3 + settle.memory_bytes() / n;
  prof.world_bytes = static_cast<double>(world.grid.cells().size() + world.grid.clearance().size() +
                                         world.reachable.size() +
                                         world.tile_free.size() * sizeof(std::uint16_t) +
                                         coverage_count.memory_bytes());
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return result;
}

}  // namespace swarmex
