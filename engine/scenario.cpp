#include "engine/scenario.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <variant>

#include "engine/error.h"
#include "engine/text.h"

namespace swarmex {
namespace {

struct WorldSize {};
using Field = std::variant<bool Spec::*, std::int64_t Spec::*, double Spec::*,
                           std::string Spec::*, WorldSize>;

struct KeyDef {
  const char* name;
  Field field;
  double lo;      // inclusive lower bound (exclusive when lo_open)
  double hi;      // inclusive upper bound
  bool lo_open;
  const char* doc;
  std::vector<std::string> choices = {};
};

constexpr double kBig = 1e9;

// The one table of scenario keys: parsing, validation, --set, the resolved
// TOML and docs/scenario.md all come from it.
const std::vector<KeyDef>& key_table() {
  static const std::vector<KeyDef> table = {
      {"map", &Spec::map, 0, 0, false,
       "built-in map (square, rooms, caves, field) or a path to a PNG (Stage convention: "
       "grey value <= 127 is wall), relative to the scenario file"},
      {"map_seed", &Spec::map_seed, 0, 9.2e18, false, "seed of a generated map"},
      {"world_size_m", WorldSize{}, 0.2, 1e5, false,
       "world size in metres: a number (square) or [width, height]; a PNG is stretched to it"},
      {"resolution_m", &Spec::resolution_m, 0.001, 1.0, false, "grid cell edge length"},
      {"robots", &Spec::robots, 1, 65534, false, "swarm size"},
      {"controller", &Spec::controller, 0, 0, false,
       "vf (virtual forces) or vf-frontier (virtual forces with frontier attraction)",
       {"vf", "vf-frontier"}},
      {"seed", &Spec::seed, 0, 9.2e18, false, "trial seed"},
      {"time_limit_s", &Spec::time_limit_s, 0, 1e7, true, "simulated time limit"},
      {"robot.radius_m", &Spec::robot_radius_m, 0.001, 10, false, "body radius"},
      {"robot.k_fwd", &Spec::k_fwd, 0, 10, false, "forward gain K_fwd (m/s)"},
      {"robot.b_fwd", &Spec::b_fwd, 0, 10, false, "forward bias B_fwd (m/s)"},
      {"robot.k_rot", &Spec::k_rot, 0, 100, false, "turn gain K_rot (rad/s)"},
      {"robot.actuation_noise", &Spec::actuation_noise, 0, 1, false,
       "relative Gaussian noise on v and w at each control step (0 = none)"},
      {"physics.tick_s", &Spec::physics_tick_s, 0.0001, 10, false, "physics tick"},
      {"control.period_s", &Spec::control_period_s, 0, 100, true,
       "mean control period, quantised to the physics tick"},
      {"control.jitter_s", &Spec::control_jitter_s, 0, 100, false,
       "uniform per-robot, per-step jitter of the control period (+-), quantised to the tick"},
      {"forces.q_robot", &Spec::q_robot, 0, kBig, false, "robot repulsion strength Q_robot"},
      {"forces.robot_range_m", &Spec::robot_force_range_m, 0, kBig, false,
       "other robots closer than this repel"},
      {"forces.frontier_far_m", &Spec::frontier_far_m, 0, kBig, false,
       "approximation: frontier tiles (32 x 32 cells) farther than this pull as one point at "
       "their centroid (0 = every frontier cell exactly; docs/performance.md gives the error)"},
      {"sensor.beams", &Spec::sensor_beams, 1, 3600, false, "number of range beams"},
      {"sensor.first_bearing_deg", &Spec::sensor_first_bearing_deg, -360, 360, false,
       "bearing of beam 0 relative to the heading"},
      {"sensor.bearing_step_deg", &Spec::sensor_bearing_step_deg, 0, 360, true,
       "bearing increment between beams"},
      {"sensor.range_m", &Spec::sensor_range_m, 0, 1000, true, "maximum range"},
      {"sensor.noise_sigma_m", &Spec::sensor_noise_sigma_m, 0, 100, false,
       "standard deviation of Gaussian range noise (0 = none)"},
      {"sensor.dropout", &Spec::sensor_dropout, 0, 1, false,
       "probability that a beam returns no reading"},
      {"sharing.mode", &Spec::sharing_mode, 0, 0, false,
       "none, range (send the local map to robots within sharing.range_m) or global "
       "(one map shared by all)",
       {"none", "range", "global"}},
      {"sharing.range_m", &Spec::sharing_range_m, 0, kBig, true, "radio range of range mode"},
      {"sharing.max_partners", &Spec::sharing_max_partners, 0, 65534, false,
       "range mode's radio: a robot merges at most this many of the robots in range a control "
       "step, the nearest (0 = every one)"},
      {"sharing.loss", &Spec::sharing_loss, 0, 1, false,
       "range mode's radio: probability that a message is lost (each sender, receiver and "
       "control step drawn independently)"},
      {"start.mode", &Spec::start_mode, 0, 0, false,
       "lattice (a square lattice that grows in rings from the corner start.x_m, start.y_m) or "
       "scatter (uniform random points in the area start.width_m x start.height_m from that corner, "
       "drawn from map_seed)",
       {"lattice", "scatter"}},
      {"start.x_m", &Spec::start_x_m, 0, kBig, false, "x of the first start position (scatter: of the area's corner)"},
      {"start.y_m", &Spec::start_y_m, 0, kBig, false, "y of the first start position (scatter: of the area's corner)"},
      {"start.spacing_m", &Spec::start_spacing_m, 0, kBig, true,
       "spacing of the start lattice that grows from the corner (scatter: the least distance between "
       "start positions)"},
      {"start.width_m", &Spec::start_width_m, 0, kBig, false,
       "scatter: width of the start area (0 = to the world's right edge)"},
      {"start.height_m", &Spec::start_height_m, 0, kBig, false,
       "scatter: height of the start area (0 = to the world's top edge)"},
      {"start.heading_deg", &Spec::start_heading_deg, -360, 360, false, "start heading"},
      {"start.jitter_m", &Spec::start_jitter_m, 0, kBig, false,
       "uniform start position jitter (+-, each axis)"},
      {"start.jitter_deg", &Spec::start_jitter_deg, 0, 180, false,
       "uniform start heading jitter (+-)"},
      {"stop.when_explored", &Spec::stop_when_explored, 0, 0, false,
       "stop when coverage reaches stop.explored_fraction"},
      {"stop.explored_fraction", &Spec::stop_explored_fraction, 0, 1, true,
       "coverage that counts as the whole map explored"},
      {"stop.when_settled", &Spec::stop_when_settled, 0, 0, false,
       "stop when every robot has settled"},
      {"stop.settle_window_s", &Spec::stop_settle_window_s, 0, 1e6, true,
       "a robot has settled when every position over this window..."},
      {"stop.settle_radius_m", &Spec::stop_settle_radius_m, 0, kBig, true,
       "...lies within this distance of where it was at the window's start"},
      {"metrics.doorway_radius_m", &Spec::doorway_radius_m, 0, kBig, true,
       "the doorway counts take a robot as at a doorway while its centre lies within this distance "
       "of the opening (maps with known doorways: rooms)"},
  };
  return table;
}

const KeyDef* find_key(const std::string& name) {
  for (const KeyDef& k : key_table()) {
    if (name == k.name) return &k;
  }
  return nullptr;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string format_double(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, end);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string format_bound(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

[[noreturn]] void fail(const SourceLocation& at, const std::string& key, const std::string& msg) {
  throw InputError(at.file, at.line, key, msg);
}

double number_of(const toml::node& n, const KeyDef& k, const SourceLocation& at) {
  if (auto i = n.value_exact<std::int64_t>()) return static_cast<double>(*i);
  if (auto d = n.value_exact<double>()) return *d;
  fail(at, k.name, "expected a number");
}

void check_range(double v, const KeyDef& k, const SourceLocation& at) {
  const bool low_ok = k.lo_open ? v > k.lo : v >= k.lo;
  if (!std::isfinite(v) || !low_ok || v > k.hi) {
    fail(at, k.name,
         "value " + format_bound(v) + " is out of range: must be " +
             (k.lo_open ? "> " : ">= ") + format_bound(k.lo) + " and <= " + format_bound(k.hi));
  }
}

void set_value(Spec& spec, const KeyDef& k, const toml::node& n, const SourceLocation& at) {
  std::visit(
      [&](auto&& field) {
        using F = std::decay_t<decltype(field)>;
        if constexpr (std::is_same_v<F, bool Spec::*>) {
          auto b = n.value_exact<bool>();
          if (!b) fail(at, k.name, "expected true or false");
          spec.*field = *b;
        } else if constexpr (std::is_same_v<F, std::int64_t Spec::*>) {
          auto i = n.value_exact<std::int64_t>();
          if (!i) fail(at, k.name, "expected an integer");
          check_range(static_cast<double>(*i), k, at);
          spec.*field = *i;
        } else if constexpr (std::is_same_v<F, double Spec::*>) {
          const double v = number_of(n, k, at);
          check_range(v, k, at);
          spec.*field = v;
        } else if constexpr (std::is_same_v<F, std::string Spec::*>) {
          auto s = n.value_exact<std::string>();
          if (!s) fail(at, k.name, "expected a string");
          if (!k.choices.empty() &&
              std::find(k.choices.begin(), k.choices.end(), *s) == k.choices.end()) {
            std::string list;
            for (const auto& c : k.choices) list += (list.empty() ? "" : ", ") + quote_text(c);
            fail(at, k.name, "unknown value " + quote_text(*s) + ": expected one of " + list);
          }
          if (s->empty()) fail(at, k.name, "must not be empty");
          spec.*field = *s;
        } else {
          double w = 0, h = 0;
          if (const toml::array* a = n.as_array()) {
            if (a->size() != 2) fail(at, k.name, "expected a number or [width, height]");
            w = number_of(*a->get(0), k, at);
            h = number_of(*a->get(1), k, at);
          } else {
            w = h = number_of(n, k, at);
          }
          check_range(w, k, at);
          check_range(h, k, at);
          spec.world_width_m = w;
          spec.world_height_m = h;
        }
      },
      k.field);
  spec.sources[k.name] = at;
}

[[noreturn]] void unknown_key(const std::string& key, const SourceLocation& at) {
  const std::string near = nearest_key(key);
  fail(at, key, "unknown key" + (near.empty() ? std::string(": see docs/scenario.md")
                                              : "; did you mean '" + near + "'?"));
}

void apply_table(Spec& spec, const toml::table& table, const std::string& prefix,
                 const std::string& file) {
  for (const auto& [k, node] : table) {
    const std::string name = prefix + std::string(k.str());
    const SourceLocation at{file, static_cast<int>(node.source().begin.line)};
    const KeyDef* def = find_key(name);
    if (def == nullptr) {
      if (const toml::table* sub = node.as_table()) {
        bool known_prefix = false;
        for (const KeyDef& d : key_table()) {
          known_prefix |= std::string(d.name).rfind(name + ".", 0) == 0;
        }
        if (known_prefix) {
          apply_table(spec, *sub, name + ".", file);
          continue;
        }
      }
      unknown_key(name, at);
    }
    set_value(spec, *def, node, at);
  }
}

}  // namespace

// Checks that involve more than one key, after everything is set.
void validate_scenario(const Spec& s) {
  const double ticks = s.control_period_s / s.physics_tick_s;
  if (std::lround(ticks) < 1) {
    fail(s.where("control.period_s"), "control.period_s",
         "must be at least one physics tick (" + format_bound(s.physics_tick_s) + " s)");
  }
  if (s.jitter_ticks() >= s.period_ticks()) {
    fail(s.where("control.jitter_s"), "control.jitter_s",
         "jitter must be shorter than control.period_s, or a robot could skip a control step");
  }
  const double cells = (s.world_width_m / s.resolution_m) * (s.world_height_m / s.resolution_m);
  if (cells > 2.0e9) {
    fail(s.where("world_size_m"), "world_size_m",
         "grid of " + format_bound(cells) + " cells is too large: raise resolution_m or shrink the world");
  }
  if (std::max(s.world_width_m, s.world_height_m) / s.resolution_m > 65534.0) {
    fail(s.where("world_size_m"), "world_size_m",
         "at most 65534 cells a side (" + format_bound(65534 * s.resolution_m) +
             " m at this resolution): raise resolution_m or shrink the world");
  }
  if (s.world_width_m < 10 * s.resolution_m || s.world_height_m < 10 * s.resolution_m) {
    fail(s.where("world_size_m"), "world_size_m", "world must be at least 10 cells on each side");
  }
  if (s.start_x_m >= s.world_width_m) {
    fail(s.where("start.x_m"), "start.x_m", "start position lies outside the world");
  }
  if (s.start_y_m >= s.world_height_m) {
    fail(s.where("start.y_m"), "start.y_m", "start position lies outside the world");
  }
  const bool scatter = s.start_mode == "scatter";
  if (scatter && s.start_x_m + s.start_width_m > s.world_width_m) {
    fail(s.where("start.width_m"), "start.width_m", "the start area reaches past the world's right edge");
  }
  if (scatter && s.start_y_m + s.start_height_m > s.world_height_m) {
    fail(s.where("start.height_m"), "start.height_m", "the start area reaches past the world's top edge");
  }
  // lattice neighbours lie along an axis, where the jitter closes a gap by
  // twice its size; scattered ones in any direction, by 2.8 times
  if (s.start_spacing_m < 2 * (s.robot_radius_m + (scatter ? std::sqrt(2.0) : 1.0) * s.start_jitter_m)) {
    fail(s.where("start.spacing_m"), "start.spacing_m",
         scatter ? "scattered start positions can lie start.spacing_m apart in any direction, so it must be "
                   "at least 2 x (robot.radius_m + 1.414 x start.jitter_m) for robots not to overlap"
                 : "start spacing must exceed 2 x (robot.radius_m + start.jitter_m) so robots do not overlap");
  }
  // bounds that keep a trial's arrays in memory
  const double ticks_total = s.time_limit_s / s.physics_tick_s;
  if (ticks_total > 2e7) {
    fail(s.where("time_limit_s"), "time_limit_s",
         "the trial would run " + format_bound(ticks_total) +
             " physics ticks (at most 2e7): shorten time_limit_s or lengthen physics.tick_s");
  }
  const double window_ticks = s.stop_settle_window_s / s.physics_tick_s;
  if (window_ticks * static_cast<double>(s.robots) > 1e8) {
    fail(s.where("stop.settle_window_s"), "stop.settle_window_s",
         "the settle window holds " + format_bound(window_ticks) + " ticks for each of " +
             std::to_string(s.robots) + " robots (at most 1e8 positions): shorten it");
  }
  if (s.sensor_range_m / s.resolution_m > 2500) {
    fail(s.where("sensor.range_m"), "sensor.range_m",
         "a beam would cross more than 2500 cells: lower sensor.range_m or raise resolution_m");
  }
  const double max_step = (s.k_fwd + s.b_fwd) * s.physics_tick_s;
  if (max_step >= s.robot_radius_m) {
    fail(s.where("physics.tick_s"), "physics.tick_s",
         "a robot would move farther than its radius in one tick: shorten the tick");
  }
}

toml::table parse_toml(const std::string& text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw InputError(name, static_cast<int>(e.source().begin.line), "",
                     "malformed TOML: " + std::string(e.description()));
  }
}

void apply_scenario_table(Spec& spec, const toml::table& table, const std::string& file) {
  apply_table(spec, table, "", file);
}

ControllerKind Spec::controller_kind() const {
  return controller == "vf" ? ControllerKind::vf : ControllerKind::vf_frontier;
}

SharingMode Spec::sharing() const {
  if (sharing_mode == "range") return SharingMode::range;
  if (sharing_mode == "global") return SharingMode::global;
  return SharingMode::none;
}

SourceLocation Spec::where(const std::string& key) const {
  auto it = sources.find(key);
  return it == sources.end() ? SourceLocation{"<default>", 0} : it->second;
}

int Spec::period_ticks() const {
  return static_cast<int>(std::lround(control_period_s / physics_tick_s));
}
int Spec::jitter_ticks() const {
  return static_cast<int>(std::lround(control_jitter_s / physics_tick_s));
}
std::int64_t Spec::limit_ticks() const {
  return static_cast<std::int64_t>(std::llround(time_limit_s / physics_tick_s));
}

bool is_scenario_key(const std::string& key) { return find_key(key) != nullptr; }

std::string nearest_key(const std::string& key) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, key.size() / 3) + 1;
  for (const KeyDef& k : key_table()) {
    const std::string name = k.name;
    std::size_t d = edit_distance(key, name);
    const auto dot = name.rfind('.');
    if (dot != std::string::npos) d = std::min(d, edit_distance(key, name.substr(dot + 1)) + 1);
    if (d < best_d) {
      best_d = d;
      best = name;
    }
  }
  return best;
}

void apply_setting(Spec& spec, const std::string& key, const std::string& value_text,
                   const SourceLocation& where) {
  const KeyDef* def = find_key(key);
  if (def == nullptr) unknown_key(key, where);
  // A value that is not valid TOML (map=caves) is taken as a bare string.
  toml::table t;
  try {
    t = toml::parse("v = " + value_text);
  } catch (const toml::parse_error&) {
    t = toml::table{{"v", value_text}};
  }
  if (t.size() != 1) fail(where, key, "expected a single value");
  set_value(spec, *def, *t.get("v"), where);
}

Spec parse_scenario(const std::string& text, const std::string& name,
                    const std::vector<std::string>& overrides) {
  Spec spec;
  apply_table(spec, parse_toml(text, name), "", name);
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    const SourceLocation at{"--set " + o, 0};
    if (eq == std::string::npos || eq == 0) {
      throw InputError(at.file, 0, "", "expected key=value");
    }
    apply_setting(spec, o.substr(0, eq), o.substr(eq + 1), at);
  }
  validate_scenario(spec);
  return spec;
}

Spec load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty()) return parse_scenario("", "<default scenario>", overrides);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open scenario file");
  std::stringstream buf;
  buf << in.rdbuf();
  Spec spec = parse_scenario(buf.str(), path, overrides);
  spec.base_dir = std::filesystem::path(path).parent_path().string();
  return spec;
}

std::string to_toml(const Spec& spec) {
  std::string top;
  std::map<std::string, std::string> tables;  // name -> body
  std::vector<std::string> order;
  for (const KeyDef& k : key_table()) {
    std::string value = std::visit(
        [&](auto&& field) -> std::string {
          using F = std::decay_t<decltype(field)>;
          if constexpr (std::is_same_v<F, bool Spec::*>) {
            return spec.*field ? "true" : "false";
          } else if constexpr (std::is_same_v<F, std::int64_t Spec::*>) {
            return std::to_string(spec.*field);
          } else if constexpr (std::is_same_v<F, double Spec::*>) {
            return format_double(spec.*field);
          } else if constexpr (std::is_same_v<F, std::string Spec::*>) {
            return quote_text(spec.*field);
          } else {
            return "[" + format_double(spec.world_width_m) + ", " +
                   format_double(spec.world_height_m) + "]";
          }
        },
        k.field);
    const std::string name = k.name;
    const auto dot = name.find('.');
    if (dot == std::string::npos) {
      top += name + " = " + value + "\n";
    } else {
      const std::string table = name.substr(0, dot);
      if (!tables.count(table)) order.push_back(table);
      tables[table] += name.substr(dot + 1) + " = " + value + "\n";
    }
  }
  std::string out = top;
  for (const std::string& t : order) out += "\n[" + t + "]\n" + tables[t];
  return out;
}

std::vector<KeyInfo> scenario_keys() {
  const Spec defaults;
  const std::string resolved = to_toml(defaults);
  std::vector<KeyInfo> out;
  for (const KeyDef& k : key_table()) {
    KeyInfo info;
    info.name = k.name;
    info.doc = k.doc;
    std::visit(
        [&](auto&& field) {
          using F = std::decay_t<decltype(field)>;
          if constexpr (std::is_same_v<F, bool Spec::*>) {
            info.type = "boolean";
            info.default_value = defaults.*field ? "true" : "false";
          } else if constexpr (std::is_same_v<F, std::int64_t Spec::*>) {
            info.type = "integer";
            info.default_value = std::to_string(defaults.*field);
          } else if constexpr (std::is_same_v<F, double Spec::*>) {
            info.type = "number";
            info.default_value = format_double(defaults.*field);
          } else if constexpr (std::is_same_v<F, std::string Spec::*>) {
            info.type = "string";
            info.default_value = quote_text(defaults.*field);
          } else {
            info.type = "number or [w, h]";
            info.default_value = format_double(defaults.world_width_m);
          }
        },
        k.field);
    if (!k.choices.empty()) {
      for (const auto& c : k.choices) info.range += (info.range.empty() ? "" : ", ") + c;
    } else if (info.type != "boolean" && info.type != "string") {
      info.range = std::string(k.lo_open ? "> " : ">= ") + format_bound(k.lo) + ", <= " +
                   format_bound(k.hi);
    }
    out.push_back(info);
  }
  return out;
}

}  // namespace swarmex
