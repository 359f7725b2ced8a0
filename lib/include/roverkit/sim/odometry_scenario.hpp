#pragma once
/// @file Synthetic wheel odometry and registration rows with known truth, for the fusion
/// scenarios of methods.md §3.7 (S1 straight-ish, S2 meander). The rover commands wheel
/// rotations for each segment with its nominal model; the ground sees each wheel's rotation
/// with white noise (sigma_w^2 per rad turned) and scaled by (1 - slip), slip drawn U[min, max]
/// and redrawn every slip_segment_m of true travel; the truth follows exact arcs with the true
/// track factor. Encoders report the commanded rotations exactly. Registration rows measure the
/// true planar motion between images (taken every registration_every_m of commanded travel) plus
/// Gaussian noise, and carry that noise as their covariance. The run stops at distance_m of true
/// travel, rarely at an image; image_at_end adds one there (a last, shorter interval), as a rover
/// that images at every stop would.

#include <cstdint>
#include <vector>

#include "roverkit/fusion/wheel_odometry.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/registration_csv.hpp"

namespace roverkit::sim {

enum class ScenarioPath {
  kStraightish,  ///< S1: 5-10 m segments, |curvature| <= 0.05 /m
  kMeander,      ///< S2: 3-8 m segments: 15 % +-90 deg point turns, 40 % straight, 45 % arcs 0.2-0.5 /m
};

struct OdometryScenarioOptions {
  ScenarioPath path = ScenarioPath::kMeander;  ///< S1 or S2
  double distance_m = 100.0;         ///< true distance driven (point turns add none) [m]
  double wheel_radius_m = 0.1;       ///< R, true and nominal [m]
  double track_width_m = 0.5;        ///< B_geom [m]
  double true_track_factor = 1.45;   ///< chi of the ground (the commands use the same nominal)
  double encoder_step_rad = 0.5;     ///< alpha per odometry row while driving [rad]
  double turn_step_rad = 0.1;        ///< each wheel's rotation per odometry row in point turns [rad]
  double slip_min = 0.0;             ///< along-track slip, lower bound of U[min, max]
  double slip_max = 0.25;            ///< upper bound
  double slip_segment_m = 10.0;      ///< slip redrawn after this much true travel [m]
  double wheel_noise = 0.02;         ///< per-wheel noise [rad/sqrt(rad)]
  double registration_every_m = 5.0; ///< an image every this much commanded travel [m]
  bool image_at_end = true;  ///< also an image (a row) at the last step, where the run stops
  double registration_sigma_xy_m = 0.01;      ///< registration noise on dX, dY [m]
  double registration_sigma_yaw_rad = 0.0034906585039886592;  ///< on dphi (0.2 deg) [rad]
  std::uint64_t seed = 1;            ///< same seed, same rows (std::mt19937_64, own normals)

  /// Throws InputError naming the key (NaN fails).
  void check() const;
};

struct OdometryScenario {
  std::vector<io::OdometryRow> odometry;          ///< one row per step, step 0 the start
  std::vector<io::RegistrationRow> registrations; ///< image j -> image k, with covariance
  std::vector<fusion::PlanarState> truth;         ///< true pose at each odometry row
  double distance_m = 0.0;                        ///< true distance driven [m]
};

/// Generates one run (deterministic for the options and seed).
OdometryScenario make_odometry_scenario(const OdometryScenarioOptions& options);

}  // namespace roverkit::sim
