#pragma once
/// @file The EKF that fuses wheel odometry with map registration (methods.md §3, issue 6). The
/// state [X, Y, phi] (optionally [X, Y, phi, k_s, k_b], §3.5) is propagated in the average wheel
/// rotation alpha along exact arcs (propagate_arc, §3.2; never dividing by the alpha increment,
/// so point turns work), with process noise per unit alpha plus a turning term (§3.3, Q1).
/// Registration rows update it in one of three modes (§3.4): `naive` (the paper's form), `rpe`
/// (adds the previous covariance) and `clone` (stochastic cloning, the default). Clone updates
/// iterate (an IEKF over the interval since the last update: the propagation is relinearised
/// about the updated estimate), and without slip/track estimation an unestimated slip constant
/// over each interval (turns included) widens the prior as a bias does.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "roverkit/fusion/wheel_odometry.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/registration_csv.hpp"

namespace roverkit::fusion {

/// How a registration delta becomes a measurement (methods.md §3.4, key `meas_mode`).
enum class MeasurementMode {
  kNaive,  ///< z = x_j (+) delta with covariance R_m: ignores x_j's uncertainty (inconsistent)
  kRpe,    ///< as naive, R_eff = R_m + J P_j J^T: still drops the cross-covariance
  kClone,  ///< stochastic cloning: delta relates the cloned x_j and the current x_k (default)
};
/// "naive", "rpe", "clone".
std::string to_string(MeasurementMode mode);
/// Inverse of to_string; throws InputError naming the key `meas_mode` on anything else.
MeasurementMode parse_measurement_mode(const std::string& name);

/// Filter settings; the one source of defaults. Noise densities are per radian of alpha (the
/// average wheel rotation), so they scale with the wheel radius: the defaults are methods.md
/// §3.3's for R 0.1 m, B 0.5 m, chi 1.45 (lsr-sim), and are conservative for the smaller
/// srr-sim wheels (R 0.0635 m: 1.6x the variance per metre).
struct EkfOptions {
  MeasurementMode meas_mode = MeasurementMode::kClone;  ///< see MeasurementMode
  double q_long = 1.0e-2;    ///< along-track noise density [m^2/rad]: slip 0-25 % (docs/decisions.md)
  double q_lat = 2.5e-4;     ///< cross-track position noise density [m^2/rad]
  double q_phi = 1.2e-4;     ///< heading noise density [rad^2/rad of alpha]
  double q_turn = 4.0e-3;    ///< heading noise per |wheel difference| [rad^2/rad of theta_R - theta_L]
  double initial_variance = 1e-10;  ///< P_0 = initial_variance I on [X, Y, phi] [m^2, rad^2]
  double max_substep_rad = 0.5;     ///< largest alpha (or half wheel difference) sub-step [rad]
  double registration_sigma_xy_m = 0.01;     ///< 1-sigma of dX, dY when a row has no covariance [m]
  double registration_sigma_yaw_rad = 0.0034906585039886592;  ///< 1-sigma of dphi then (0.2 deg) [rad]
  double gate_chi2 = 11.34;  ///< reject a registration when r^T S^-1 r exceeds this (chi^2_3, 99 %)
  /// Clone mode: Gauss-Newton iterations of the iterated update (IEKF), which re-propagates the
  /// state since the last update from the updated estimate (k_s, k_b, the interval's slip and the
  /// accumulated process noise are variables) and relinearises h there; the gate then tests the
  /// last linearisation's innovation. 1: the EKF's single update. naive and rpe never iterate.
  int update_iterations = 10;
  double iteration_tolerance = 1e-9;      ///< ... stop when no state entry moves more [m, rad, 1]
  /// Registration rows enter as motions in the level frame of their earlier step: each row's
  /// rigid motion is turned by that step's tilt (roll and pitch relative to the first step, chained
  /// from the converged rows' rotations) before its x, y and yaw are taken. On a slope the planar
  /// part of a motion alone measures yaw about the tilted rover axis; a pitch change of b at a tilt
  /// of t puts about b t of false yaw into every row (methods.md §2.5). false: the planar part.
  bool level_registration = true;
  /// Rows that end at the same step (register --pairs-back 2) share that step's map, so their
  /// errors correlate (paper-35: 0.43 between a row from two steps back and the two consecutive
  /// rows); each of n such converged rows enters with its covariance times n, covariance
  /// intersection's bound for an unknown correlation (paper-35 EKF ANEES 11.5 -> 6.0 with 2 back,
  /// 5.3 with 1 back). false: the rows as independent.
  bool intersect_shared_rows = true;
  bool use_degenerate_observable = true;  ///< use a degenerate row in its observable directions
  double observable_sigma_xy_m = 0.05;    ///< ... those with 1-sigma below this (methods.md §2.4) [m]
  double observable_sigma_yaw_rad = 0.017453292519943295;  ///< ... and this (1 deg) [rad]
  /// Without estimate_slip_track: 1-sigma of a slip s that is constant over each interval between
  /// updates and scales both wheels' ground rotation by (1 - s), turns included (methods.md §3.7's
  /// slip model). Its variance grows as the interval squared, as a bias's does; an iterated update
  /// estimates it for the interval (then marginalises it). 0: none. With estimate_slip_track k_s
  /// and k_b model slip instead, and this is unused. Default: the rms of §3.7's U[0, 25 %] slip
  /// about no slip, 0.25 / sqrt(3).
  double slip_bias_sigma = 0.14;
  bool estimate_slip_track = false;  ///< augment with k_s (1 - slip) and k_b (1 / chi), §3.5
  double q_slip = 1e-6;      ///< k_s random walk [1/rad of mean absolute wheel rotation]
  double q_track = 1e-6;     ///< k_b random walk [1/rad of mean absolute wheel rotation]
  double sigma_slip0 = 0.2;  ///< initial 1-sigma of k_s (starts at 1)
  double sigma_track0 = 0.3; ///< initial 1-sigma of k_b, relative: sigma(k_b) = sigma_track0 / chi

  /// Throws InputError naming the key when a value is out of range (NaN fails every check).
  void check() const;
};

/// One odometry step's estimate.
struct EkfStep {
  long long step = 0;
  double time_s = 0.0;
  double alpha_rad = 0.0;  ///< (left_rad + right_rad) / 2 of the odometry row [rad]
  PlanarState state;       ///< [X, Y, phi] after the updates at this step
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of [X, Y, phi] [m^2, m rad, rad^2]
};

/// Something the log should say about a registration row or a step.
struct EkfEvent {
  enum class Kind { kGated, kDegenerate, kNotConverged, kMissing };
  Kind kind = Kind::kMissing;
  long long step = 0;  ///< the step the row ends at (the later of from, to), or the missing step
  int line = 0;        ///< the row's line in registration.csv (0: none)
  double chi2 = 0.0;   ///< r^T S^-1 r for kGated
};

struct EkfResult {
  std::vector<EkfStep> steps;  ///< one per odometry row, in step order
  std::size_t used = 0;        ///< registration rows that updated the filter
  std::size_t gated = 0;       ///< rejected by the Mahalanobis gate (outliers)
  std::size_t degenerate = 0;  ///< skipped: flagged degenerate, no direction observable
  std::size_t partial = 0;     ///< flagged degenerate, used in its observable directions (of `used`/`gated`)
  std::size_t not_converged = 0;  ///< skipped: registration did not converge
  /// Image steps after the first that no row ends at: run_ekf's image_steps, or (none given)
  /// the steps some row names.
  std::size_t missing = 0;
  std::vector<EkfEvent> events;   ///< in step order
  /// Final k_s, k_b and their covariance (only with estimate_slip_track; else 1, 1/chi, zero).
  Eigen::Vector2d slip_track = Eigen::Vector2d::Ones();
  Eigen::Matrix2d slip_track_covariance = Eigen::Matrix2d::Zero();
};

/// Runs the filter over the odometry rows (the world frame is the first row's pose) and the
/// registration rows. A row (from, to) updates the filter at the later of its two steps; the
/// earlier step's posterior is cloned when it is reached (every row's earlier step is cloned,
/// usable or not, methods.md §3.4). A row from a later to an earlier step is inverted. Rows
/// that are not converged are skipped; degenerate rows are used only in their observable
/// directions (none when the row has no covariance); a step without a row simply propagates. With no registration rows this is dead reckoning with its covariance.
///
/// Throws InputError naming the file and row on: odometry steps out of order or repeated,
/// non-finite odometry, a registration row naming an unknown step, from == to, a step pair
/// measured twice, non-finite deltas or covariance, a planar covariance that is not positive
/// definite; and options.check()'s errors. `image_steps` are the steps that have images (a
/// dataset's every odometry step); empty: the steps some registration row names. Each one after
/// the first that no row ends at is counted as missing and reported as a kMissing event.
EkfResult run_ekf(const std::vector<io::OdometryRow>& odometry,
                  const std::vector<io::RegistrationRow>& registrations,
                  const WheelGeometry& geometry, const EkfOptions& options,
                  const std::string& odometry_file = "odometry.csv",
                  const std::string& registration_file = "registration.csv",
                  const std::vector<long long>& image_steps = {});

/// The planar measurement of a registration row (methods.md §2.5): (t_x, t_y, atan2(R_10, R_00))
/// of T_from_to, and its 3x3 covariance from the x, y, yaw terms of the row's covariance (or the
/// options' sigmas when the row has none).
Eigen::Vector3d planar_delta(const io::RegistrationRow& row);
Eigen::Matrix3d planar_delta_covariance(const io::RegistrationRow& row, const EkfOptions& options);

/// The clone measurement h(x, x_c) (methods.md §3.4): the pose x in the frame of the clone x_c,
/// [c dX + s dY, -s dX + c dY, wrap(phi - phi_c)], with its Jacobians (3x3 each) when asked.
Eigen::Vector3d relative_pose(const Eigen::Vector3d& x, const Eigen::Vector3d& x_c,
                              Eigen::Matrix3d* H_x = nullptr, Eigen::Matrix3d* H_c = nullptr);

/// x_j (+) delta in world axes (the naive and rpe measurement), with J = d/dx_j when asked.
Eigen::Vector3d compose_planar(const Eigen::Vector3d& x_j, const Eigen::Vector3d& delta,
                               Eigen::Matrix3d* J = nullptr);

/// One propagation of the augmented state [X, Y, phi, k_s, k_b] over wheel increments (rad),
/// in the sub-steps of propagate_arc, with Delta s = k_s R Delta alpha and Delta phi =
/// k_b R Delta theta_d / B_geom (methods.md §3.5); Phi (5x5) receives the exact Jacobian.
Eigen::Matrix<double, 5, 1> propagate_augmented(const Eigen::Matrix<double, 5, 1>& x,
                                                double dtheta_l_rad, double dtheta_r_rad,
                                                const WheelGeometry& geometry,
                                                double max_substep_rad = 0.5,
                                                Eigen::Matrix<double, 5, 5>* Phi = nullptr);

}  // namespace roverkit::fusion
