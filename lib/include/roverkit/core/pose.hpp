#pragma once
/// @file Poses and frames. Transforms are named by the frames they connect: `T_a_b` maps a point
/// in frame b into frame a (p_a = T_a_b * p_b), so T_a_c = T_a_b * T_b_c. Metres and radians.
/// Roll-pitch-yaw are ZYX Euler angles: R = Rz(yaw) * Ry(pitch) * Rx(roll).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roverkit {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Wraps an angle to (-pi, pi] [rad].
double wrap_to_pi(double angle_rad);

/// Degrees <-> radians (degrees only in human-facing text and `_deg` keys).
constexpr double deg_to_rad(double deg) { return deg * 0.017453292519943295; }
constexpr double rad_to_deg(double rad) { return rad * 57.295779513082321; }

/// Angle of a rotation (the norm of its rotation vector), in [0, pi] [rad]. Robust near 0 and pi.
double rotation_angle(const Eigen::Matrix3d& R);

/// A planar pose in the world (or a previous body) frame: position [m], heading phi [rad],
/// counter-clockwise from +x, wrapped to (-pi, pi].
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double phi = 0.0;
};

/// The planar part of a 3-D pose: (t_x, t_y, atan2(R_10, R_00)) (methods.md 2.5).
Pose2 planar_from_pose(const Eigen::Isometry3d& T);
/// A 3-D pose with z = roll = pitch = 0 from a planar one.
Eigen::Isometry3d pose_from_planar(const Pose2& p);
/// Planar composition a * b and inverse, consistent with the 3-D ones.
Pose2 compose(const Pose2& a, const Pose2& b);
Pose2 inverse(const Pose2& a);

/// (x, y, z, roll, pitch, yaw) [m, rad] <-> pose, ZYX convention.
Eigen::Isometry3d pose_from_xyzrpy(const Vector6d& xyzrpy);
Vector6d xyzrpy_from_pose(const Eigen::Isometry3d& T);

/// A pose from translation and unit quaternion; the quaternion is normalised, and a zero or
/// non-finite one is rejected by the callers that read files.
Eigen::Isometry3d pose_from_tq(const Eigen::Vector3d& t, const Eigen::Quaterniond& q);
/// The rotation of T as a unit quaternion with w >= 0 (so text diffs stay quiet).
Eigen::Quaterniond canonical_quaternion(const Eigen::Isometry3d& T);

/// True when every entry of the matrix is finite.
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

/// Rebuilds an exactly orthonormal rotation from a nearly orthonormal 3x3 (nearest, via SVD);
/// used when reading 3x4/4x4 matrices from text with limited digits.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M);

}  // namespace roverkit
