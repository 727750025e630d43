// The determinism contract: a trial's results depend only on scenario, seed
// and engine version, never on the thread count or how work is split.

#include <catch2/catch.hpp>

#include "engine/parallel.h"
#include "engine/trial.h"

using namespace swarmex;

namespace {

// the first field that differs between two results, or "" if none
std::string first_difference(const TrialResult& a, const TrialResult& b) {
  if (a.summary.digest != b.summary.digest) return "digest";
  if (a.coverage != b.coverage) return "coverage";
  if (a.trace.x != b.trace.x || a.trace.y != b.trace.y || a.trace.theta != b.trace.theta) return "trace poses";
  if (a.trace.v != b.trace.v || a.trace.w != b.trace.w) return "trace commands";
  if (a.combined_map != b.combined_map) return "combined map";
  if (a.robot_collisions != b.robot_collisions) return "collisions";
  if (a.summary.messages != b.summary.messages || a.summary.bytes != b.summary.bytes) return "messages";
  return "";
}

}  // namespace

TEST_CASE("results are identical on 1, 2 and 8 threads, repeatedly", "[determinism]") {
  const char* modes[] = {"none", "range", "global"};
  const char* controllers[] = {"vf-frontier", "vf"};
  for (const char* mode : modes) {
    for (const char* controller : controllers) {
      if (std::string(controller) == "vf" && std::string(mode) == "range") continue;
      const World w = prepare_world(parse_scenario(
          "", "det", {"robots=24", "time_limit_s=40", std::string("sharing.mode=") + mode,
                      std::string("controller=") + controller, "sensor.noise_sigma_m=0.01",
                      "sensor.dropout=0.05", "robot.actuation_noise=0.05",
                      "start.spacing_m=0.25"}));
      TrialOptions opt;
      opt.grain = 1;  // split every phase as finely as possible
      opt.trace = true;
      const TrialResult ref = with_threads(1, [&] { return run_trial(w, 99, opt); });
      for (int threads : {2, 8, 2, 8}) {
        const TrialResult r = with_threads(threads, [&] { return run_trial(w, 99, opt); });
        INFO(mode << " " << controller << " on " << threads << " threads");
        CHECK(first_difference(ref, r) == "");
      }
    }
  }
}

TEST_CASE("range sharing with a bounded, lossy radio is identical on 1, 2, 3 and 8 threads",
          "[determinism][radio]") {
  const World w = prepare_world(parse_scenario(
      "", "det", {"robots=40", "time_limit_s=40", "sharing.mode=range", "sharing.max_partners=3",
                  "sharing.loss=0.3", "start.spacing_m=0.25"}));
  TrialOptions opt;
  opt.grain = 1;
  opt.trace = true;
  const TrialResult ref = with_threads(1, [&] { return run_trial(w, 5, opt); });
  REQUIRE(ref.summary.messages > 0);
  for (int threads : {2, 3, 8, 2, 8}) {
    const TrialResult r = with_threads(threads, [&] { return run_trial(w, 5, opt); });
    INFO(threads << " threads");
    CHECK(first_difference(ref, r) == "");
  }
}

TEST_CASE("thin scans (no complete tiles' cells, no cells the map holds FREE) change nothing, on any thread count",
          "[determinism][complete]") {
  // an exact sensor, so maps track their complete tiles; beams still drop,
  // end on robot bodies, and (range) maps merge through RangeSharing. With
  // range noise (enough that beams often end beside the robot) no tile is
  // complete, and the sensor must list every cell even when given the map.
  for (const char* mode : {"none", "range", "global", "none noisy"}) {
    const bool noisy = std::string(mode) == "none noisy";
    const World w = prepare_world(parse_scenario(
        "", "det", {"robots=24", "time_limit_s=60", std::string("sharing.mode=") + (noisy ? "none" : mode),
                    "sensor.dropout=0.05", "robot.actuation_noise=0.05", "start.spacing_m=0.25",
                    noisy ? "sensor.noise_sigma_m=0.3" : "sensor.noise_sigma_m=0"}));
    REQUIRE(w.sensor.exact() == !noisy);
    TrialOptions opt;
    opt.grain = 1;
    opt.trace = true;
    TrialOptions plain = opt;
    plain.thin_scans = false;
    const TrialResult ref = with_threads(1, [&] { return run_trial(w, 7, plain); });
    for (int threads : {1, 2, 8}) {
      const TrialResult r = with_threads(threads, [&] { return run_trial(w, 7, opt); });
      INFO(mode << " on " << threads << " threads");
      CHECK(first_difference(ref, r) == "");
    }
  }
}
