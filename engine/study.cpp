#include "engine/study.h"

#include <Random123/philox.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "engine/error.h"

namespace swarmex {
namespace {

// an axis: its name, where it was written, and per value the settings it makes
struct Axis {
  std::string name;
  toml::source_position at;
  std::vector<std::vector<std::pair<std::string, std::string>>> values;
};

std::string number_text(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, end);
}

// a value as TOML text; floats in their shortest form (0.1, not 0.10000000000000001)
std::string toml_text(const toml::node& n) {
  if (auto d = n.value_exact<double>()) {
    std::string s = number_text(*d);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
  }
  std::ostringstream os;
  n.visit([&](auto&& v) { os << v; });
  return os.str();
}

const char* const kTopKeys[] = {"seed", "trials", "scenario_file", "scenario", "axes", "name",
                                "description"};

void flatten_axes(const toml::table& t, const std::string& prefix, const std::string& file,
                  std::vector<Axis>& out) {
  for (const auto& [k, node] : t) {
    const std::string name = prefix + std::string(k.str());
    const int line = static_cast<int>(node.source().begin.line);
    if (const toml::table* sub = node.as_table()) {
      flatten_axes(*sub, name + ".", file, out);
      continue;
    }
    const toml::array* arr = node.as_array();
    if (arr == nullptr || arr->empty()) {
      throw InputError(file, line, "axes." + name, "an axis is a non-empty list of values");
    }
    Axis axis{name, node.source().begin, {}};
    for (const toml::node& v : *arr) {
      std::vector<std::pair<std::string, std::string>> settings;
      if (const toml::table* group = v.as_table()) {
        // a value that sets several keys at once: {mode = "range", range_m = 3},
        // in the order they are written
        std::vector<std::pair<toml::source_position, std::pair<std::string, std::string>>> keyed;
        for (const auto& [gk, gv] : *group) {
          std::string key = std::string(gk.str());
          if (is_scenario_key(name + "." + key)) key = name + "." + key;
          keyed.push_back({gv.source().begin, {key, toml_text(gv)}});
        }
        std::stable_sort(keyed.begin(), keyed.end(), [](const auto& x, const auto& y) {
          return x.first.line != y.first.line ? x.first.line < y.first.line : x.first.column < y.first.column;
        });
        for (auto& k : keyed) settings.push_back(std::move(k.second));
      } else {
        settings.emplace_back(name, toml_text(v));
      }
      axis.values.push_back(std::move(settings));
    }
    out.push_back(std::move(axis));
  }
}

}  // namespace

std::uint64_t trial_seed(std::uint64_t study_seed, int config_id, int trial) {
  r123::Philox4x64 rng;
  const r123::Philox4x64::key_type key = {{study_seed, 0x73776d7873747564ULL}};
  const r123::Philox4x64::ctr_type ctr = {
      {static_cast<std::uint64_t>(config_id), static_cast<std::uint64_t>(trial), 0, 0}};
  return rng(ctr, key)[0];
}

std::string config_label(const Spec& spec,
                         const std::vector<std::pair<std::string, std::string>>& extra) {
  std::string map = spec.map;
  if (map.size() > 4 && map.substr(map.size() - 4) == ".png") {
    map = std::filesystem::path(map).stem().string();
  }
  std::string sharing = spec.sharing_mode;
  if (spec.sharing() == SharingMode::range) sharing = "range-" + number_text(spec.sharing_range_m) + "m";
  std::string label = map + "/" + std::to_string(spec.robots) + "/" + spec.controller + "/" + sharing;
  for (const auto& [key, value] : extra) {
    // a plain string reads better without its quotes
    const bool quoted = value.size() >= 2 && value.front() == '"' && value.back() == '"' &&
                        value.find_first_of("\\\n", 1) == std::string::npos;
    label += "/" + key + "=" + (quoted ? value.substr(1, value.size() - 2) : value);
  }
  return label;
}

Shard parse_shard(const std::string& text) {
  Shard s;
  const auto slash = text.find('/');
  bool ok = slash != std::string::npos;
  if (ok) {
    const char* b = text.data();
    auto r1 = std::from_chars(b, b + slash, s.index);
    auto r2 = std::from_chars(b + slash + 1, b + text.size(), s.count);
    ok = r1.ec == std::errc() && r1.ptr == b + slash && r2.ec == std::errc() &&
         r2.ptr == b + text.size() && s.count >= 1 && s.index >= 0 && s.index < s.count;
  }
  if (!ok) throw InputError("--shard " + text, 0, "", "expected i/N with 0 <= i < N, e.g. 0/4");
  return s;
}

Study parse_study(const std::string& text, const std::string& name, const std::string& base_dir,
                  int trials_override) {
  const toml::table root = parse_toml(text, name);
  for (const auto& [k, node] : root) {
    const std::string key(k.str());
    if (std::find(std::begin(kTopKeys), std::end(kTopKeys), key) != std::end(kTopKeys)) continue;
    std::string near;
    for (const char* t : kTopKeys) {
      if (key.size() > 2 && std::string(t).rfind(key.substr(0, 3), 0) == 0) near = t;
    }
    throw InputError(name, static_cast<int>(node.source().begin.line), key,
                     "unknown study key" +
                         (near.empty() ? std::string(": expected seed, trials, scenario_file, [scenario] or [axes]")
                                       : "; did you mean '" + near + "'?"));
  }
  Study study;
  study.path = name;
  study.text = text;
  auto line_of = [&](const char* key) {
    const toml::node* n = root.get(key);
    return n ? static_cast<int>(n->source().begin.line) : 0;
  };
  const auto seed = root["seed"].value_exact<std::int64_t>();
  if (!seed || *seed < 0) throw InputError(name, line_of("seed"), "seed", "a study needs a non-negative integer seed");
  study.seed = static_cast<std::uint64_t>(*seed);
  const auto trials = root["trials"].value_exact<std::int64_t>();
  if (!trials || *trials < 1 || *trials > 10000000) {
    throw InputError(name, line_of("trials"), "trials", "a study needs trials = N (1 to 10000000) per configuration");
  }
  study.trials = trials_override > 0 ? trials_override : static_cast<int>(*trials);

  // the base: an optional scenario file, then the inline [scenario] keys
  Spec base;
  std::string scenario_dir = base_dir;
  if (const toml::node* f = root.get("scenario_file")) {
    const auto rel = f->value_exact<std::string>();
    if (!rel) throw InputError(name, line_of("scenario_file"), "scenario_file", "expected a path");
    std::filesystem::path p(*rel);
    if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
    std::ifstream in(p);
    if (!in) throw InputError(name, line_of("scenario_file"), "scenario_file", "cannot open " + p.string());
    std::stringstream buf;
    buf << in.rdbuf();
    apply_scenario_table(base, parse_toml(buf.str(), p.string()), p.string());
    scenario_dir = p.parent_path().string();
  }
  if (const toml::node* s = root.get("scenario")) {
    const toml::table* t = s->as_table();
    if (!t) throw InputError(name, line_of("scenario"), "scenario", "expected a table [scenario]");
    apply_scenario_table(base, *t, name);
  }
  base.base_dir = scenario_dir;

  std::vector<Axis> axes;
  if (const toml::node* a = root.get("axes")) {
    const toml::table* t = a->as_table();
    if (!t) throw InputError(name, line_of("axes"), "axes", "expected a table [axes]");
    flatten_axes(*t, "", name, axes);
  }
  // toml++ keeps keys sorted: restore the order they were written in
  std::stable_sort(axes.begin(), axes.end(), [](const Axis& x, const Axis& y) {
    return x.at.line != y.at.line ? x.at.line < y.at.line : x.at.column < y.at.column;
  });
  const std::set<std::string> in_label = {"map", "robots", "controller", "sharing.mode",
                                          "sharing.range_m"};
  for (const Axis& a : axes) {
    study.axis_names.push_back(a.name);
    // trial seeds come from the study seed; a scenario seed would do nothing
    for (const auto& value : a.values) {
      for (const auto& setting : value) {
        if (setting.first == "seed") {
          throw InputError(name, static_cast<int>(a.at.line), "axes." + a.name,
                           "trial seeds derive from the study seed and the trial index: sweep trials, not seed");
        }
      }
    }
  }
  if (base.sources.count("seed") && base.where("seed").file == name) {
    const SourceLocation at = base.where("seed");
    throw InputError(at.file, at.line, "seed",
                     "a study's trial seeds derive from its own seed: remove seed from the base scenario");
  }

  // the product, last axis fastest
  std::size_t total = 1;
  for (const Axis& a : axes) total *= a.values.size();
  if (total > 1000000) throw InputError(name, line_of("axes"), "axes", "more than a million configurations");
  std::set<std::string> labels;
  for (std::size_t id = 0; id < total; ++id) {
    StudyConfig c;
    c.id = static_cast<int>(id);
    c.spec = base;
    std::size_t rest = id;
    std::vector<std::size_t> pick(axes.size());
    std::vector<std::pair<std::string, std::string>> extra;
    for (std::size_t a = axes.size(); a-- > 0;) {
      pick[a] = rest % axes[a].values.size();
      rest /= axes[a].values.size();
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const SourceLocation at{name, static_cast<int>(axes[a].at.line)};
      for (const auto& [key, value] : axes[a].values[pick[a]]) {
        apply_setting(c.spec, key, value, at);
        c.settings.emplace_back(key, value);
        if (!in_label.count(key)) extra.emplace_back(key, value);
      }
    }
    validate_scenario(c.spec);
    c.label = config_label(c.spec, extra);
    if (!labels.insert(c.label).second) {
      throw InputError(name, line_of("axes"), "axes", "two configurations are the same: " + c.label);
    }
    study.configs.push_back(std::move(c));
  }
  return study;
}

Study load_study(const std::string& path, int trials_override) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open study file");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_study(buf.str(), path, std::filesystem::path(path).parent_path().string(),
                     trials_override);
}

}  // namespace swarmex
