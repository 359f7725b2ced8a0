#pragma once
/// @file NaN-safe pose matchers that explain failures (style.md practice 11).

#include <gmock/gmock.h>

#include <Eigen/Geometry>
#include <ostream>

#include "roverkit/core/pose.hpp"

namespace roverkit::testing {

struct PoseTolerance {
  double rot_rad;
  double trans_m;
};
constexpr PoseTolerance kTightPose{1e-9, 1e-9};

/// Rotation angle [rad] and translation distance [m] between two poses.
void pose_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double& rot_rad,
                     double& trans_m);

MATCHER_P2(PoseNear, expected, tol, "") {
  double dr = 0, dt = 0;
  pose_difference(expected, arg, dr, dt);
  *result_listener << dr << " rad, " << dt << " m off";
  return dr <= tol.rot_rad && dt <= tol.trans_m;  // false when either value is NaN
}

/// Seeded random poses plus the awkward ones: identity, 180 degree turns, heading near +-pi.
std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> test_poses(
    unsigned seed, int random_count);

}  // namespace roverkit::testing
