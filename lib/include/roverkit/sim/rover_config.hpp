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

/// Physically plausible bounds of a rover config (hardware.md §5: nothing moves on a bad config).
/// RoverConfig::check() applies them when the config is read, so a typo or a unit error (a wheel
/// radius in mm, 1e-300) is an InputError naming the key and line, never an absurd wheel
/// increment at the motors. They bracket every rover from a desk robot to MSL (0.25 m wheels).
namespace rover_bounds {
constexpr double kWheelRadiusM[2] = {0.01, 1.0};  ///< wheel_radius, sim.true_wheel_radius
constexpr double kTrackWidthM[2] = {0.05, 5.0};   ///< track_width
constexpr double kWheelbaseM[2] = {0.05, 5.0};    ///< wheelbase
constexpr double kTrackFactor[2] = {1.0, 5.0};    ///< effective_track_factor, sim.true_track_factor
constexpr double kMaxSpeedMps[2] = {1e-4, 1.0};   ///< safety.max_speed_mps
constexpr double kMaxStepM[2] = {1e-3, 10.0};     ///< safety.max_step_m
constexpr double kMaxTurnDeg[2] = {0.1, 360.0};   ///< safety.max_turn_deg
constexpr double kMaxTravelM[2] = {1e-3, 10000.0};      ///< safety.max_travel_m
constexpr double kMinBatteryV[2] = {0.0, 100.0};        ///< safety.min_battery_v
constexpr double kDeadlineFactor[2] = {1.0, 10.0};      ///< safety.deadline_factor
constexpr double kStallS[2] = {0.05, 60.0};             ///< safety.stall_s
constexpr double kTrackFactorSoilGain[2] = {0.0, 5.0};  ///< sim.track_factor_soil_gain
constexpr int kEncoderCountsPerRev[2] = {16, 1 << 20};  ///< sim.encoder_counts_per_rev
constexpr double kSubstepWheelRad[2] = {1e-4, 1.0};     ///< sim.substep_wheel_rad
}  // namespace rover_bounds

/// `safety:` (hardware.md §1); optional, these defaults apply when absent. Each value must lie in
/// its rover_bounds range.
struct SafetyLimits {
  double max_speed_mps = 0.05;   ///< m/s, [1e-4, 1]
  double max_step_m = 0.25;      ///< longest single drive step, m, [1e-3, 10]
  double max_turn_deg = 20.0;    ///< largest single turn step, deg, [0.1, 360]
  double max_travel_m = 30.0;    ///< whole plan, m of wheel travel, [1e-3, 1e4]
  double min_battery_v = 11.0;   ///< V, [0, 100]
  double deadline_factor = 1.5;  ///< a move may take this times its planned duration, [1, 10]
  double stall_s = 0.5;          ///< no encoder progress for this long is a stall, s, [0.05, 60]
  bool preflight_nudge = true;
};

/// `sim:` — the simulator's truth and slip model (rover_motion.hpp). The truth may differ from
/// the nominal config above, which is what odometry and the plan executor believe.
struct SimRoverParams {
  std::string world;  ///< world YAML (relative to the rover file); empty: none given
  std::optional<double> true_wheel_radius_m;  ///< m, [0.01, 1]; absent: the nominal wheel_radius
  std::optional<double> true_track_factor;    ///< [1, 5], on firm ground; absent: nominal factor
  /// Along-track slip: a drive covers (1 - s) of r·Δα, s = firm_slip + soil_slip_gain·soil,
  /// soil = GroundModel::soil_slip under the rover in [0, 1]. firm + gain must be <= 0.25.
  double firm_slip = 0.02;       ///< fraction, on firm ground (soil 0)
  double soil_slip_gain = 0.10;  ///< fraction added at soil 1
  /// ICR expansion in soft soil: true factor = true_track_factor + track_factor_soil_gain·soil,
  /// so turns come out short by that ratio.
  double track_factor_soil_gain = 0.15;  ///< [0, 5]
  /// Dig-in on turns: each command's yaw change is scaled by (1 + e), e ~ N(0, dig_in_std),
  /// clamped to ±3σ (a yaw error proportional to the turn; fraction).
  double dig_in_std = 0.01;
  int encoder_counts_per_rev =
      4096;  ///< encoder quantisation, counts per wheel revolution, [16, 2^20]
  std::uint64_t seed_offset = 0;      ///< added to the run's seed for this rover's noise stream
  double substep_wheel_rad =
      0.05;  ///< integration sub-step: largest wheel rotation, rad, [1e-4, 1]
  RenderOptions cameras;              ///< `sim.cameras`: how the simulated cameras render
};

struct RoverConfig {
  std::string name;
  int wheels = 4;                       ///< 4 or 6 (2 or 3 per side)
  double wheel_radius = 0.0;            ///< m, nominal, [0.01, 1]
  double track_width = 0.0;  ///< m, between left and right wheel contact lines, [0.05, 5]
  double wheelbase = 0.0;    ///< m, front to rear axle, [0.05, 5]
  double effective_track_factor = 1.0;  ///< nominal skid-steer ICR expansion, [1, 5]
  std::string rig;                      ///< stereo rig YAML, as written (relative to this file)
  RoverDevices devices;
  SafetyLimits safety;
  std::optional<SimRoverParams> sim;  ///< present for a simulated rover
  std::string source_file;            ///< the file it was read from (messages, relative paths)

  /// Throws InputError naming the key for a value out of range (rover_bounds) or non-finite.
  void check() const;
  /// `rel` resolved against the directory of source_file (unchanged when absolute or no file).
  std::string resolve(const std::string& rel) const;
  /// The simulator's truth: sim values, else the nominal ones.
  double true_wheel_radius() const;
  double true_track_factor() const;
};

/// Reads and checks a rover YAML. Throws InputError with file:line for syntax errors, unknown
/// keys (at any level but inside a device's sub-map), wrong types and bad values (check(); the
/// line is that of the offending key).
RoverConfig read_rover_config(const std::string& path);

/// Same, from YAML text; `name` stands for the file in messages and relative paths.
RoverConfig parse_rover_config(const std::string& yaml_text, const std::string& name);

}  // namespace roverkit::sim
