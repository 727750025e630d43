#include "engine/cli/trial_output.h"

#include <spdlog/fmt/fmt.h>

#include <cmath>
#include <filesystem>
#include <optional>

#include "engine/atomic_file.h"
#include "engine/error.h"
#include "engine/hdf5_io.h"
#include "engine/render.h"
#include "engine/text.h"

namespace swarmex::cli {

void check_output(const std::string& path, const std::string& option) {
  if (path.empty()) return;
  if (std::filesystem::is_directory(path)) {
    throw InputError(option + " " + path, 0, "", "is a directory: give a file name");
  }
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  if (!std::filesystem::is_directory(dir)) {
    throw InputError(option + " " + path, 0, "", "directory " + dir.string() + " does not exist");
  }
}

void write_trial_outputs(const World& world, std::uint64_t seed, const TrialResult& result,
                         const std::string& out, const std::string& png, double wall_seconds,
                         int threads, const std::string& command) {
  // both are written before either is moved into place: all or nothing
  std::optional<AtomicFile> h5_file, png_file;
  if (!out.empty()) {
    h5_file.emplace(out);
    write_trial_file(h5_file->temp_path(), world, seed, result,
                     make_provenance(wall_seconds, threads, command));
  }
  if (!png.empty()) {
    png_file.emplace(png);
    render_trial_png(png_file->temp_path(), world, result);
  }
  if (h5_file) h5_file->commit();
  if (png_file) png_file->commit();
}

void print_summary_line(const World& world, std::uint64_t seed, const TrialResult& result,
                        double wall) {
  const TrialSummary& s = result.summary;
  const Spec& spec = world.spec;
  fmt::print(
      "{} {} robots {} sharing={} seed={}: coverage {:.1f}%  t90 {}  rate40 {:.3f} pp/s  "
      "stop {} at {:.1f} s  collisions {}  digest {}  wall {:.3f} s  {}x real time\n",
      world.map_label, spec.robots, spec.controller, spec.sharing_mode, seed,
      100.0 * s.final_coverage,
      std::isnan(s.t90_s) ? std::string("-") : fmt::format("{:.1f} s", s.t90_s), s.rate40,
      to_string(s.stop_reason), s.stop_time_s, s.collisions, digest_hex(s.digest), wall,
      real_time_text(wall > 0 ? s.stop_time_s / wall : 0.0));
}

}  // namespace swarmex::cli
