#pragma once
/// @file The plan that `drive-rover` follows (design.md "Files"): YAML with a list of steps,
///
///     name: paper-35          # optional, default the file stem
///     description: "..."      # optional
///     speed_mps: 0.05         # default wheel rim speed of every step [m/s], in [1e-4, 10]
///     accel_mps2: 0.1         # default acceleration [m/s^2], in [1e-4, 100]
///     settle_s: 0.5           # default settle time after a move, before the stereo grab [s], in
///     [0, 3600] steps:
///       - {drive_m: 0.10}                 # negative reverses
///       - {turn_deg: 10, settle_s: 1.0}   # counter-clockwise positive
///       - {approach: goal}                # resolved later by the goal-localization tool
///
/// Each step has exactly one of drive_m, turn_deg, approach, and may override speed_mps,
/// accel_mps2 and settle_s. Unknown keys, a zero-length drive or turn, NaN or out-of-range values
/// and an empty step list are InputErrors with the file and line. The bounds on speed,
/// acceleration and settle time are physical plausibility (a step then lasts between
/// microseconds and days, never a time that overflows the clocks' nanoseconds); the rover's own
/// limits (`safety:`, the encoder resolution) are drive-rover's to check.

#include <string>
#include <vector>

namespace roverkit::io {

/// Bounds of a plan's motion settings, {lowest, highest}.
constexpr double kSpeedMps[2] = {1e-4, 10.0};
constexpr double kAccelMps2[2] = {1e-4, 100.0};
constexpr double kSettleS[2] = {0.0, 3600.0};

struct PlanStep {
  enum class Kind { kDrive, kTurn, kApproach };
  Kind kind = Kind::kDrive;
  double drive_m = 0.0;      ///< signed distance [m] (kDrive; 0 otherwise); negative reverses
  double turn_rad = 0.0;     ///< signed turn [rad] (kTurn; 0 otherwise), counter-clockwise positive
  std::string approach;      ///< what to approach (kApproach, e.g. "goal"; empty otherwise)
  double speed_mps = 0.05;   ///< wheel rim speed [m/s]
  double accel_mps2 = 0.1;   ///< acceleration [m/s^2]
  double settle_s = 0.5;     ///< wait after the move before the stereo grab [s]
  int line = 0;              ///< 1-based line of the step in the plan file
};

struct Plan {
  std::string name;          ///< `name:`, or the file stem
  std::string description;
  std::string source_file;   ///< the file it was read from (as given), for messages
  std::string sha256;        ///< SHA-256 of the file's bytes, 64 lower-case hex digits
  std::vector<PlanStep> steps;

  /// Distance the drive steps cover, sum of |drive_m| [m] (approach steps not included).
  double total_drive_m() const;
  /// Rotation the turn steps cover, sum of |turn_rad| [rad].
  double total_turn_rad() const;
};

/// Reads a plan file (`-` reads standard input).
Plan read_plan(const std::string& path_or_dash);
/// Parses plan text; `name` is the file name used in messages, as source_file, and (its stem) as
/// the default plan name. sha256 is that of `text`.
Plan parse_plan(const std::string& text, const std::string& name);

}  // namespace roverkit::io
