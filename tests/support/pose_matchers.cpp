#include "pose_matchers.hpp"

#include <cmath>
#include <random>

namespace roverkit::testing {

void pose_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double& rot_rad,
                     double& trans_m) {
  rot_rad = rotation_angle(a.linear().transpose() * b.linear());
  trans_m = (a.translation() - b.translation()).norm();
  if (!a.matrix().allFinite() || !b.matrix().allFinite()) {
    rot_rad = trans_m = std::numeric_limits<double>::quiet_NaN();
  }
}

std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> test_poses(
    unsigned seed, int random_count) {
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> poses;
  poses.push_back(Eigen::Isometry3d::Identity());
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1, 1, 1).normalized()};
  for (const Eigen::Vector3d& axis : axes) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(M_PI, axis).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.5, -1.0, 2.0);
    poses.push_back(T);
  }
  for (const double yaw : {M_PI - 1e-9, -M_PI + 1e-9, M_PI}) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    poses.push_back(T);
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int i = 0; i < random_count; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    T.linear() = Eigen::AngleAxisd(u(rng), axis).toRotationMatrix();
    T.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 10.0;
    poses.push_back(T);
  }
  return poses;
}

}  // namespace roverkit::testing
