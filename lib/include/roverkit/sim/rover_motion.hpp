#pragma once
/// @file The simulated rover's true motion (issue 3): commanded wheel rotations turn the wheels
/// exactly (so the encoders see them), while the body moves by a slip model — along-track slip,
/// a true effective track that grows in soft soil, and random dig-in on turns — and follows the
/// ground through its wheel contacts. The gap between encoders and body is what fusion closes.

#include <Eigen/Geometry>
#include <cstdint>
#include <random>

#include "roverkit/sim/ground_model.hpp"
#include "roverkit/sim/rover_config.hpp"

namespace roverkit::sim {

/// Increments of wheel rotation, rad, per side (every wheel of a side turns alike); positive
/// rolls the rover forward. The motor controller executes them exactly.
struct WheelCommand {
  double left_rad = 0.0;
  double right_rad = 0.0;
};

/// Cumulative wheel rotations per side, rad.
struct WheelRad {
  double left_rad = 0.0;
  double right_rad = 0.0;
};

struct EncoderCounts {
  std::int64_t left = 0;
  std::int64_t right = 0;
};

/// Planar pose in the map (the ground's frame): position of the body origin (m) and heading CCW from +x (rad).
struct PlanarPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double phi_rad = 0.0;
};

/// A drive of `distance_m` (negative reverses): d / r on both sides, nominal radius.
WheelCommand drive_command(double distance_m, const RoverConfig& config);
/// A point turn of `angle_rad` (CCW positive): ∓angle·(effective_track_factor·track_width/2)/r,
/// left wheels backwards for CCW, nominal parameters (hardware.md §1).
WheelCommand turn_command(double angle_rad, const RoverConfig& config);

/// The true body and wheel state of one simulated rover. The ground must outlive it. Without a
/// `sim:` block, SimRoverParams defaults apply; with the truth equal to the nominal config and
/// zero slip and dig-in, the rover does exactly what drive_command / turn_command asked.
class RoverMotion {
 public:
  RoverMotion(RoverConfig config, const GroundModel& ground, std::uint64_t seed,
              const PlanarPose& start = {});
  /// The ground is kept by reference: a temporary one would dangle (ASAN found one in a test).
  RoverMotion(RoverConfig config, const GroundModel&& ground, std::uint64_t seed,
              const PlanarPose& start = {}) = delete;

  /// Turns the wheels by `cmd` and moves the body: sub-steps of at most substep_wheel_rad per
  /// side, each an exact arc (methods.md §3.2) with the true radius, along-track slip from the
  /// soil under the rover, and the true, soil-widened effective track; then dig-in scales the
  /// yaw of the whole command. Horizontal travel is foreshortened by the pitch.
  void apply(const WheelCommand& cmd);

  PlanarPose planar_pose() const { return pose_; }
  /// Full true pose in the map (the ground's frame; a dataset's world frame is its start pose,
  /// devices::SimSession): yaw phi, then pitch and roll from the wheel contacts (REP 103 ZYX), origin on
  /// the fitted ground plane under the body centre.
  Eigen::Isometry3d T_map_rover() const;
  double z_m() const { return z_m_; }
  double roll_rad() const { return roll_rad_; }
  double pitch_rad() const { return pitch_rad_; }

  /// True cumulative wheel rotations.
  WheelRad wheel_rad() const { return wheel_rad_; }
  /// Quantised encoders: floor(theta·counts_per_rev/2π) per side.
  EncoderCounts encoder_counts() const;
  /// encoder_counts() in rad.
  WheelRad encoder_rad() const;

  /// Along-track slip and true effective track factor of the last sub-step (diagnostics).
  double last_slip() const { return last_slip_; }
  double last_track_factor() const { return last_track_factor_; }
  const RoverConfig& config() const { return config_; }
  const SimRoverParams& params() const { return params_; }

 private:
  void follow_ground();

  RoverConfig config_;
  SimRoverParams params_;
  const GroundModel& ground_;
  std::mt19937_64 rng_;
  PlanarPose pose_;
  double z_m_ = 0.0;
  double roll_rad_ = 0.0;
  double pitch_rad_ = 0.0;
  WheelRad wheel_rad_;
  double last_slip_ = 0.0;
  double last_track_factor_ = 1.0;
};

}  // namespace roverkit::sim
