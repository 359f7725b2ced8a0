#pragma once
/// @file Triangulating one point from two posed cameras (methods.md §5.5), for any CameraModel:
/// the linear least-squares point closest to both observed rays, then Gauss–Newton steps on the
/// reprojection error, the ray miss distance, and the covariance for a pixel sigma.
///
/// Each camera is a model plus the pose of its optical frame in the common frame F (a rig's
/// T_rover_camera; a CAHV or CAHVOR model's own T_frame_camera(), F being the model's frame), so
/// pinhole, CAHV and CAHVOR cameras mix freely. The Jacobians are central differences of
/// CameraModel::project (relative step 1e-6, good to ~1e-9 relative), which changes neither the
/// fixed point nor, measurably, the covariance.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>

#include "roverkit/camera/camera_model.hpp"
#include "roverkit/camera/stereo_rig.hpp"

namespace roverkit::camera {

struct TriangulationOptions {
  double pixel_sigma_px = 0.3;  ///< 1-sigma pixel noise, both axes, both cameras [px]
  int gauss_newton_steps = 5;   ///< at most; stops earlier when the step is below 1e-12 of range
  double reject_sigmas = 3.0;   ///< residuals beyond this many sigma make `consistent` false
  /// Throws InputError unless pixel_sigma_px > 0, gauss_newton_steps >= 0, reject_sigmas > 0.
  void check() const;
};

struct Triangulation {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d point = Eigen::Vector3d::Constant(kNaN);  ///< in the common frame F [m]
  /// Sigma_P = (J' Sigma_px^-1 J)^-1 at the point, J the 4x3 pixel Jacobian [m^2].
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Constant(kNaN);
  double miss_distance_m = kNaN;  ///< closest approach of the two observed rays [m]
  Eigen::Vector2d residual_left_px = Eigen::Vector2d::Constant(kNaN);   ///< observed - predicted
  Eigen::Vector2d residual_right_px = Eigen::Vector2d::Constant(kNaN);  ///< [px]
  double range_left_m = kNaN;  ///< distance from each optical centre [m]
  double range_right_m = kNaN;
  int iterations = 0;  ///< Gauss–Newton steps taken
  /// False when a pixel has no ray, the rays are parallel (within 1e-12 rad) or diverge, or the
  /// point does not project into both cameras; the other fields are then NaN.
  bool valid = false;
  /// valid, and every residual component within reject_sigmas * pixel_sigma_px.
  bool consistent = false;
};

/// Triangulates one correspondence. Frames: p_F = T_frame_left * p_left_camera, likewise right.
Triangulation triangulate(const CameraModel& left, const Eigen::Isometry3d& T_frame_left,
                          const Eigen::Vector2d& pixel_left, const CameraModel& right,
                          const Eigen::Isometry3d& T_frame_right,
                          const Eigen::Vector2d& pixel_right,
                          const TriangulationOptions& options = {});

/// The same for two rig cameras: the point in the rover frame.
Triangulation triangulate(const RigCamera& left, const Eigen::Vector2d& pixel_left,
                          const RigCamera& right, const Eigen::Vector2d& pixel_right,
                          const TriangulationOptions& options = {});

}  // namespace roverkit::camera
