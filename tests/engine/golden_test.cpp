// Golden digests: 30 s of the default scenario in each sharing mode. A change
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
  for (const Golden g : {Golden{"none", 0xb3400f4230e3611aULL}, Golden{"range", 0x271f035ec7184946ULL},
                         Golden{"global", 0x15bf6facae3bd08bULL}}) {
    INFO(g.mode);
    const World w = prepare_world(parse_scenario("", "golden", {"time_limit_s=30", std::string("sharing.mode=") + g.mode}));
    CHECK(run_trial(w, 1).summary.digest == g.digest);
  }
}
