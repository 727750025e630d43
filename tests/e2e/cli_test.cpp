// End-to-end: run the swarmex binary on real scenario files and read the
// HDF5 it writes back.

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include "engine/h5.h"
#include "engine/scenario.h"
#include "cli_helpers.h"

using namespace swarmex;
using swarmex::test::Outcome;
using swarmex::test::swarmex_cli;
using swarmex::test::write_file;
namespace fs = std::filesystem;

namespace {

std::string scenario(const std::string& name) { return test::source_dir() + "/scenarios/" + name; }

// files in dir other than the inputs the test made
int outputs_in(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto ext = e.path().extension();
    n += ext != ".toml" && e.path().filename() != "corrupt.png";
  }
  return n;
}

std::string digest_in(const std::string& output) {
  std::smatch m;
  REQUIRE(std::regex_search(output, m, std::regex("digest (0x[0-9a-f]{16})")));
  return m[1];
}

}  // namespace

TEST_CASE("swarmex run writes an HDF5 file that reads back whole", "[e2e]") {
  const std::string dir = test::temp_dir("e2e-run");
  const std::string h5 = dir + "/trial.h5", png = dir + "/trial.png";
  const Outcome o = swarmex_cli("run " + scenario("rooms-vf-frontier.toml") +
                                " --set time_limit_s=30 --seed 4 --quiet --out " + h5 + " --png " + png);
  INFO(o.output);
  REQUIRE(o.code == 0);
  REQUIRE(fs::exists(h5));
  REQUIRE(fs::file_size(png) > 1000);
  CHECK_THAT(o.output, Catch::Contains("rooms 10 robots vf-frontier"));

  h5::Handle f = h5::open_file(h5);
  CHECK(h5::attr_string(f.id(), "format") == "swarmex-trial");
  CHECK(h5::attr_uint(f.id(), "seed") == 4);
  CHECK(h5::attr_string(f.id(), "digest") == digest_in(o.output));
  const Spec stored = parse_scenario(h5::read_string(f.id(), "scenario"), "stored");
  CHECK(stored.map == "rooms");
  CHECK(stored.time_limit_s == 30.0);
  CHECK(stored.seed == 4);
  h5::Handle cov = h5::open_group(f.id(), "coverage");
  const auto c = h5::read_array<double>(cov.id(), "coverage");
  const auto t = h5::read_array<double>(cov.id(), "time_s");
  REQUIRE(c.size() == t.size());
  h5::Handle sum = h5::open_group(f.id(), "summary");
  CHECK(c.back() == h5::attr_double(sum.id(), "final_coverage"));
  CHECK(t.back() == h5::attr_double(sum.id(), "stop_time_s"));
  h5::Handle tr = h5::open_group(f.id(), "trace");
  const auto tick = h5::read_array<std::int64_t>(tr.id(), "tick");
  const auto robot = h5::read_array<std::int32_t>(tr.id(), "robot");
  const auto x = h5::read_array<double>(tr.id(), "x");
  REQUIRE(tick.size() == robot.size());
  REQUIRE(tick.size() == x.size());
  CHECK(tick.size() >= 10 * 100);  // every robot's control steps over 30 s
  for (std::size_t k = 1; k < tick.size(); ++k) {
    REQUIRE((tick[k] > tick[k - 1] || (tick[k] == tick[k - 1] && robot[k] > robot[k - 1])));
  }
  h5::Handle map = h5::open_group(f.id(), "map");
  std::vector<hsize_t> dims;
  const auto gt = h5::read_array<std::uint8_t>(map.id(), "ground_truth", &dims);
  CHECK(dims == std::vector<hsize_t>{500, 500});
  // the rooms map's doorways: openings in free ground, counts that add up
  h5::Handle doors = h5::open_group(f.id(), "doorways");
  const auto x0 = h5::read_array<double>(doors.id(), "x0"), y0 = h5::read_array<double>(doors.id(), "y0");
  const auto x1 = h5::read_array<double>(doors.id(), "x1"), y1 = h5::read_array<double>(doors.id(), "y1");
  const auto ticks = h5::read_array<std::int64_t>(doors.id(), "ticks");
  const auto crossings = h5::read_array<std::int64_t>(doors.id(), "crossings");
  REQUIRE(x0.size() == static_cast<std::size_t>(h5::attr_int(sum.id(), "doorways")));
  REQUIRE(x0.size() >= 8);
  REQUIRE(ticks.size() == x0.size());
  std::int64_t all_ticks = 0, all_crossings = 0;
  for (std::size_t d = 0; d < x0.size(); ++d) {
    const auto mx = static_cast<std::size_t>((x0[d] + x1[d]) / 0.04), my = static_cast<std::size_t>((y0[d] + y1[d]) / 0.04);
    CHECK(gt[my * 500 + mx] == 0);  // (row 0 is the bottom)
    all_ticks += ticks[d];
    all_crossings += crossings[d];
  }
  CHECK(all_ticks == h5::attr_int(sum.id(), "door_ticks"));
  CHECK(all_crossings == h5::attr_int(sum.id(), "door_crossings"));
  CHECK(h5::attr_double(doors.id(), "radius_m") == 0.5);

  const Outcome info = swarmex_cli("info --json " + h5);
  REQUIRE(info.code == 0);
  for (const char* key : {"\"seed\": 4", "\"map\": \"rooms\"", "\"robots\": 10",
                          "\"controller\": \"vf-frontier\"", "\"sharing\": \"none\"",
                          "\"final_coverage\"", "\"t90\"", "\"rate40\"", "\"stop_reason\"",
                          "\"collisions\"", "\"control_steps\"", "\"door_crossings\"", "\"doorways_half\"",
                          "\"wall_seconds\""}) {
    CHECK_THAT(info.output, Catch::Contains(key));
  }
  CHECK_THAT(info.output, Catch::Contains(digest_in(o.output)));
  const Outcome text = swarmex_cli("info " + h5);
  CHECK(text.code == 0);
  CHECK_THAT(text.output, Catch::Contains("coverage"));
  CHECK_THAT(text.output, Catch::Contains("passages"));

  // a trial file of an earlier build, without the doorway counts, reads them as 0
  const std::string old = dir + "/earlier.h5";
  fs::copy_file(h5, old);
  {
    h5::Handle file(H5Fopen(old.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    h5::Handle g = h5::open_group(file.id(), "summary");
    for (const char* a : {"doorways", "door_ticks", "door_stalls", "door_crossings"}) REQUIRE(H5Adelete(g.id(), a) >= 0);
  }
  const Outcome earlier = swarmex_cli("info --json " + old);
  CHECK(earlier.code == 0);
  CHECK_THAT(earlier.output, Catch::Contains("\"door_ticks\": 0,"));
  CHECK_THAT(earlier.output, Catch::Contains(digest_in(o.output)));
}

TEST_CASE("the embedded default runs, and --threads does not change the digest", "[e2e]") {
  const Outcome one = swarmex_cli("run --quiet --threads 1 --set time_limit_s=20");
  const Outcome two = swarmex_cli("run --quiet --threads 2 --set time_limit_s=20");
  const Outcome eight = swarmex_cli("run --quiet --threads 8 --set time_limit_s=20");
  REQUIRE(one.code == 0);
  CHECK_THAT(one.output, Catch::Contains("caves 10 robots vf-frontier sharing=none"));
  CHECK(digest_in(one.output) == digest_in(two.output));
  CHECK(digest_in(one.output) == digest_in(eight.output));
}

TEST_CASE("every shipped scenario runs from the command line", "[e2e]") {
  for (const char* s : {"square-vf.toml", "square-vf-frontier.toml", "rooms-vf.toml",
                        "caves-vf.toml", "caves-vf-frontier.toml"}) {
    const Outcome o = swarmex_cli(std::string("run --quiet --set time_limit_s=5 ") + scenario(s));
    INFO(s << ": " << o.output);
    CHECK(o.code == 0);
  }
}

TEST_CASE("a Stage bitmap runs as a map", "[e2e][stage]") {
  const std::string stage = test::stage_maps_dir();
  if (stage.empty()) {
    WARN("../shared/maps/stage is absent: skipping");
    return;
  }
  const Outcome o = swarmex_cli("run --quiet --set map=" + stage + "/cave.png --set time_limit_s=10");
  INFO(o.output);
  CHECK(o.code == 0);
  CHECK_THAT(o.output, Catch::Contains("cave 10 robots"));
}

TEST_CASE("bad input: exit 2, file, line and key named, nothing written", "[e2e][bad-input]") {
  const std::string dir = test::temp_dir("e2e-bad");
  const std::string out = " --out " + dir + "/out.h5 --png " + dir + "/out.png";
  std::ofstream(dir + "/corrupt.png") << "\x89PNG\r\n\x1a\nbroken";
  struct Case {
    const char* what;
    std::string toml;
    std::string extra;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"malformed TOML", "map = \"caves\"\nrobots = [\n", "", {"bad.toml:2", "malformed TOML"}},
      {"unknown key", "robots = 3\n[sharing]\nmod = \"range\"\n", "",
       {"bad.toml:3", "sharing.mod", "did you mean 'sharing.mode'"}},
      {"value out of range", "\n\nrobots = -4\n", "", {"bad.toml:3", "robots", "out of range"}},
      {"wrong type", "time_limit_s = \"long\"\n", "", {"bad.toml:1", "time_limit_s", "number"}},
      {"unknown controller", "controller = \"wander\"\n", "", {"bad.toml:1", "controller"}},
      {"missing map", "map = \"nowhere.png\"\n", "", {"bad.toml:1", "'map'", "nowhere.png"}},
      {"corrupt map", "map = \"corrupt.png\"\n", "", {"bad.toml:1", "'map'", "cannot read map"}},
      {"swarm that does not fit", "robots = 5000\n", "", {"bad.toml:1", "'robots'", "start area holds only"}},
      {"scattered swarm that does not fit", "robots = 300\n[start]\nmode = \"scatter\"\nwidth_m = 2\nheight_m = 2\n", "",
       {"bad.toml:1", "'robots'", "start area holds only", "found no place"}},
      {"start area past the edge", "[start]\nmode = \"scatter\"\nwidth_m = 12\n", "",
       {"bad.toml:3", "start.width_m", "right edge"}},
      {"unknown start mode", "[start]\nmode = \"random\"\n", "", {"bad.toml:2", "start.mode", "scatter"}},
      {"bad override", "", " --set robots", {"--set robots", "key=value"}},
      {"impossible override", "", " --set sharing.range_m=0", {"sharing.range_m", "out of range"}},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    const std::string file = write_file(dir, "bad.toml", c.toml);
    const Outcome o = swarmex_cli("run --quiet " + file + c.extra + out);
    INFO(o.output);
    CHECK(o.code == 2);
    for (const std::string& e : c.expect) CHECK_THAT(o.output, Catch::Contains(e));
    CHECK(outputs_in(dir) == 0);
  }
  const Outcome missing = swarmex_cli("run " + dir + "/absent.toml");
  CHECK(missing.code == 2);
  CHECK_THAT(missing.output, Catch::Contains("absent.toml"));
  const Outcome no_dir = swarmex_cli("run --quiet --set time_limit_s=1 --out " + dir + "/no/such/dir/x.h5");
  CHECK(no_dir.code == 2);
  // an image that cannot be written leaves no trial file either
  fs::create_directories(dir + "/adir");
  const Outcome png_dir = swarmex_cli("run --quiet --set time_limit_s=1 --out " + dir + "/o.h5 --png " + dir + "/adir");
  CHECK(png_dir.code == 2);
  CHECK_FALSE(fs::exists(dir + "/o.h5"));
  fs::remove(dir + "/adir");
  const Outcome big_seed = swarmex_cli("run --quiet --seed 99999999999999999999");
  CHECK(big_seed.code == 2);
  CHECK_THAT(big_seed.output, Catch::Contains("--seed"));
  const Outcome not_h5 = swarmex_cli("info " + dir + "/corrupt.png");
  CHECK(not_h5.code == 2);
  const Outcome bad_flag = swarmex_cli("run --frobnicate");
  CHECK(bad_flag.code == 2);
}

TEST_CASE("two runs of one trial differ only under /provenance, and h5py reads the file", "[e2e]") {
  const std::string dir = test::temp_dir("e2e-diff");
  const std::string common = "run --quiet --set time_limit_s=15 --set sharing.mode=range --out ";
  REQUIRE(swarmex_cli(common + dir + "/a.h5 --threads 1").code == 0);
  REQUIRE(swarmex_cli(common + dir + "/b.h5 --threads 8").code == 0);
  CHECK(test::same_outside_provenance(dir + "/a.h5", dir + "/b.h5"));
  if (!fs::exists("/usr/bin/python3")) {
    WARN("no /usr/bin/python3: skipping the h5py check");
    return;
  }
  const std::string py =
      "/usr/bin/python3 -c \"import h5py; f = h5py.File('" + dir + "/a.h5', 'r'); "
      "assert f.attrs['format'] == 'swarmex-trial'; "
      "assert 'sharing' in f['scenario'].asstr()[()]; "
      "c = f['coverage/coverage'][:]; assert c[-1] == f['summary'].attrs['final_coverage']; "
      "print('ok', len(c))\" 2>&1";
  FILE* p = popen(py.c_str(), "r");
  char buf[256] = {0};
  const bool got = std::fgets(buf, sizeof buf, p) != nullptr;
  pclose(p);
  CHECK(got);
  CHECK_THAT(std::string(buf), Catch::StartsWith("ok 301"));
}
