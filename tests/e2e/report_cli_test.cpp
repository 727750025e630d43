// End-to-end: a report built from a small real study, its numbers checked
// against the HDF5 file.

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_helpers.h"
#include "engine/h5.h"

using namespace swarmex;
using namespace swarmex::test;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("swarmex report writes figures and tables whose numbers match the study", "[e2e][report]") {
  if (!fs::exists("/usr/bin/python3")) {
    WARN("no /usr/bin/python3: skipping");
    return;
  }
  const std::string dir = temp_dir("report");
  const std::string study = write_file(dir, "s.toml", R"(seed = 21
trials = 8
[scenario]
robots = 4
time_limit_s = 30
[axes]
map = ["square", "rooms"]
controller = ["vf", "vf-frontier"]
)");
  REQUIRE(swarmex_cli("study --quiet " + study + " --out " + dir + "/s.h5").code == 0);
  const Outcome o = swarmex_cli("report " + dir + "/s.h5 --out " + dir + "/rep");
  INFO(o.output);
  REQUIRE(o.code == 0);
  for (const char* f : {"report.md", "report.html", "report.json", "figures/coverage_square.png",
                        "figures/coverage_rooms.svg", "figures/distributions_rooms.png"}) {
    INFO(f);
    CHECK(fs::file_size(dir + "/rep/" + f) > 200);
  }
  const std::string md = slurp(dir + "/rep/report.md");
  for (const char* part : {"Coverage against time", "Mann-Whitney", "Holm", "Cliff", "rate40",
                           "square/4/vf-frontier/none", "trials: 32 planned, 32 done"}) {
    CHECK_THAT(md, Catch::Contains(part));
  }
  // the mean final coverage of each configuration, as report.md prints it
  h5::Handle f = h5::open_file(dir + "/s.h5");
  for (const char* g : {"configs/000", "configs/003"}) {
    h5::Handle grp = h5::open_group(f.id(), g);
    const auto cov = h5::read_array<double>(grp.id(), "final_coverage");
    double mean = 0;
    for (double c : cov) mean += c;
    mean = 100 * mean / static_cast<double>(cov.size());
    char text[32];
    std::snprintf(text, sizeof text, "| %.2f [", mean);
    INFO(g << " mean " << text);
    CHECK_THAT(md, Catch::Contains(text));
  }
}

TEST_CASE("swarmex report on an unfinished study reports the missing trials", "[e2e][report]") {
  if (!fs::exists("/usr/bin/python3")) {
    WARN("no /usr/bin/python3: skipping");
    return;
  }
  const std::string dir = temp_dir("report-partial");
  const std::string study = write_file(dir, "s.toml", R"(seed = 21
trials = 6
[scenario]
robots = 3
time_limit_s = 20
[axes]
controller = ["vf", "vf-frontier"]
)");
  // one shard of two holds half of the trials
  REQUIRE(swarmex_cli("study --quiet " + study + " --shard 0/2 --out " + dir + "/half.h5").code == 0);
  const Outcome o = swarmex_cli("report " + dir + "/half.h5 --out " + dir + "/rep");
  INFO(o.output);
  REQUIRE(o.code == 0);
  CHECK_THAT(slurp(dir + "/rep/report.md"), Catch::Contains("6 of 12 planned trials are missing"));
  CHECK_THAT(slurp(dir + "/rep/report.md"), Catch::Contains("shard 0/2") && Catch::Contains("swarmex merge"));
  CHECK(swarmex_cli("report " + dir + "/nothing.h5 --out " + dir + "/rep2").code == 2);
}
