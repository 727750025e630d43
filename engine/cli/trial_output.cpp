#include "engine/cli/trial_output.h"

#include <spdlog/fmt/fmt.h>

#include <cmath>
#include <filesystem>

#include "engine/atomic_file.h"
#include "engine/error.h"
#include "engine/hdf5_io.h"
#include "engine/render.h"

namespace swarmex::cli {

void check_output(const std::string& path, const std::string& option) {
  if (path.empty()) return;
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  if (!std::filesystem::is_directory(dir)) {
    throw InputError(option + " " + path, 0, "", "directory " + dir.string() + " does not exist");
  }
}

void write_trial_outputs(const World& world, std::uint64_t seed, const TrialResult& result,
                         const std::string& out, const std::string& png, double wall_seconds,
                         int threads, const std::string& command) {
  if (!out.empty()) {
    AtomicFile file(out);
    write_trial_file(file.temp_path(), world, seed, result,
                     make_provenance(wall_seconds, threads, command));
    file.commit();
  }
  if (!png.empty()) {
    AtomicFile file(png);
    render_trial_png(file.temp_path(), world, result);
    file.commit();
  }
}

void print_summary_line(const World& world, std::uint64_t seed, const TrialResult& result,
                        double wall) {
  const TrialSummary& s = result.summary;
  const Spec& spec = world.spec;
  fmt::print(
      "{} {} robots {} sharing={} seed={}: coverage {:.1f}%  t90 {}  rate40 {:.3f} pp/s  "
      "stop {} at {:.1f} s  collisions {}  digest {}  wall {:.3f} s  {:.0f}x real time\n",
      world.map_label, spec.robots, spec.controller, spec.sharing_mode, seed,
      100.0 * s.final_coverage,
      std::isnan(s.t90_s) ? std::string("-") : fmt::format("{:.1f} s", s.t90_s), s.rate40,
      to_string(s.stop_reason), s.stop_time_s, s.collisions, digest_hex(s.digest), wall,
      wall > 0 ? s.stop_time_s / wall : 0.0);
}

}  // namespace swarmex::cli
