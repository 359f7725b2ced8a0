// Exact-arc wheel odometry (methods.md §3.2, §3.7): straight line, circle, point turn, reversing,
// the Jacobian against numeric differentiation, angle wrapping.
#include <gtest/gtest.h>

#include <cmath>

#include "roverkit/fusion/wheel_odometry.hpp"

namespace roverkit::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;
const WheelGeometry kGeom{0.1, 0.5, 1.45};

TEST(WheelOdometry, StraightLineIsExact) {
  const PlanarState s = propagate_arc({}, 100.0, 100.0, kGeom);
  EXPECT_NEAR(s.x_m, 10.0, 1e-12);
  EXPECT_NEAR(s.y_m, 0.0, 1e-12);
  EXPECT_NEAR(s.phi_rad, 0.0, 1e-15);
}

TEST(WheelOdometry, ConstantDifferenceDrawsACircleThatCloses) {
  // u = dtheta_d / dalpha constant: radius B_eff / u. One full circle: dphi = 2 pi.
  const double u = 0.2;
  const double alpha = 2.0 * kPi * kGeom.effective_track_m() / (kGeom.wheel_radius_m * u);
  const double dd = u * alpha;
  PlanarState s;
  // In many increments, as odometry rows come.
  const int n = 997;
  double max_radius_error = 0.0;
  const double radius = kGeom.effective_track_m() / u;
  for (int i = 0; i < n; ++i) {
    s = propagate_arc(s, (alpha - 0.5 * dd) / n, (alpha + 0.5 * dd) / n, kGeom);
    max_radius_error = std::max(max_radius_error, std::abs(std::hypot(s.x_m, s.y_m - radius) - radius));
  }
  EXPECT_NEAR(s.x_m, 0.0, 1e-9);
  EXPECT_NEAR(s.y_m, 0.0, 1e-9);
  EXPECT_NEAR(s.phi_rad, 0.0, 1e-9);
  EXPECT_LT(max_radius_error, 1e-9);
}

TEST(WheelOdometry, PointTurnTurnsInPlace) {
  const double dd = (kPi / 2.0) * kGeom.effective_track_m() / kGeom.wheel_radius_m;
  const PlanarState s = propagate_arc({1.0, 2.0, 0.3}, -0.5 * dd, 0.5 * dd, kGeom);
  EXPECT_NEAR(s.x_m, 1.0, 1e-15);
  EXPECT_NEAR(s.y_m, 2.0, 1e-15);
  EXPECT_NEAR(s.phi_rad, 0.3 + kPi / 2.0, 1e-12);
}

TEST(WheelOdometry, ReversingAtNinetyDegreesMovesAlongMinusY) {
  const PlanarState s = propagate_arc({0.0, 0.0, -kPi / 2.0}, -10.0, -10.0, kGeom);
  EXPECT_NEAR(s.x_m, 0.0, 1e-12);
  EXPECT_NEAR(s.y_m, 1.0, 1e-12);  // facing -y, backwards: +y
}

TEST(WheelOdometry, HeadingWrapsToMinusPiPi) {
  const double dd = kPi * kGeom.effective_track_m() / kGeom.wheel_radius_m;  // +180 deg
  const PlanarState s = propagate_arc({0.0, 0.0, 0.5}, -0.5 * dd, 0.5 * dd, kGeom);
  EXPECT_NEAR(s.phi_rad, 0.5 - kPi, 1e-12);
  EXPECT_LE(s.phi_rad, kPi);
  EXPECT_GT(s.phi_rad, -kPi);
}

TEST(WheelOdometry, JacobianMatchesNumericDifferentiation) {
  const PlanarState s0{0.4, -0.2, 2.9};
  Eigen::Matrix3d Phi;
  propagate_arc(s0, 3.1, 4.7, kGeom, 0.5, &Phi);
  const double h = 1e-6;
  for (int j = 0; j < 3; ++j) {
    PlanarState a = s0, b = s0;
    double* pa = j == 0 ? &a.x_m : j == 1 ? &a.y_m : &a.phi_rad;
    double* pb = j == 0 ? &b.x_m : j == 1 ? &b.y_m : &b.phi_rad;
    *pa += h;
    *pb -= h;
    const PlanarState fa = propagate_arc(a, 3.1, 4.7, kGeom);
    const PlanarState fb = propagate_arc(b, 3.1, 4.7, kGeom);
    EXPECT_NEAR((fa.x_m - fb.x_m) / (2 * h), Phi(0, j), 1e-7);
    EXPECT_NEAR((fa.y_m - fb.y_m) / (2 * h), Phi(1, j), 1e-7);
    EXPECT_NEAR(std::remainder(fa.phi_rad - fb.phi_rad, 2 * kPi) / (2 * h), Phi(2, j), 1e-7);
  }
}

TEST(WheelOdometry, DeadReckoningStartsAtTheOriginWithTheRowTimes) {
  std::vector<io::OdometryRow> rows = {{0, 0.5, 1.0, 2.0}, {1, 1.5, 11.0, 12.0}, {2, 2.5, 11.0, 12.0}};
  const Trajectory t = dead_reckoning(rows, kGeom);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t.stamps[0], 0.5);
  EXPECT_TRUE(t.poses[0].isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_NEAR(t.poses[1].translation().x(), 1.0, 1e-12);
  EXPECT_NEAR(t.poses[2].translation().x(), 1.0, 1e-12);
}

}  // namespace
}  // namespace roverkit::fusion
