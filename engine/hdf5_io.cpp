#include "engine/hdf5_io.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>

#include "engine/h5.h"

namespace swarmex {

Provenance make_provenance(double wall_seconds, int threads, const std::string& command) {
  Provenance p;
  p.wall_seconds = wall_seconds;
  p.threads = threads;
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  p.host = host;
  const std::time_t now = std::time(nullptr);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  p.created = when;
  p.command = command;
  return p;
}

std::string digest_hex(std::uint64_t digest) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(digest));
  return buf;
}

void write_trial_file(const std::string& path, const World& world, std::uint64_t seed,
                      const TrialResult& r, const Provenance& prov) {
  using h5::Handle;
  const Spec& spec = world.spec;
  const TrialSummary& s = r.summary;
  Handle file = h5::create_file(path);
  const hid_t root = file.id();
  h5::set_attr(root, "format", std::string("swarmex-trial"));
  h5::set_attr(root, "format_version", std::int64_t{1});
  h5::set_attr(root, "engine_version", std::string(SWARMEX_VERSION));
  h5::set_attr(root, "seed", seed);
  h5::set_attr(root, "digest", digest_hex(s.digest));
  h5::set_attr(root, "map", world.map_label);
  h5::set_attr(root, "robots", spec.robots);
  h5::set_attr(root, "controller", spec.controller);
  h5::set_attr(root, "sharing", spec.sharing_mode);
  h5::write_string(root, "scenario", to_toml(spec));

  {
    Handle g = h5::create_group(root, "summary");
    for (const SummaryReal& f : kSummaryReals) h5::set_attr(g.id(), f.name, s.*f.field);
    for (const SummaryCount& f : kSummaryCounts) h5::set_attr(g.id(), f.name, s.*f.field);
    h5::set_attr(g.id(), "stop_reason", std::string(to_string(s.stop_reason)));
    h5::set_attr(g.id(), "reachable_cells", world.reachable_free);
    h5::set_attr(g.id(), "q_wall", world.forces.q_wall);
    h5::set_attr(g.id(), "q_frontier", world.forces.q_frontier);
  }
  {
    Handle g = h5::create_group(root, "coverage");
    std::vector<double> time(r.coverage.size());
    for (std::size_t k = 0; k < time.size(); ++k) time[k] = static_cast<double>(k) * r.tick_s;
    h5::write_array(g.id(), "time_s", {time.size()}, time.data());
    h5::write_array(g.id(), "coverage", {r.coverage.size()}, r.coverage.data());
  }
  {
    Handle g = h5::create_group(root, "trace");
    const Trace& t = r.trace;
    const hsize_t rows = t.tick.size();
    h5::write_array(g.id(), "tick", {rows}, t.tick.data());
    h5::write_array(g.id(), "robot", {rows}, t.robot.data());
    h5::write_array(g.id(), "x", {rows}, t.x.data());
    h5::write_array(g.id(), "y", {rows}, t.y.data());
    h5::write_array(g.id(), "theta", {rows}, t.theta.data());
    h5::write_array(g.id(), "v", {rows}, t.v.data());
    h5::write_array(g.id(), "w", {rows}, t.w.data());
  }
  {
    Handle g = h5::create_group(root, "map");
    const GridGeometry& geo = world.grid.geometry();
    const std::vector<hsize_t> dims{static_cast<hsize_t>(geo.height), static_cast<hsize_t>(geo.width)};
    h5::set_attr(g.id(), "resolution_m", geo.resolution_m);
    h5::write_array(g.id(), "ground_truth", dims, world.grid.cells().data());
    h5::write_array(g.id(), "reachable", dims, world.reachable.data());
    h5::write_array(g.id(), "combined", dims, r.combined_map.data());
  }
  {
    Handle g = h5::create_group(root, "robots");
    std::vector<double> x, y, th;
    for (const Pose& p : r.final_poses) {
      x.push_back(p.x);
      y.push_back(p.y);
      th.push_back(p.theta);
    }
    h5::write_array(g.id(), "final_x", {x.size()}, x.data());
    h5::write_array(g.id(), "final_y", {y.size()}, y.data());
    h5::write_array(g.id(), "final_theta", {th.size()}, th.data());
    h5::write_array(g.id(), "collisions", {r.robot_collisions.size()}, r.robot_collisions.data());
  }
  {
    // each doorway's opening and counts (empty when the map has none known)
    Handle g = h5::create_group(root, "doorways");
    h5::set_attr(g.id(), "radius_m", spec.doorway_radius_m);
    const std::vector<Doorway>& doors = world.doorways.doors();
    const hsize_t nd = doors.size();
    std::vector<double> x0, y0, x1, y1;
    std::vector<std::int64_t> ticks, stalls, crossings;
    for (std::size_t d = 0; d < doors.size(); ++d) {
      x0.push_back(doors[d].x0);
      y0.push_back(doors[d].y0);
      x1.push_back(doors[d].x1);
      y1.push_back(doors[d].y1);
      ticks.push_back(r.doorway_counts[d].ticks);
      stalls.push_back(r.doorway_counts[d].stalls);
      crossings.push_back(r.doorway_counts[d].crossings);
    }
    h5::write_array(g.id(), "x0", {nd}, x0.data());
    h5::write_array(g.id(), "y0", {nd}, y0.data());
    h5::write_array(g.id(), "x1", {nd}, x1.data());
    h5::write_array(g.id(), "y1", {nd}, y1.data());
    h5::write_array(g.id(), "ticks", {nd}, ticks.data());
    h5::write_array(g.id(), "stalls", {nd}, stalls.data());
    h5::write_array(g.id(), "crossings", {nd}, crossings.data());
  }
  {
    Handle g = h5::create_group(root, "provenance");
    h5::set_attr(g.id(), "wall_seconds", prov.wall_seconds);
    h5::set_attr(g.id(), "real_time_factor",
                 prov.wall_seconds > 0 ? s.stop_time_s / prov.wall_seconds : 0.0);
    h5::set_attr(g.id(), "threads", std::int64_t{prov.threads});
    h5::set_attr(g.id(), "host", prov.host);
    h5::set_attr(g.id(), "created", prov.created);
    h5::set_attr(g.id(), "command", prov.command);
  }
}

std::string file_format(const std::string& path) {
  h5::Handle file = h5::open_file(path);
  if (!h5::has_attr(file.id(), "format")) return "";
  return h5::attr_string(file.id(), "format");
}

TrialInfo read_trial_info(const std::string& path) {
  h5::Handle file = h5::open_file(path);
  const hid_t root = file.id();
  TrialInfo info;
  info.seed = h5::attr_uint(root, "seed");
  info.digest = h5::attr_string(root, "digest");
  info.map = h5::attr_string(root, "map");
  info.robots = h5::attr_int(root, "robots");
  info.controller = h5::attr_string(root, "controller");
  info.sharing = h5::attr_string(root, "sharing");
  info.engine_version = h5::attr_string(root, "engine_version");
  h5::Handle g = h5::open_group(root, "summary");
  TrialSummary& s = info.summary;
  for (const SummaryReal& f : kSummaryReals) s.*f.field = h5::attr_double(g.id(), f.name);
  for (std::size_t k = 0; k < std::size(kSummaryCounts); ++k) {
    const SummaryCount& f = kSummaryCounts[k];
    // (a later count absent from an earlier build's file reads 0)
    s.*f.field = k < kFirstLaterCount || h5::has_attr(g.id(), f.name) ? h5::attr_int(g.id(), f.name) : 0;
  }
  info.stop_reason = h5::attr_string(g.id(), "stop_reason");
  h5::Handle p = h5::open_group(root, "provenance");
  info.wall_seconds = h5::attr_double(p.id(), "wall_seconds");
  info.real_time_factor = h5::attr_double(p.id(), "real_time_factor");
  return info;
}

}  // namespace swarmex
