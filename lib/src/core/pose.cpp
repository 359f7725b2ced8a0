#include "roverkit/core/pose.hpp"

#include <Eigen/SVD>
#include <cmath>

namespace roverkit {

double wrap_to_pi(double a) {
  if (!std::isfinite(a)) return a;
  // remainder() gives [-pi, pi]; move -pi to +pi so the range is (-pi, pi].
  double w = std::remainder(a, 2.0 * M_PI);
  if (w <= -M_PI) w += 2.0 * M_PI;
  return w;
}

double rotation_angle(const Eigen::Matrix3d& R) {
  // atan2 of |axis-part| and trace-part is accurate over the whole range (acos is not near 0).
  const Eigen::Vector3d v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double s = 0.5 * v.norm();
  const double c = 0.5 * (R.trace() - 1.0);
  return std::atan2(s, c);
}

Pose2 planar_from_pose(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  return {T.translation().x(), T.translation().y(), std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Isometry3d pose_from_planar(const Pose2& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p.phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.x, p.y, 0.0);
  return T;
}

Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.phi), s = std::sin(a.phi);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrap_to_pi(a.phi + b.phi)};
}

Pose2 inverse(const Pose2& a) {
  const double c = std::cos(a.phi), s = std::sin(a.phi);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, wrap_to_pi(-a.phi)};
}

Eigen::Isometry3d pose_from_xyzrpy(const Vector6d& v) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = v.head<3>();
  return T;
}

Vector6d xyzrpy_from_pose(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  Vector6d v;
  v.head<3>() = T.translation();
  // ZYX: R = Rz(y) Ry(p) Rx(r). pitch = asin(-R20), computed with atan2 for accuracy.
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  double roll, yaw;
  if (std::hypot(R(0, 0), R(1, 0)) < 1e-12) {  // gimbal lock: put everything into yaw
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  } else {
    // Roll from Rz(yaw)^T R = Ry(pitch) Rx(roll), not from R(2,1), R(2,2): near gimbal lock those
    // are tiny and roll and yaw would each carry an error of eps / cos(pitch).
    yaw = std::atan2(R(1, 0), R(0, 0));
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    roll = std::atan2(sy * R(0, 2) - cy * R(1, 2), cy * R(1, 1) - sy * R(0, 1));
  }
  v[3] = roll;
  v[4] = pitch;
  v[5] = yaw;
  return v;
}

Eigen::Isometry3d pose_from_tq(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

Eigen::Quaterniond canonical_quaternion(const Eigen::Isometry3d& T) {
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace roverkit
