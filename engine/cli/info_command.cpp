// swarmex info: what a results file holds.

#include <spdlog/fmt/fmt.h>

#include <cmath>
#include <filesystem>

#include "engine/cli/commands.h"
#include "engine/error.h"
#include "engine/hdf5_io.h"

namespace swarmex::cli {
namespace {

std::string json_number(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : std::string("null");
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

int info(const std::string& path, bool json) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "", "no such file");
  std::string format;
  try {
    format = file_format(path);
  } catch (const std::exception&) {
    throw InputError(path, 0, "", "not an HDF5 file");
  }
  if (format != "swarmex-trial") {
    throw InputError(path, 0, "", "not a swarmex results file (format '" + format + "')");
  }
  const TrialInfo t = read_trial_info(path);
  const TrialSummary& s = t.summary;
  if (json) {
    fmt::print(
        "{{\"kind\": \"trial\", \"seed\": {}, \"digest\": {}, \"map\": {}, \"robots\": {}, "
        "\"controller\": {}, \"sharing\": {}, \"final_coverage\": {}, \"t50\": {}, \"t90\": {}, "
        "\"t99\": {}, \"rate40\": {}, \"settle_time\": {}, \"stop_time\": {}, \"stop_reason\": {}, "
        "\"collisions\": {}, \"stalled_ticks\": {}, \"messages\": {}, \"bytes\": {}, "
        "\"wall_seconds\": {}, \"real_time_factor\": {}, \"engine_version\": {}}}\n",
        t.seed, json_string(t.digest), json_string(t.map), t.robots, json_string(t.controller),
        json_string(t.sharing), json_number(s.final_coverage), json_number(s.t50_s),
        json_number(s.t90_s), json_number(s.t99_s), json_number(s.rate40),
        json_number(s.settle_time_s), json_number(s.stop_time_s), json_string(t.stop_reason),
        s.collisions, s.stalled_ticks, s.messages, s.bytes, json_number(t.wall_seconds),
        json_number(t.real_time_factor), json_string(t.engine_version));
    return kExitOk;
  }
  auto secs = [](double v) { return std::isfinite(v) ? fmt::format("{:.1f} s", v) : std::string("never"); };
  fmt::print("trial      {} robots on {}, {}, sharing {}\n", t.robots, t.map, t.controller, t.sharing);
  fmt::print("seed       {}\ndigest     {}\n", t.seed, t.digest);
  fmt::print("coverage   {:.2f}% final;  t50 {}  t90 {}  t99 {}\n", 100 * s.final_coverage,
             secs(s.t50_s), secs(s.t90_s), secs(s.t99_s));
  fmt::print("rate40     {:.3f} percentage points per second\n", s.rate40);
  fmt::print("stop       {} at {:.1f} s (settled: {})\n", t.stop_reason, s.stop_time_s, secs(s.settle_time_s));
  fmt::print("collisions {} ({} robot-ticks stalled)\n", s.collisions, s.stalled_ticks);
  fmt::print("sharing    {} messages, {} bytes\n", s.messages, s.bytes);
  fmt::print("wall       {:.3f} s ({:.0f}x real time), engine {}\n", t.wall_seconds,
             t.real_time_factor, t.engine_version);
  return kExitOk;
}

}  // namespace

Action add_info_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("info", "summarise a results file");
  cmd->add_option("file", *path, "a .h5 file written by swarmex")->required();
  cmd->add_flag("--json", *json, "one JSON object, for scripts");
  return [path, json] { return info(*path, *json); };
}

}  // namespace swarmex::cli
