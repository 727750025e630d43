#include "engine/scenario.h"

#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "engine/error.h"
#include "test_paths.h"
#include "test_support.h"

using namespace swarmex;

namespace {
// the InputError a scenario text raises
InputError error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  return test::input_error_of([&] { (void)parse_scenario(text, "s.toml", sets); });
}
}  // namespace

TEST_CASE("the default scenario is the study's caves run", "[scenario]") {
  const Spec s = parse_scenario("", "x");
  CHECK(s.map == "caves");
  CHECK(s.robots == 10);
  CHECK(s.controller_kind() == ControllerKind::vf_frontier);
  CHECK(s.sharing() == SharingMode::none);
  CHECK(s.period_ticks() == 4);
  CHECK(s.jitter_ticks() == 2);
  CHECK(s.limit_ticks() == 12000);
}

TEST_CASE("file keys, tables and --set overrides apply in order", "[scenario]") {
  const Spec s = parse_scenario(
      "map = \"rooms\"\nrobots = 5\n[sharing]\nmode = \"range\"\nrange_m = 1\n"
      "[stop]\nwhen_settled = false\n",
      "s.toml", {"robots=2", "world_size_m=[12, 8]", "controller=vf", "sensor.range_m=1.5"});
  CHECK(s.map == "rooms");
  CHECK(s.robots == 2);
  CHECK(s.sharing() == SharingMode::range);
  CHECK(s.sharing_range_m == 1.0);
  CHECK_FALSE(s.stop_when_settled);
  CHECK(s.world_width_m == 12.0);
  CHECK(s.world_height_m == 8.0);
  CHECK(s.controller == "vf");
  CHECK(s.sensor_range_m == 1.5);
  CHECK(s.where("robots").file == "--set robots=2");
  CHECK(s.where("map").line == 1);
}

TEST_CASE("the resolved TOML parses back to the same scenario", "[scenario]") {
  const Spec a = parse_scenario("map = \"square\"\nseed = 77\n[sensor]\nnoise_sigma_m = 0.01\n",
                                "a", {"time_limit_s=123.25"});
  const Spec b = parse_scenario(to_toml(a), "b");
  CHECK(to_toml(b) == to_toml(a));
  CHECK(b.seed == 77);
  CHECK(b.sensor_noise_sigma_m == 0.01);
  CHECK(b.time_limit_s == 123.25);
}

TEST_CASE("an unknown key names its line and the nearest valid key", "[scenario][bad-input]") {
  const InputError e = error_of("map = \"caves\"\n\nrobot = 5\n");
  CHECK(e.line() == 3);
  CHECK(e.key() == "robot");
  CHECK_THAT(e.what(), Catch::Contains("s.toml:3") && Catch::Contains("did you mean 'robots'"));
  const InputError t = error_of("[sharing]\nrange = 3\n");
  CHECK(t.key() == "sharing.range");
  CHECK_THAT(t.what(), Catch::Contains("sharing.range_m"));
  const InputError set = error_of("", {"sharing.mod=global"});
  CHECK_THAT(set.what(), Catch::Contains("--set sharing.mod=global") && Catch::Contains("sharing.mode"));
}

TEST_CASE("malformed TOML is reported with its line", "[scenario][bad-input]") {
  const InputError e = error_of("map = \"caves\"\nrobots = = 3\n");
  CHECK(e.line() == 2);
  CHECK_THAT(e.what(), Catch::Contains("malformed TOML"));
}

TEST_CASE("values of the wrong type or out of range are refused", "[scenario][bad-input]") {
  CHECK(error_of("robots = \"ten\"\n").key() == "robots");
  CHECK_THAT(error_of("robots = 0\n").what(), Catch::Contains("out of range"));
  CHECK_THAT(error_of("sensor.dropout = 1.5\n").what(), Catch::Contains("sensor.dropout"));
  CHECK_THAT(error_of("controller = \"wander\"\n").what(), Catch::Contains("vf-frontier"));
  CHECK_THAT(error_of("[stop]\nwhen_settled = 1\n").what(), Catch::Contains("true or false"));
  CHECK_THAT(error_of("time_limit_s = -5\n").what(), Catch::Contains("time_limit_s"));
  CHECK_THAT(error_of("world_size_m = [1, 2, 3]\n").what(), Catch::Contains("[width, height]"));
  CHECK_THAT(error_of("world_size_m = [2000, 10]\n").what(), Catch::Contains("at most 65534 cells a side"));
  CHECK(error_of("world_size_m = [2000, 10]\n").key() == "world_size_m");
}

TEST_CASE("impossible combinations are refused", "[scenario][bad-input]") {
  CHECK(error_of("[control]\njitter_s = 0.2\n").key() == "control.jitter_s");
  CHECK(error_of("[start]\nspacing_m = 0.1\n").key() == "start.spacing_m");
  CHECK(error_of("[start]\nx_m = 11\n").key() == "start.x_m");
  // a scatter's points may lie spacing_m apart on a diagonal, which the jitter can close by 2.8 x its size
  CHECK(error_of("[start]\nmode = \"scatter\"\nspacing_m = 0.17\n").key() == "start.spacing_m");
  CHECK_NOTHROW(parse_scenario("[start]\nspacing_m = 0.17\n", "test", {}));
  CHECK(error_of("[start]\nmode = \"scatter\"\nheight_m = 10\n").key() == "start.height_m");
  CHECK_NOTHROW(parse_scenario("[start]\nheight_m = 10\n", "test", {}));  // (the lattice ignores it)
  CHECK(error_of("time_limit_s = 1e7\n").key() == "time_limit_s");
  CHECK(error_of("[stop]\nsettle_window_s = 1e6\n").key() == "stop.settle_window_s");
  CHECK(error_of("[sensor]\nrange_m = 100\n").key() == "sensor.range_m");
  CHECK_THAT(error_of("", {"robots=3\nseed=5"}).what(), Catch::Contains("single value"));
  CHECK(error_of("[physics]\ntick_s = 0.3\n[control]\nperiod_s = 0.6\njitter_s = 0\n").key() ==
        "physics.tick_s");
}

TEST_CASE("docs/scenario.md documents every key", "[scenario][docs]") {
  std::ifstream in(test::source_dir() + "/docs/scenario.md");
  REQUIRE(in);
  std::stringstream doc;
  doc << in.rdbuf();
  for (const KeyInfo& k : scenario_keys()) {
    INFO(k.name);
    CHECK(doc.str().find("`" + k.name + "`") != std::string::npos);
  }
}

TEST_CASE("every shipped scenario file loads", "[scenario]") {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::source_dir() + "/scenarios")) {
    if (entry.path().extension() != ".toml") continue;
    INFO(entry.path().string());
    CHECK_NOTHROW(load_scenario(entry.path().string(), {}));
    ++files;
  }
  CHECK(files >= 6);
}
