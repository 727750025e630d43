// Golden digests: 30 s of the default scenario in each sharing mode, and with
// a noisy sensor (range noise and dropped beams take other paths). A change
// that alters any trial's results fails here; if it is meant, update the
// digests, say so in CHANGELOG.md, and re-run docs/findings.md.

#include <catch2/catch.hpp>

#include "engine/trial.h"

using namespace swarmex;

TEST_CASE("the default scenario's results are pinned", "[golden]") {
  struct Golden {
    const char* mode;
    std::uint64_t digest;
  };
  for (const Golden g : {Golden{"none", 0xf6bd9957832c40f2ULL}, Golden{"range", 0x03549b2ec2774419ULL},
                         Golden{"global", 0x975fca3cbc6d346dULL}}) {
    INFO(g.mode);
    const World w = prepare_world(parse_scenario("", "golden", {"time_limit_s=30", std::string("sharing.mode=") + g.mode}));
    CHECK(run_trial(w, 1).summary.digest == g.digest);
  }
  // (0.3 m of noise: beams end near the robot often enough that a scan's
  // own ends change cells a later beam of it passes)
  for (const Golden g : {Golden{"none", 0x9cd5b203d6c6aa51ULL}, Golden{"range", 0x9f1a7b4246f49a9bULL}}) {
    INFO(g.mode << ", noisy sensor");
    const World w = prepare_world(parse_scenario(
        "", "golden", {"time_limit_s=30", std::string("sharing.mode=") + g.mode, "sensor.noise_sigma_m=0.3", "sensor.dropout=0.1"}));
    CHECK(run_trial(w, 1).summary.digest == g.digest);
  }
}
