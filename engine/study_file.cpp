#include "engine/study_file.h"

#include <xxhash.h>

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "engine/h5.h"

namespace swarmex {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string group_name(int c, std::size_t count) {
  std::string digits = std::to_string(c);
  const std::size_t width = std::max<std::size_t>(3, std::to_string(count ? count - 1 : 0).size());
  return std::string(width - std::min(width, digits.size()), '0') + digits;
}

std::string join_lines(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a < s.size()) {
    const std::size_t b = s.find('\n', a);
    out.push_back(s.substr(a, b - a));
    a = b == std::string::npos ? s.size() : b + 1;
  }
  return out;
}

}  // namespace

struct StudyFileWriter::Impl {
  StudyPlan plan;
  Provenance provenance;
  h5::Handle file;
  struct Sets {
    h5::Handle done, seed, digest, stop_reason, coverage;
    std::vector<h5::Handle> reals;   // kSummaryReals order
    std::vector<h5::Handle> counts;  // kSummaryCounts order
  };
  std::vector<Sets> sets;
  std::vector<double> wall;  // (configs x trials)
};

StudyFileWriter::StudyFileWriter(const std::string& path, const StudyPlan& plan,
                                 const std::vector<const OccupancyGrid*>& maps,
                                 const Provenance& provenance)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.plan = plan;
  m.provenance = provenance;
  m.file = h5::create_file(path);
  const hid_t root = m.file.id();
  const auto T = static_cast<hsize_t>(plan.trials);
  h5::set_attr(root, "format", std::string("swarmex-study"));
  h5::set_attr(root, "format_version", std::int64_t{1});
  h5::set_attr(root, "engine_version", plan.engine_version);
  h5::set_attr(root, "study_seed", plan.study_seed);
  h5::set_attr(root, "trials", static_cast<std::int64_t>(plan.trials));
  h5::set_attr(root, "configs", static_cast<std::int64_t>(plan.configs.size()));
  h5::write_string(root, "study", plan.study_text);
  h5::write_string(root, "axes", join_lines(plan.axis_names));

  // maps, one dataset per distinct ground truth
  h5::Handle maps_group = h5::create_group(root, "maps");
  std::map<std::uint64_t, int> map_of_hash;
  std::vector<int> map_index(plan.configs.size());
  for (std::size_t c = 0; c < plan.configs.size(); ++c) {
    if (maps.empty() || maps[c] == nullptr) {  // a snapshot without maps
      map_index[c] = -1;
      continue;
    }
    const OccupancyGrid& g = *maps[c];
    const GridGeometry& geo = g.geometry();
    std::uint64_t h = XXH3_64bits(g.cells().data(), g.cells().size());
    h ^= XXH3_64bits(&geo.width, sizeof geo.width) * 31 + XXH3_64bits(&geo.resolution_m, sizeof(double));
    auto it = map_of_hash.find(h);
    if (it == map_of_hash.end()) {
      const int k = static_cast<int>(map_of_hash.size());
      it = map_of_hash.emplace(h, k).first;
      const std::string name = group_name(k, plan.configs.size());
      h5::write_array(maps_group.id(), name,
                      {static_cast<hsize_t>(geo.height), static_cast<hsize_t>(geo.width)},
                      g.cells().data());
      h5::Handle d = h5::open_dataset(maps_group.id(), name);
      h5::set_attr(d.id(), "resolution_m", geo.resolution_m);
    }
    map_index[c] = it->second;
  }

  h5::Handle configs = h5::create_group(root, "configs");
  for (const PlannedConfig& c : plan.configs) {
    const std::string name = group_name(c.id, plan.configs.size());
    h5::Handle g = h5::create_group(configs.id(), name);
    h5::set_attr(g.id(), "id", static_cast<std::int64_t>(c.id));
    h5::set_attr(g.id(), "label", c.label);
    h5::set_attr(g.id(), "map_label", c.map_label);
    h5::set_attr(g.id(), "trials_planned", static_cast<std::int64_t>(plan.trials));
    h5::set_attr(g.id(), "seconds", static_cast<std::int64_t>(c.seconds));
    for (const auto& [k, v] : c.settings) h5::set_attr(g.id(), "axis:" + k, v);
    h5::write_string(g.id(), "scenario", c.scenario);
    if (map_index[c.id] >= 0) {
      h5::hard_link(root, "/maps/" + group_name(map_index[c.id], plan.configs.size()),
                    "/configs/" + name + "/map");
    }
    Impl::Sets s;
    s.done = h5::create_dataset<std::uint8_t>(g.id(), "done", {T}, 4096, 0);
    s.seed = h5::create_dataset<std::uint64_t>(g.id(), "seed", {T}, 4096, 0);
    s.digest = h5::create_dataset<std::uint64_t>(g.id(), "digest", {T}, 4096, 0);
    s.stop_reason = h5::create_dataset<std::int32_t>(g.id(), "stop_reason", {T}, 4096, -1);
    for (const SummaryReal& f : kSummaryReals) s.reals.push_back(h5::create_dataset<double>(g.id(), f.name, {T}, 4096, kNaN));
    for (const SummaryCount& f : kSummaryCounts) s.counts.push_back(h5::create_dataset<std::int64_t>(g.id(), f.name, {T}, 4096, 0));
    s.coverage = h5::create_dataset<double>(g.id(), "coverage", {T, static_cast<hsize_t>(c.seconds)},
                                            std::max<hsize_t>(1, 65536 / c.seconds), kNaN);
    // every trial's seed is known up front
    std::vector<std::uint64_t> seeds(T);
    for (hsize_t t = 0; t < T; ++t) seeds[t] = trial_seed(plan.study_seed, c.id, static_cast<int>(t));
    h5::write_rows(s.seed.id(), 0, T, seeds.data());
    m.sets.push_back(std::move(s));
  }
  m.wall.assign(plan.configs.size() * plan.trials, kNaN);
}

StudyFileWriter::~StudyFileWriter() = default;

void StudyFileWriter::write(const TrialRecord& r) {
  Impl::Sets& s = impl_->sets.at(static_cast<std::size_t>(r.config));
  const auto row = static_cast<hsize_t>(r.trial);
  const std::uint8_t done = 1;
  h5::write_rows(s.done.id(), row, 1, &done);
  h5::write_rows(s.digest.id(), row, 1, &r.summary.digest);
  const auto reason = static_cast<std::int32_t>(r.summary.stop_reason);
  h5::write_rows(s.stop_reason.id(), row, 1, &reason);
  for (std::size_t k = 0; k < s.reals.size(); ++k) {
    h5::write_rows(s.reals[k].id(), row, 1, &(r.summary.*kSummaryReals[k].field));
  }
  for (std::size_t k = 0; k < s.counts.size(); ++k) {
    h5::write_rows(s.counts[k].id(), row, 1, &(r.summary.*kSummaryCounts[k].field));
  }
  h5::write_rows(s.coverage.id(), row, 1, r.coverage.data());
  impl_->wall[static_cast<std::size_t>(r.config) * impl_->plan.trials + r.trial] = r.wall_seconds;
}

void StudyFileWriter::flush() {
  if (H5Fflush(impl_->file.id(), H5F_SCOPE_GLOBAL) < 0) throw std::runtime_error("cannot write the study file");
}

void StudyFileWriter::close(double wall_seconds) {
  Impl& m = *impl_;
  m.provenance.wall_seconds = wall_seconds;
  h5::Handle g = h5::create_group(m.file.id(), "provenance");
  h5::set_attr(g.id(), "host", m.provenance.host);
  h5::set_attr(g.id(), "created", m.provenance.created);
  h5::set_attr(g.id(), "command", m.provenance.command);
  h5::set_attr(g.id(), "threads", static_cast<std::int64_t>(m.provenance.threads));
  h5::set_attr(g.id(), "wall_seconds", m.provenance.wall_seconds);
  h5::set_attr(g.id(), "shard", m.plan.shard.text());
  h5::write_array(g.id(), "trial_wall_seconds",
                  {static_cast<hsize_t>(m.plan.configs.size()), static_cast<hsize_t>(m.plan.trials)},
                  m.wall.data());
  m.sets.clear();
  flush();
  if (H5Fclose(m.file.release()) < 0) throw std::runtime_error("cannot write the study file");
}

StudyData read_study_file(const std::string& path) {
  h5::Handle file = h5::open_file(path);
  const hid_t root = file.id();
  if (H5Aexists(root, "format") <= 0 || h5::attr_string(root, "format") != "swarmex-study") {
    throw std::runtime_error(path + " is not a swarmex study file");
  }
  StudyData d;
  StudyPlan& p = d.plan;
  p.engine_version = h5::attr_string(root, "engine_version");
  p.study_seed = h5::attr_uint(root, "study_seed");
  p.trials = static_cast<int>(h5::attr_int(root, "trials"));
  p.study_text = h5::read_string(root, "study");
  p.axis_names = split_lines(h5::read_string(root, "axes"));
  std::vector<double> wall;
  if (h5::exists(root, "provenance")) {
    h5::Handle g = h5::open_group(root, "provenance");
    p.shard = parse_shard(h5::attr_string(g.id(), "shard"));
    d.host = h5::attr_string(g.id(), "host");
    d.created = h5::attr_string(g.id(), "created");
    d.command = h5::attr_string(g.id(), "command");
    wall = h5::read_array<double>(g.id(), "trial_wall_seconds");
  }
  const auto count = static_cast<std::size_t>(h5::attr_int(root, "configs"));
  h5::Handle configs = h5::open_group(root, "configs");
  for (std::size_t c = 0; c < count; ++c) {
    h5::Handle g = h5::open_group(configs.id(), group_name(static_cast<int>(c), count));
    PlannedConfig pc;
    pc.id = static_cast<int>(h5::attr_int(g.id(), "id"));
    pc.label = h5::attr_string(g.id(), "label");
    pc.map_label = h5::attr_string(g.id(), "map_label");
    pc.seconds = static_cast<int>(h5::attr_int(g.id(), "seconds"));
    pc.scenario = h5::read_string(g.id(), "scenario");
    for (const std::string& a : h5::attribute_names(g.id())) {
      if (a.rfind("axis:", 0) == 0) pc.settings.emplace_back(a.substr(5), h5::attr_string(g.id(), a));
    }
    const auto done = h5::read_array<std::uint8_t>(g.id(), "done");
    const auto seed = h5::read_array<std::uint64_t>(g.id(), "seed");
    const auto digest = h5::read_array<std::uint64_t>(g.id(), "digest");
    const auto reason = h5::read_array<std::int32_t>(g.id(), "stop_reason");
    std::vector<std::vector<double>> floats;
    std::vector<std::vector<std::int64_t>> ints;
    for (const SummaryReal& f : kSummaryReals) floats.push_back(h5::read_array<double>(g.id(), f.name));
    for (std::size_t k = 0; k < std::size(kSummaryCounts); ++k) {
      // (a later count absent from an earlier build's file reads 0)
      const char* name = kSummaryCounts[k].name;
      ints.push_back(k < kFirstLaterCount || h5::exists(g.id(), name) ? h5::read_array<std::int64_t>(g.id(), name)
                                                                      : std::vector<std::int64_t>(p.trials, 0));
    }
    const auto coverage = h5::read_array<double>(g.id(), "coverage");
    for (int t = 0; t < p.trials; ++t) {
      if (!done[t]) continue;
      TrialRecord r;
      r.config = pc.id;
      r.trial = t;
      r.seed = seed[t];
      r.summary.digest = digest[t];
      r.summary.stop_reason = static_cast<StopReason>(reason[t]);
      for (std::size_t k = 0; k < floats.size(); ++k) r.summary.*kSummaryReals[k].field = floats[k][t];
      for (std::size_t k = 0; k < ints.size(); ++k) r.summary.*kSummaryCounts[k].field = ints[k][t];
      r.coverage.assign(coverage.begin() + static_cast<std::ptrdiff_t>(t) * pc.seconds,
                        coverage.begin() + static_cast<std::ptrdiff_t>(t + 1) * pc.seconds);
      if (!wall.empty()) r.wall_seconds = wall[c * p.trials + t];
      d.records.push_back(std::move(r));
    }
    p.configs.push_back(std::move(pc));
  }
  return d;
}

OccupancyGrid read_study_map(const std::string& path, int config) {
  h5::Handle file = h5::open_file(path);
  const auto count = static_cast<std::size_t>(h5::attr_int(file.id(), "configs"));
  const std::string name = "/configs/" + group_name(config, count) + "/map";
  h5::Handle d = h5::open_dataset(file.id(), name);
  GridGeometry g;
  g.resolution_m = h5::attr_double(d.id(), "resolution_m");
  d.close();
  std::vector<hsize_t> dims;
  auto cells = h5::read_array<std::uint8_t>(file.id(), name, &dims);
  g.height = static_cast<int>(dims[0]);
  g.width = static_cast<int>(dims[1]);
  OccupancyGrid grid(g);
  grid.cells() = std::move(cells);
  return grid;
}

}  // namespace swarmex
