#pragma once
// The scenario: an immutable, validated description of one trial's world,
// swarm, sensors, controller, sharing and stop rules (docs/scenario.md).

#include <toml++/toml.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace swarmex {

enum class ControllerKind { vf, vf_frontier };
enum class SharingMode { none, range, global };

/// Where a scenario value came from, so later checks can name it.
struct SourceLocation {
  std::string file;  ///< scenario path, "--set" or "<default>"
  int line = 0;
};

/// Every field has the model.md default; the key table in scenario.cpp maps
/// each TOML key to one field.
struct Spec {
  // world
  std::string map = "caves";        ///< built-in name or PNG path
  std::int64_t map_seed = 1;        ///< seed of a generated map
  double world_width_m = 10.0;      ///< world_size_m[0]
  double world_height_m = 10.0;     ///< world_size_m[1]
  double resolution_m = 0.02;
  // swarm and robot
  std::int64_t robots = 10;
  double robot_radius_m = 0.06;
  double physics_tick_s = 0.05;
  // controller
  std::string controller = "vf-frontier";
  double control_period_s = 0.2;
  double control_jitter_s = 0.1;
  double k_fwd = 0.1;
  double b_fwd = 0.15;
  double k_rot = 1.5707963267948966;  // 0.5 pi rad/s
  double q_robot = 1.0;
  double robot_force_range_m = 2.0;
  double frontier_far_m = 0.0;  // 0: exact frontier force
  // sensor
  std::int64_t sensor_beams = 35;
  double sensor_first_bearing_deg = -170.0;
  double sensor_bearing_step_deg = 10.0;
  double sensor_range_m = 2.0;
  double sensor_noise_sigma_m = 0.0;
  double sensor_dropout = 0.0;
  double actuation_noise = 0.0;  ///< relative sigma of v and w
  // sharing
  std::string sharing_mode = "none";
  double sharing_range_m = 3.0;
  std::int64_t sharing_max_partners = 0;  // 0: every robot in range
  double sharing_loss = 0.0;
  // start
  std::string start_mode = "lattice";  ///< lattice or scatter (world.h: start_positions)
  double start_x_m = 0.3;          ///< corner of the start lattice, or of the scatter's area
  double start_y_m = 0.3;
  double start_spacing_m = 0.3;    ///< the lattice's pitch, or the scatter's least distance
  double start_width_m = 0.0;      ///< the scatter's area (0: to the world's far edge)
  double start_height_m = 0.0;
  double start_heading_deg = 45.0;
  double start_jitter_m = 0.02;
  double start_jitter_deg = 5.0;
  // stop
  double time_limit_s = 600.0;
  bool stop_when_explored = true;
  double stop_explored_fraction = 1.0;
  bool stop_when_settled = true;
  double stop_settle_window_s = 20.0;
  double stop_settle_radius_m = 0.5;
  // metrics
  double doorway_radius_m = 0.5;   ///< a robot is at a doorway within this distance of its opening
  // trial
  std::int64_t seed = 1;

  /// Source of each key that was set (file and line), for later errors.
  std::map<std::string, SourceLocation> sources;
  /// Directory that relative map paths are resolved against.
  std::string base_dir;

  [[nodiscard]] ControllerKind controller_kind() const;
  [[nodiscard]] SharingMode sharing() const;
  [[nodiscard]] SourceLocation where(const std::string& key) const;
  [[nodiscard]] int period_ticks() const;
  [[nodiscard]] int jitter_ticks() const;
  [[nodiscard]] std::int64_t limit_ticks() const;
};

/// Loads a scenario: defaults, then the file (if path is not empty), then the
/// key=value overrides in order. Throws InputError naming file, line and key.
[[nodiscard]] Spec load_scenario(const std::string& path, const std::vector<std::string>& overrides);

/// Parses scenario TOML text (name is used in messages).
[[nodiscard]] Spec parse_scenario(const std::string& text, const std::string& name,
                                  const std::vector<std::string>& overrides = {});

/// The resolved scenario as TOML text: every key, grouped by table. Parsing it
/// again gives the same Spec.
[[nodiscard]] std::string to_toml(const Spec& spec);

/// One documented key, for docs and error suggestions.
struct KeyInfo {
  std::string name;
  std::string type;
  std::string default_value;
  std::string range;
  std::string doc;
};
[[nodiscard]] std::vector<KeyInfo> scenario_keys();

/// Whether `key` is a scenario key.
[[nodiscard]] bool is_scenario_key(const std::string& key);

/// The valid key nearest to `key` (edit distance), or "" if none is close.
[[nodiscard]] std::string nearest_key(const std::string& key);

/// Parses TOML text; malformed text raises InputError with the line.
[[nodiscard]] toml::table parse_toml(const std::string& text, const std::string& name);

/// Applies a table of scenario keys (a scenario file, a study's [scenario]
/// table) to spec, checking each key and value; `file` names it in errors.
void apply_scenario_table(Spec& spec, const toml::table& table, const std::string& file);

/// The checks that involve several keys; run after the last key is set.
void validate_scenario(const Spec& spec);

/// Applies flat TOML-valued settings (as from --set or a study axis) to a
/// parsed table of a scenario; exposed for the study runner.
void apply_setting(Spec& spec, const std::string& key, const std::string& value_text,
                   const SourceLocation& where);

}  // namespace swarmex
