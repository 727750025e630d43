#pragma once
// One trial: a pure function (world, seed, engine version) -> results.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/world.h"

namespace swarmex {

enum class StopReason : int { explored = 0, settled = 1, time_limit = 2 };
[[nodiscard]] const char* to_string(StopReason r);

/// The phases of a tick, in pipeline order (architecture.md).
enum Phase : int { kDue, kSense, kMap, kShare, kControl, kMove, kObserve, kPhaseCount };
[[nodiscard]] const char* phase_name(int phase);

/// Wall seconds spent in each phase and the work done (not part of the
/// results).
struct Profile {
  std::array<double, kPhaseCount> seconds{};
  std::int64_t scans = 0;            ///< robot scans taken
  std::int64_t cells_traversed = 0;  ///< grid cells the beams entered
  // heap bytes at the end of the trial, per robot
  double map_bytes_per_robot = 0;    ///< local maps (or the robot's share of the global map)
  double scan_bytes_per_robot = 0;   ///< the latest scan and its cells
  double state_bytes_per_robot = 0;  ///< poses, commands, counters, buffers, settle history
  double world_bytes = 0;            ///< ground truth, its clearance, reachable cells, free cells a tile, coverage counts
};

/// Per-robot poses and commands at every control step, one row each,
/// ordered by (tick, robot).
struct Trace {
  std::vector<std::int64_t> tick;
  std::vector<std::int32_t> robot;
  std::vector<double> x, y, theta, v, w;
};

struct TrialSummary {
  double final_coverage = 0.0;  ///< 0..1
  double t50_s = 0.0;           ///< NaN when never reached
  double t90_s = 0.0;
  double t99_s = 0.0;
  double rate40 = 0.0;          ///< percentage points per second, first 40 s
  double settle_time_s = 0.0;   ///< first time every robot had settled; NaN if never
  double stop_time_s = 0.0;
  StopReason stop_reason = StopReason::time_limit;
  std::int64_t collisions = 0;     ///< moves that did not happen (robot-ticks stalled)
  std::int64_t bumps = 0;          ///< contacts: stalls after a tick without one
  std::int64_t control_steps = 0;  ///< robot control steps taken
  std::int64_t messages = 0;
  std::int64_t bytes = 0;
  std::int64_t doorways = 0;        ///< the map's doorways (0: none known)
  std::int64_t door_ticks = 0;      ///< robot-ticks at a doorway (DoorwayCount, summed)
  std::int64_t door_stalls = 0;     ///< of those, ticks stalled
  std::int64_t door_crossings = 0;  ///< passages through a doorway
  std::int64_t doorways_passed = 0;  ///< doorways with at least one passage
  std::int64_t doorways_half = 0;    ///< the fewest doorways that carry half the passages (0: none)
  std::uint64_t digest = 0;
};

/// The summary's numbers by their stored names, in one fixed order: the
/// trial file, the study file and the journal all read and write them here.
struct SummaryReal {
  const char* name;
  double TrialSummary::*field;
};
struct SummaryCount {
  const char* name;
  std::int64_t TrialSummary::*field;
};
inline constexpr SummaryReal kSummaryReals[] = {
    {"final_coverage", &TrialSummary::final_coverage}, {"t50_s", &TrialSummary::t50_s},
    {"t90_s", &TrialSummary::t90_s},                   {"t99_s", &TrialSummary::t99_s},
    {"rate40", &TrialSummary::rate40},                 {"settle_time_s", &TrialSummary::settle_time_s},
    {"stop_time_s", &TrialSummary::stop_time_s}};
inline constexpr SummaryCount kSummaryCounts[] = {
    {"collisions", &TrialSummary::collisions},       {"bumps", &TrialSummary::bumps},
    {"control_steps", &TrialSummary::control_steps}, {"messages", &TrialSummary::messages},
    {"bytes", &TrialSummary::bytes},
    // added after the first files of format 1: the journal writes these after
    // a record's coverage and reads them where a record has them, and a trial
    // or study file without them reads 0
    {"doorways", &TrialSummary::doorways},           {"door_ticks", &TrialSummary::door_ticks},
    {"door_stalls", &TrialSummary::door_stalls},     {"door_crossings", &TrialSummary::door_crossings},
    {"doorways_passed", &TrialSummary::doorways_passed}, {"doorways_half", &TrialSummary::doorways_half}};
/// kSummaryCounts[k] for k at or past this came later (see above).
inline constexpr std::size_t kFirstLaterCount = 5;

struct TrialResult {
  TrialSummary summary;
  double tick_s = 0.05;
  std::vector<double> coverage;             ///< (ticks + 1) coverage at t = k tick_s
  Trace trace;                              ///< filled when options.trace
  std::vector<std::uint8_t> combined_map;   ///< (cells) the swarm's joined map at the end
  std::vector<Pose> final_poses;            ///< (robots)
  std::vector<std::int64_t> robot_collisions;  ///< (robots) stalled moves
  std::vector<DoorwayCount> doorway_counts;    ///< (the world's doorways)
  Profile profile;
  double wall_seconds = 0.0;
};

struct TrialOptions {
  /// Robots a parallel task takes at least (0: chosen by the engine). The
  /// results never depend on it; tests set 1 to force parallel splitting.
  int grain = 0;
  bool trace = false;
  /// With an exact sensor, maps tell their complete tiles
  /// (LocalMap::track_complete), and scans leave out what the robot's own
  /// map needs no telling: the cells of its complete tiles, and those it
  /// holds FREE (a noisy sensor lists every cell either way). The results
  /// never depend on it; tests turn it off to prove that.
  bool thin_scans = true;
  /// Called every progress_interval_s simulated seconds with (t, coverage).
  std::function<void(double, double)> progress;
  double progress_interval_s = 10.0;
};

[[nodiscard]] TrialResult run_trial(const World& world, std::uint64_t seed,
                                    const TrialOptions& options = {});

/// Summary statistics of a coverage curve sampled every tick_s.
void summarise_coverage(const std::vector<double>& coverage, double tick_s, TrialSummary& out);

}  // namespace swarmex
