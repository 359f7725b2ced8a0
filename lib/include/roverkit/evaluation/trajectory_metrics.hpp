#pragma once
/// @file Trajectory error metrics, computed as the reference tools do:
/// - ATE (absolute trajectory error): position error after alignment (TUM evaluate_ate, evo ape).
/// - RPE (relative pose error): E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) over pose pairs (i, j) a fixed
///   delta apart; pairs chosen as TUM evaluate_rpe --fixed_delta (every i), or as evo's
///   consecutive pairs.
/// - The KITTI odometry metric (devkit evaluate_odometry.cpp): segments of given lengths from
///   every 10th frame, translational error in % and rotational error in deg/m.
/// - Final position and heading error, and the maximum position error along the path.

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "roverkit/core/trajectory.hpp"
#include "roverkit/evaluation/alignment.hpp"
#include "roverkit/evaluation/association.hpp"

namespace roverkit::evaluation {

/// Summary statistics of a list of errors, as evo computes them (std is the population std).
struct ErrorStats {
  std::size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
};
/// Statistics of `errors` (empty: count 0 and NaN values).
ErrorStats error_stats(std::vector<double> errors);

enum class DeltaUnit { kFrames, kMetres, kSeconds };
DeltaUnit parse_delta_unit(const std::string& name);  ///< "frames|m|s"
enum class RpePairs {
  kAll,          ///< TUM fixed-delta: every i, j = closest to index_i + delta (not the last)
  kConsecutive,  ///< evo: non-overlapping consecutive pairs (path reset each time delta is reached)
};
RpePairs parse_rpe_pairs(const std::string& name);  ///< "all|consecutive"

/// Pose-pair indices into a trajectory for a fixed delta; "m" measures the path along `poses`.
std::vector<std::pair<std::size_t, std::size_t>> rpe_pairs(const Trajectory& poses, double delta,
                                                           DeltaUnit unit, RpePairs mode);

struct RpeResult {
  ErrorStats trans;    ///< |t(E)| [m]
  ErrorStats rot_deg;  ///< angle(R(E)) [deg]
};
/// RPE of matched trajectories (same size) over the given pairs.
RpeResult relative_pose_error(const Trajectory& est, const Trajectory& ref,
                              const std::vector<std::pair<std::size_t, std::size_t>>& pairs);

struct KittiSegmentError {
  double length_m = 0;
  std::size_t segments = 0;
  double trans_percent = 0;  ///< mean t_err / length * 100
  double rot_deg_per_m = 0;  ///< mean r_err / length [deg/m]
};
struct KittiResult {
  std::size_t segments = 0;
  double trans_percent = 0;
  double rot_deg_per_m = 0;
  std::vector<KittiSegmentError> per_length;
};
/// The KITTI odometry metric of matched trajectories (devkit logic: first frames every
/// `step_frames`, last frame the first whose path exceeds first + length).
KittiResult kitti_metric(const Trajectory& est, const Trajectory& ref,
                         const std::vector<double>& lengths_m, std::size_t step_frames = 10);

/// Everything evaluate-trajectory reports.
struct EvaluationOptions {
  AlignmentMode align = AlignmentMode::kSE3;  ///< see AlignmentMode
  double max_difference_s = 0.02;  ///< association bound [s] (TUM tools' default)
  double offset_s = 0.0;           ///< added to estimate stamps [s]
  double delta = 1.0;              ///< RPE delta, in delta_unit
  DeltaUnit delta_unit = DeltaUnit::kFrames;
  RpePairs rpe_pairs = RpePairs::kAll;
  bool kitti = false;              ///< also compute the KITTI metric
  std::vector<double> kitti_lengths_m = {100, 200, 300, 400, 500, 600, 700, 800};
};

struct EvaluationReport {
  std::size_t estimate_poses = 0, reference_poses = 0, matched = 0;
  Alignment alignment;
  ErrorStats ate;              ///< position error after alignment [m]
  ErrorStats ate_rot_deg;      ///< rotation error after alignment [deg]
  std::size_t rpe_pair_count = 0;
  RpeResult rpe;
  double final_position_m = 0;     ///< |p_ref - p_est| at the last matched pose [m]
  double final_horizontal_m = 0;   ///< ... its part in the world x-y plane (planar estimates) [m]
  double final_heading_deg = 0;    ///< wrapped yaw difference (about world z) there [deg]
  double final_rotation_deg = 0;   ///< full rotation angle between the poses there [deg]
  double max_error_m = 0;          ///< maximum position error along the path [m]
  double max_error_stamp = 0;      ///< where it occurs (reference stamp)
  double max_horizontal_error_m = 0;  ///< maximum of the error's world x-y part along the path [m]
  double reference_length_m = 0;   ///< path length of the matched reference [m]
  std::optional<KittiResult> kitti;
  /// With a planar covariance per estimate pose (fuse-odometry's sidecar): the NEES
  /// e^T P^-1 e of (x, y, yaw) at each matched pose but the estimate's first (methods.md §3.6),
  /// P turned by the alignment's yaw; ANEES is their mean (not divided by the dimension: ideal 3).
  bool has_covariance = false;
  std::size_t nees_count = 0;
  double anees = std::numeric_limits<double>::quiet_NaN();
  double nees_median = std::numeric_limits<double>::quiet_NaN();
  /// Per matched pose, for plots: reference stamp, position error [m], aligned estimate and
  /// reference positions.
  std::vector<double> stamps, errors_m;
  Eigen::Matrix3Xd est_positions, ref_positions;
};

/// Associates, aligns and measures. Throws ComputationError when fewer than 2 poses match
/// (or fewer than 3 for se3/sim3 alignment). `covariance`, when given, holds the planar
/// (x, y, phi) covariance of every estimate pose in order (the report's NEES); InputError when
/// its size differs from the estimate's.
EvaluationReport evaluate_trajectory(const Trajectory& estimate, const Trajectory& reference,
                                     const EvaluationOptions& options,
                                     const std::vector<Eigen::Matrix3d>* covariance = nullptr);

/// The report as YAML (keys ate, rpe, final, max_error, ...; numbers to 17 digits).
std::string report_yaml(const EvaluationReport& report, const EvaluationOptions& options);

}  // namespace roverkit::evaluation
