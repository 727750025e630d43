// swarmex map: write a built-in or loaded map as a PNG (how scenarios/maps/
// was made), e.g. swarmex map caves --out caves.png

#include <spdlog/fmt/fmt.h>

#include "engine/atomic_file.h"
#include "engine/cli/commands.h"
#include "engine/png_io.h"
#include "engine/world.h"

namespace swarmex::cli {

Action add_map_command(CLI::App& app) {
  struct Options {
    std::string scenario;
    std::vector<std::string> sets;
    std::string out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("map", "write a scenario's ground-truth map as a PNG");
  cmd->add_option("scenario", o->scenario, "scenario TOML (default: the embedded default)");
  cmd->add_option("--set", o->sets, "override a scenario key, e.g. --set map=rooms")->allow_extra_args(false);
  cmd->add_option("--out", o->out, "PNG to write")->required();
  return [o] {
    const Spec spec = load_scenario(o->scenario, o->sets);
    const OccupancyGrid grid = load_map(spec);
    AtomicFile file(o->out);
    write_grid_png(file.temp_path(), grid);
    file.commit();
    fmt::print("{}: {} x {} cells at {} m\n", o->out, grid.geometry().width,
               grid.geometry().height, grid.geometry().resolution_m);
    return kExitOk;
  };
}

}  // namespace swarmex::cli
