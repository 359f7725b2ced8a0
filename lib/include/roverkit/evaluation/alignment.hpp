#pragma once
/// @file Aligning an estimated trajectory to a reference before measuring absolute error.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "roverkit/core/trajectory.hpp"

namespace roverkit::evaluation {

enum class AlignmentMode {
  kNone,   ///< compare as given
  kFirst,  ///< make the first estimated pose equal the first reference pose
  /// Move the first estimated pose onto the first reference position and turn it about the
  /// world z axis onto its yaw (atan2(R_10, R_00)), keeping the estimate's roll and pitch: for
  /// planar estimates in a level world (dead reckoning, the EKF), which `first` would tilt by
  /// the reference's starting attitude (paper-35: 0.8 deg roll, 1 deg pitch, 4 cm in height at 2
  /// m).
  kFirstYaw,
  kSE3,   ///< rigid least-squares fit of the positions (Horn/Umeyama without scale), as evo -a
  kSim3,  ///< similarity fit (Umeyama with scale), as evo -as, for monocular estimates
};
AlignmentMode parse_alignment_mode(const std::string& name);  ///< "none|first|first-yaw|se3|sim3"
std::string to_string(AlignmentMode mode);

/// p_ref = scale * R * p_est + t, with T_ref_est = [R | t].
struct Alignment {
  Eigen::Isometry3d T_ref_est = Eigen::Isometry3d::Identity();
  double scale = 1.0;
  /// Applies the alignment to an estimated pose T_world_est-body, giving it in the reference
  /// world: rotation R * R_est, translation scale * R * t_est + t.
  Eigen::Isometry3d apply(const Eigen::Isometry3d& T_est) const;
};

/// Umeyama (1991): the similarity (or rigid, with_scale = false) transform minimising
/// sum |ref_i - (s R est_i + t)|^2. Needs >= 3 non-collinear points for a unique rotation
/// (fewer: ComputationError); points are columns [m].
Alignment umeyama(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& ref, bool with_scale);

/// The alignment of `est` onto `ref`, which hold matched poses (same size, same order).
Alignment align_trajectories(const Trajectory& est, const Trajectory& ref, AlignmentMode mode);

}  // namespace roverkit::evaluation
