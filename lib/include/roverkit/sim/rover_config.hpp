#pragma once
/// @file The rover config (design.md "Files", hardware.md §1): skid-steer geometry, the rig, the
/// device backends, safety limits and, for a simulated rover, the `sim:` block with its true
/// parameters and slip model. These structs are the one source of the defaults.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <string>

#include "roverkit/sim/render_options.hpp"

namespace roverkit::sim {

/// One device of `devices:` (hardware.md §1). Only `backend` is parsed here; the whole sub-map is
/// kept for the device layer, which reads (and rejects unknown) backend-specific keys with
/// `io::YamlMap(node, RoverConfig::source_file, "devices.<name>")`.
struct DeviceConfig {
  std::string
      backend;  ///< drive: roboclaw|sim; arm: dynamixel|sim|none; cameras: v4l2|aravis|replay|sim
  YAML::Node node;  ///< the raw sub-map (undefined when the device is absent, e.g. arm: none)
};

struct RoverDevices {
  DeviceConfig drive;
  DeviceConfig arm{"none", {}};  ///< optional: absent means no arm
  DeviceConfig cameras;
};

/// `safety:` (hardware.md §1); optional, these defaults apply when absent.
struct SafetyLimits {
  double max_speed_mps = 0.05;
  double max_step_m = 0.25;    ///< longest single drive step
  double max_turn_deg = 20.0;  ///< largest single turn step
  double max_travel_m = 30.0;  ///< whole plan
  double min_battery_v = 11.0;
  double deadline_factor = 1.5;  ///< a move may take this times its planned duration
  double stall_s = 0.5;          ///< no encoder progress for this long is a stall
  bool preflight_nudge = true;
};

/// `sim:` — the simulator's truth and slip model (rover_motion.hpp). The truth may differ from
/// the nominal config above, which is what odometry and the plan executor believe.
struct SimRoverParams {
  std::string world;  ///< world YAML (relative to the rover file); empty: none given
  std::optional<double> true_wheel_radius_m;  ///< m; absent: the nominal wheel_radius
  std::optional<double> true_track_factor;    ///< >= 1, on firm ground; absent: nominal factor
  /// Along-track slip: a drive covers (1 - s) of r·Δα, s = firm_slip + soil_slip_gain·soil,
  /// soil = GroundModel::soil_slip under the rover in [0, 1]. firm + gain must be <= 0.25.
  double firm_slip = 0.02;       ///< fraction, on firm ground (soil 0)
  double soil_slip_gain = 0.10;  ///< fraction added at soil 1
  /// ICR expansion in soft soil: true factor = true_track_factor + track_factor_soil_gain·soil,
  /// so turns come out short by that ratio.
  double track_factor_soil_gain = 0.15;
  /// Dig-in on turns: each command's yaw change is scaled by (1 + e), e ~ N(0, dig_in_std),
  /// clamped to ±3σ (a yaw error proportional to the turn; fraction).
  double dig_in_std = 0.01;
  int encoder_counts_per_rev = 4096;  ///< encoder quantisation, counts per wheel revolution
  std::uint64_t seed_offset = 0;      ///< added to the run's seed for this rover's noise stream
  double substep_wheel_rad = 0.05;    ///< integration sub-step: largest wheel rotation, rad
  RenderOptions cameras;              ///< `sim.cameras`: how the simulated cameras render
};

struct RoverConfig {
  std::string name;
  int wheels = 4;                       ///< 4 or 6 (2 or 3 per side)
  double wheel_radius = 0.0;            ///< m, nominal
  double track_width = 0.0;             ///< m, between left and right wheel contact lines
  double wheelbase = 0.0;               ///< m, front to rear axle
  double effective_track_factor = 1.0;  ///< nominal skid-steer ICR expansion, >= 1
  std::string rig;                      ///< stereo rig YAML, as written (relative to this file)
  RoverDevices devices;
  SafetyLimits safety;
  std::optional<SimRoverParams> sim;  ///< present for a simulated rover
  std::string source_file;            ///< the file it was read from (messages, relative paths)

  /// Throws InputError naming the key for a value out of range or non-finite.
  void check() const;
  /// `rel` resolved against the directory of source_file (unchanged when absolute or no file).
  std::string resolve(const std::string& rel) const;
  /// The simulator's truth: sim values, else the nominal ones.
  double true_wheel_radius() const;
  double true_track_factor() const;
};

/// Reads and checks a rover YAML. Throws InputError with file:line for syntax errors, unknown
/// keys (at any level but inside a device's sub-map), wrong types and bad values.
RoverConfig read_rover_config(const std::string& path);

/// Same, from YAML text; `name` stands for the file in messages and relative paths.
RoverConfig parse_rover_config(const std::string& yaml_text, const std::string& name);

}  // namespace roverkit::sim
