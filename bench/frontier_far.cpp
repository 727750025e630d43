// The far-frontier approximation (forces.frontier_far_m): its error and its
// speed against the exact frontier sum, on a real map state. Runs a trial
// with the global map, takes the swarm's joined map at the end and, at every
// robot's final pose, compares the approximate force with the exact one.
//
//   build/bench/frontier_far [--robots N] [--world M] [--seconds S]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <numbers>
#include <string>
#include <vector>

#include "agents/controllers.h"
#include "engine/trial.h"

using namespace swarmex;

int main(int argc, char** argv) {
  int robots = 1000;
  double world_m = 100, seconds = 60;
  for (int a = 1; a + 1 < argc; a += 2) {
    if (!std::strcmp(argv[a], "--robots")) robots = std::atoi(argv[a + 1]);
    if (!std::strcmp(argv[a], "--world")) world_m = std::atof(argv[a + 1]);
    if (!std::strcmp(argv[a], "--seconds")) seconds = std::atof(argv[a + 1]);
  }
  const World w = prepare_world(parse_scenario(
      "", "frontier_far",
      {"robots=" + std::to_string(robots), "world_size_m=" + std::to_string(world_m),
       "sharing.mode=global", "time_limit_s=" + std::to_string(seconds), "stop.when_explored=false",
       "stop.when_settled=false"}));
  const TrialResult r = run_trial(w, 1);
  LocalMap map(w.grid.geometry());
  std::vector<CellUpdate> known;
  for (std::size_t c = 0; c < r.combined_map.size(); ++c) {
    if (r.combined_map[c] != kUnknown) known.push_back({static_cast<std::int32_t>(c), r.combined_map[c]});
  }
  map.apply(known.data(), known.size(), nullptr);
  std::printf("%d robots, %.0f m caves, global map after %.0f s: %lld frontier cells\n", robots, world_m,
              seconds, static_cast<long long>(map.frontier_count()));
  std::printf("%8s %12s %12s %12s %12s %10s\n", "far_m", "median_rel", "p99_rel", "max_angle", "us_per_call",
              "speed-up");
  auto force_at = [&](const Pose& pose, const agents::ForceParams& p) {
    agents::ControlInput in;
    in.pose = pose;
    in.map = &map;
    return agents::frontier_force(in, p);
  };
  double exact_us = 0;
  for (double far : {0.0, 2.0, 4.0, 8.0, 16.0}) {
    agents::ForceParams p = w.forces;
    p.frontier_far_m = far;
    // the error at every robot's pose against the exact sum
    std::vector<double> rel;
    double max_angle = 0;
    for (const Pose& pose : r.final_poses) {
      const Eigen::Vector2d fa = force_at(pose, p), fe = force_at(pose, w.forces);
      if (fe.norm() == 0) continue;
      rel.push_back((fa - fe).norm() / fe.norm());
      max_angle = std::max(max_angle, std::acos(std::clamp(fa.dot(fe) / (fa.norm() * fe.norm()), -1.0, 1.0)));
    }
    std::sort(rel.begin(), rel.end());
    // the time of the approximate force alone
    volatile double sink = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (const Pose& pose : r.final_poses) sink = sink + force_at(pose, p).x();
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() /
                      static_cast<double>(r.final_poses.size());
    if (far == 0.0) exact_us = us;
    std::printf("%8.1f %12.2e %12.2e %11.3f° %12.2f %9.1fx\n", far, rel[rel.size() / 2],
                rel[std::min(rel.size() - 1, rel.size() * 99 / 100)], max_angle * 180 / std::numbers::pi, us,
                exact_us / us);
  }
  return 0;
}
