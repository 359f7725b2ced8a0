// Unit tests of the core module: poses (property tests, style.md practice 12), typed errors,
// logging and progress on stderr, and range maps.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <locale>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "pose_matchers.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/core/ordered_parallel.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/core/progress.hpp"
#include "roverkit/core/range_map.hpp"
#include "roverkit/core/version.hpp"

namespace roverkit {
namespace {

using roverkit::testing::PoseNear;
using roverkit::testing::PoseTolerance;
using roverkit::testing::test_poses;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr PoseTolerance kTight{1e-9, 1e-9};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Explicit elementary rotations, written out (not through Eigen's AngleAxis).
Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

Vector6d xyzrpy(double x, double y, double z, double roll, double pitch, double yaw) {
  Vector6d v;
  v << x, y, z, roll, pitch, yaw;
  return v;
}

bool in_wrapped_range(double w) { return w > -M_PI && w <= M_PI; }

// ---------------------------------------------------------------------------------------------
// wrap_to_pi

TEST(WrapToPi, BoundariesMapIntoHalfOpenInterval) {
  EXPECT_EQ(wrap_to_pi(0.0), 0.0);
  EXPECT_EQ(wrap_to_pi(M_PI), M_PI);
  EXPECT_EQ(wrap_to_pi(-M_PI), M_PI);  // -pi is outside (-pi, pi]: it becomes +pi
  EXPECT_EQ(wrap_to_pi(3 * M_PI), M_PI);
  EXPECT_EQ(wrap_to_pi(-3 * M_PI), M_PI);
  EXPECT_EQ(wrap_to_pi(2 * M_PI), 0.0);
  EXPECT_EQ(wrap_to_pi(-2 * M_PI), 0.0);
  EXPECT_DOUBLE_EQ(wrap_to_pi(M_PI + 0.5), -M_PI + 0.5);
  EXPECT_DOUBLE_EQ(wrap_to_pi(-M_PI - 0.5), M_PI - 0.5);
  EXPECT_DOUBLE_EQ(wrap_to_pi(0.25 + 4 * M_PI), 0.25);
  // Just inside the boundaries: unchanged.
  EXPECT_EQ(wrap_to_pi(std::nextafter(M_PI, 0.0)), std::nextafter(M_PI, 0.0));
  EXPECT_EQ(wrap_to_pi(std::nextafter(-M_PI, 0.0)), std::nextafter(-M_PI, 0.0));
}

TEST(WrapToPi, PropertiesOverManyAngles) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  for (int i = 0; i < 2000; ++i) {
    const double a = u(rng);
    const double w = wrap_to_pi(a);
    ASSERT_TRUE(in_wrapped_range(w)) << "a = " << a << ", w = " << w;
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12) << a;
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12) << a;
    // a - w is a whole number of turns.
    const double turns = (a - w) / (2 * M_PI);
    EXPECT_NEAR(turns, std::round(turns), 1e-12) << a;
    EXPECT_EQ(wrap_to_pi(w), w) << "idempotent for " << a;
  }
}

TEST(WrapToPi, LargeValues) {
  for (const double a : {1e6, -1e6, 1e10, -1e10, 123456789.123, 1e15}) {
    const double w = wrap_to_pi(a);
    EXPECT_TRUE(in_wrapped_range(w)) << a << " -> " << w;
    // Exact reduction modulo the double 2*M_PI; compare with the true angle loosely (2*M_PI is
    // not 2 pi, so many turns accumulate a small offset).
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-6 * std::max(1.0, std::abs(a) * 1e-10)) << a;
  }
  // 5 * M_PI is an odd multiple of the double M_PI exactly: it lands on +pi.
  EXPECT_EQ(wrap_to_pi(5 * M_PI), M_PI);
  EXPECT_EQ(wrap_to_pi(-5 * M_PI), M_PI);
}

TEST(WrapToPi, NonFinitePassesThrough) {
  EXPECT_TRUE(std::isnan(wrap_to_pi(kNaN)));
  EXPECT_EQ(wrap_to_pi(kInf), kInf);
}

TEST(Degrees, Conversions) {
  EXPECT_DOUBLE_EQ(deg_to_rad(180.0), M_PI);
  EXPECT_DOUBLE_EQ(rad_to_deg(M_PI / 2), 90.0);
  EXPECT_DOUBLE_EQ(rad_to_deg(deg_to_rad(-37.5)), -37.5);
  static_assert(deg_to_rad(0.0) == 0.0, "constexpr");
}

// ---------------------------------------------------------------------------------------------
// rotation_angle

TEST(RotationAngle, MatchesAngleAxisFromZeroToPi) {
  const double angles[] = {0.0,  1e-15, 1e-12,         1e-9,          1e-6,         1e-3,
                           0.1,  0.5,   1.0,           2.0,           3.0,          M_PI - 1e-3,
                           M_PI - 1e-6, M_PI - 1e-9, M_PI - 1e-12, M_PI};
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    for (const double theta : angles) {
      const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, axis).toRotationMatrix();
      const double got = rotation_angle(R);
      // Relative accuracy near 0, absolute near pi.
      EXPECT_NEAR(got, theta, 1e-9 * theta + 1e-14) << "theta " << theta << " axis " << axis.transpose();
      EXPECT_GE(got, 0.0);
      EXPECT_LE(got, M_PI);
      // Negative angles about the same axis have the same (positive) angle.
      EXPECT_NEAR(rotation_angle(Eigen::AngleAxisd(-theta, axis).toRotationMatrix()), theta,
                  1e-9 * theta + 1e-14);
    }
  }
}

TEST(RotationAngle, OverTestPoses) {
  const auto poses = test_poses(11, 200);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Matrix3d R = poses[i].linear();
    const double expected = Eigen::AngleAxisd(R).angle();
    EXPECT_NEAR(rotation_angle(R), std::min(expected, 2 * M_PI - expected), 1e-9) << "case " << i;
    // The angle of R^T R is zero; the angle of R equals that of its inverse.
    EXPECT_NEAR(rotation_angle(R.transpose() * R), 0.0, 1e-12) << "case " << i;
    EXPECT_NEAR(rotation_angle(R.transpose()), rotation_angle(R), 1e-12) << "case " << i;
  }
}

TEST(RotationAngle, OneEightyDegreeTurns) {
  for (const Eigen::Vector3d& axis :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1),
        Eigen::Vector3d(1, 1, 1).normalized(), Eigen::Vector3d(0.3, -0.4, 0.1).normalized()}) {
    EXPECT_NEAR(rotation_angle(Eigen::AngleAxisd(M_PI, axis).toRotationMatrix()), M_PI, 1e-12);
  }
  EXPECT_DOUBLE_EQ(rotation_angle(Eigen::Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal())), M_PI);
}

// ---------------------------------------------------------------------------------------------
// Roll-pitch-yaw (ZYX: R = Rz(yaw) Ry(pitch) Rx(roll))

TEST(Xyzrpy, MatchesExplicitZyxConstruction) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ang(-M_PI + 1e-6, M_PI - 1e-6);
  std::uniform_real_distribution<double> pit(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3);
  std::uniform_real_distribution<double> pos(-20.0, 20.0);
  for (int i = 0; i < 300; ++i) {
    const Vector6d v = xyzrpy(pos(rng), pos(rng), pos(rng), ang(rng), pit(rng), ang(rng));
    const Eigen::Isometry3d T = pose_from_xyzrpy(v);
    const Eigen::Matrix3d expected = Rz(v[5]) * Ry(v[4]) * Rx(v[3]);
    EXPECT_TRUE(T.linear().isApprox(expected, 1e-12)) << "case " << i << "\n" << T.linear();
    EXPECT_EQ(T.translation(), v.head<3>());
    EXPECT_TRUE(T.matrix().row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)));
    // And back: the angles themselves come back (pitch inside (-pi/2, pi/2)).
    const Vector6d back = xyzrpy_from_pose(T);
    EXPECT_TRUE(back.isApprox(v, 1e-9)) << "case " << i << ": " << back.transpose() << " vs "
                                        << v.transpose();
  }
}

TEST(Xyzrpy, SingleAxisExamplesFollowRep103) {
  // Yaw 90 degrees: the body's +x points along world +y (counter-clockwise heading).
  const Eigen::Isometry3d yaw = pose_from_xyzrpy(xyzrpy(0, 0, 0, 0, 0, M_PI / 2));
  EXPECT_TRUE((yaw * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-15));
  // Pitch +90 degrees about y: +x goes to -z (nose down is positive pitch in REP 103).
  const Eigen::Isometry3d pitch = pose_from_xyzrpy(xyzrpy(0, 0, 0, 0, M_PI / 2, 0));
  EXPECT_TRUE((pitch * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitZ(), 1e-15));
  // Roll +90 degrees about x: +y goes to +z.
  const Eigen::Isometry3d roll = pose_from_xyzrpy(xyzrpy(0, 0, 0, M_PI / 2, 0, 0));
  EXPECT_TRUE((roll * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
  // Order: roll first, then pitch, then yaw (about the fixed axes).
  const Eigen::Isometry3d both = pose_from_xyzrpy(xyzrpy(1, 2, 3, M_PI / 2, 0, M_PI / 2));
  // y -> (roll) z -> (yaw about z) z; then + t.
  EXPECT_TRUE((both * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d(1, 2, 4), 1e-15));
}

TEST(Xyzrpy, RoundTripOverTestPoses) {
  const auto poses = test_poses(21, 300);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Vector6d v = xyzrpy_from_pose(poses[i]);
    EXPECT_TRUE(v.allFinite()) << "case " << i;
    EXPECT_TRUE(in_wrapped_range(v[3]) && in_wrapped_range(v[5])) << "case " << i;
    EXPECT_GE(v[4], -M_PI / 2) << "case " << i;
    EXPECT_LE(v[4], M_PI / 2) << "case " << i;
    EXPECT_THAT(pose_from_xyzrpy(v), PoseNear(poses[i], kTight)) << "case " << i;
  }
}

TEST(Xyzrpy, GimbalLockStillRoundTripsThePose) {
  for (const double pitch : {M_PI / 2, -M_PI / 2}) {
    for (const double roll : {0.0, 0.4, -1.2}) {
      const Vector6d v = xyzrpy(0.1, 0.2, 0.3, roll, pitch, 0.7);
      const Eigen::Isometry3d T = pose_from_xyzrpy(v);
      const Vector6d back = xyzrpy_from_pose(T);
      EXPECT_TRUE(back.allFinite());
      EXPECT_NEAR(back[4], pitch, 1e-7);
      EXPECT_THAT(pose_from_xyzrpy(back), PoseNear(T, kTight))
          << "pitch " << pitch << " roll " << roll << " -> " << back.transpose();
    }
  }
}

TEST(Xyzrpy, NearGimbalLockRoundTripsThePose) {
  // Close to, but not at, pitch = +-90 degrees: roll and yaw are each poorly determined, but the
  // rotation they make together must still come back.
  for (const double off : {1e-4, 1e-7, 1e-9, 1e-11, 1e-13}) {
    for (const double sign : {1.0, -1.0}) {
      const Vector6d v = xyzrpy(0, 0, 0, 0.3, sign * (M_PI / 2 - off), -2.1);
      const Eigen::Isometry3d T = pose_from_xyzrpy(v);
      EXPECT_THAT(pose_from_xyzrpy(xyzrpy_from_pose(T)), PoseNear(T, PoseTolerance{1e-9, 1e-12}))
          << "pitch off 90 degrees by " << off << ", sign " << sign;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Planar poses

TEST(Pose2, PlanarFromPoseTakesHeadingAndPosition) {
  const Eigen::Isometry3d T = pose_from_xyzrpy(xyzrpy(1.5, -2.5, 0.7, 0.0, 0.0, 2.0));
  const Pose2 p = planar_from_pose(T);
  EXPECT_DOUBLE_EQ(p.x, 1.5);
  EXPECT_DOUBLE_EQ(p.y, -2.5);
  EXPECT_NEAR(p.phi, 2.0, 1e-15);
  // With small roll and pitch the heading is the ZYX yaw.
  const Eigen::Isometry3d Ttilt = pose_from_xyzrpy(xyzrpy(0, 0, 0, 0.05, -0.08, -2.9));
  EXPECT_NEAR(planar_from_pose(Ttilt).phi, -2.9, 1e-12);
  // Heading near +-pi stays in (-pi, pi].
  EXPECT_TRUE(in_wrapped_range(planar_from_pose(pose_from_planar({0, 0, M_PI})).phi));
}

TEST(Pose2, PoseFromPlanarIsFlat) {
  const Eigen::Isometry3d T = pose_from_planar({3.0, 4.0, -1.0});
  EXPECT_EQ(T.translation(), Eigen::Vector3d(3.0, 4.0, 0.0));
  EXPECT_TRUE(T.linear().isApprox(Rz(-1.0), 1e-15));
  const Vector6d v = xyzrpy_from_pose(T);
  EXPECT_NEAR(v[3], 0.0, 1e-15);
  EXPECT_NEAR(v[4], 0.0, 1e-15);
  EXPECT_NEAR(v[5], -1.0, 1e-15);
}

TEST(Pose2, ComposeAndInverseAgreeWithThreeD) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> pos(-10.0, 10.0);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI);
  std::vector<Pose2> poses = {{0, 0, 0}, {1, 2, M_PI}, {-3, 1, M_PI - 1e-9}, {2, -2, -M_PI + 1e-9},
                              {0.5, 0.5, M_PI / 2}};
  for (int i = 0; i < 200; ++i) poses.push_back({pos(rng), pos(rng), ang(rng)});
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Pose2& a = poses[i];
    const Pose2& b = poses[(i * 7 + 3) % poses.size()];
    const Eigen::Isometry3d Ta = pose_from_planar(a), Tb = pose_from_planar(b);

    const Pose2 ab = compose(a, b);
    EXPECT_TRUE(in_wrapped_range(ab.phi)) << "case " << i;
    EXPECT_THAT(pose_from_planar(ab), PoseNear(Ta * Tb, kTight)) << "case " << i;

    const Pose2 ai = inverse(a);
    EXPECT_TRUE(in_wrapped_range(ai.phi)) << "case " << i;
    EXPECT_THAT(pose_from_planar(ai), PoseNear(Ta.inverse(), kTight)) << "case " << i;

    const Pose2 id = compose(a, ai);
    EXPECT_NEAR(id.x, 0.0, 1e-12) << "case " << i;
    EXPECT_NEAR(id.y, 0.0, 1e-12) << "case " << i;
    EXPECT_NEAR(std::sin(id.phi), 0.0, 1e-12) << "case " << i;
    EXPECT_GT(std::cos(id.phi), 0.0) << "case " << i;

    // planar_from_pose(pose_from_planar(p)) is p (heading wrapped).
    const Pose2 back = planar_from_pose(Ta);
    EXPECT_NEAR(back.x, a.x, 1e-15);
    EXPECT_NEAR(back.y, a.y, 1e-15);
    EXPECT_NEAR(std::abs(wrap_to_pi(back.phi - a.phi)), 0.0, 1e-12) << "case " << i;
  }
}

TEST(Pose2, ComposeIsAssociative) {
  const Pose2 a{1, 2, 0.3}, b{-0.5, 4, 2.9}, c{3, -1, -2.5};
  const Pose2 l = compose(compose(a, b), c), r = compose(a, compose(b, c));
  EXPECT_NEAR(l.x, r.x, 1e-12);
  EXPECT_NEAR(l.y, r.y, 1e-12);
  EXPECT_NEAR(std::abs(wrap_to_pi(l.phi - r.phi)), 0.0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Quaternions and rotation repair

TEST(Quaternion, CanonicalHasNonNegativeWAndSameRotation) {
  const auto poses = test_poses(31, 300);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Quaterniond q = canonical_quaternion(poses[i]);
    EXPECT_GE(q.w(), 0.0) << "case " << i;
    EXPECT_NEAR(q.norm(), 1.0, 1e-15) << "case " << i;
    EXPECT_TRUE(q.toRotationMatrix().isApprox(poses[i].linear(), 1e-12)) << "case " << i;
    // Round trip through pose_from_tq.
    EXPECT_THAT(pose_from_tq(poses[i].translation(), q), PoseNear(poses[i], kTight)) << "case " << i;
  }
}

TEST(Quaternion, NegatedQuaternionGivesTheSameCanonicalOne) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.2, -0.5, 0.7, 0.1).normalized();
  const Eigen::Isometry3d T1 = pose_from_tq(Eigen::Vector3d::Zero(), q);
  const Eigen::Isometry3d T2 = pose_from_tq(Eigen::Vector3d::Zero(), Eigen::Quaterniond(-q.coeffs()));
  EXPECT_TRUE(canonical_quaternion(T1).coeffs().isApprox(canonical_quaternion(T2).coeffs(), 1e-14));
  EXPECT_GT(canonical_quaternion(T2).w(), 0.0);
}

TEST(Quaternion, PoseFromTqNormalises) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.3, 0.1, -0.8, 0.5).normalized();
  const Eigen::Quaterniond q3(3.0 * q.w(), 3.0 * q.x(), 3.0 * q.y(), 3.0 * q.z());
  const Eigen::Vector3d t(1, -2, 3);
  const Eigen::Isometry3d T = pose_from_tq(t, q3);
  EXPECT_THAT(T, PoseNear(pose_from_tq(t, q), kTight));
  EXPECT_NEAR((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
  EXPECT_EQ(T.translation(), t);
}

TEST(NearestRotation, RepairsPerturbedRotations) {
  const auto poses = test_poses(41, 100);
  std::mt19937_64 rng(41);
  std::normal_distribution<double> n(0.0, 1e-4);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Matrix3d R = poses[i].linear();
    Eigen::Matrix3d M = R;
    for (int k = 0; k < 9; ++k) M(k / 3, k % 3) += n(rng);
    const Eigen::Matrix3d N = nearest_rotation(M);
    EXPECT_NEAR((N.transpose() * N - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 0.0, 1e-14)
        << "case " << i;
    EXPECT_NEAR(N.determinant(), 1.0, 1e-14) << "case " << i;
    EXPECT_LT(rotation_angle(R.transpose() * N), 1e-3) << "case " << i;
    // Nearest in the Frobenius norm: no farther from M than the rotation it was perturbed from.
    EXPECT_LE((M - N).norm(), (M - R).norm() + 1e-15) << "case " << i;
    // An exact rotation is a fixed point.
    EXPECT_TRUE(nearest_rotation(R).isApprox(R, 1e-14)) << "case " << i;
  }
}

TEST(NearestRotation, ScaledAndReflectedInput) {
  const Eigen::Matrix3d R = Rz(0.4) * Ry(-0.2);
  EXPECT_TRUE(nearest_rotation(2.5 * R).isApprox(R, 1e-14));
  // A reflection is never returned: the result is a proper rotation.
  const Eigen::Matrix3d F = Eigen::Vector3d(1, 1, -1).asDiagonal();
  const Eigen::Matrix3d N = nearest_rotation(R * F);
  EXPECT_NEAR(N.determinant(), 1.0, 1e-14);
  EXPECT_NEAR((N.transpose() * N - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
}

TEST(AllFinite, DetectsNaNAndInf) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  EXPECT_TRUE(all_finite(M));
  M(1, 2) = kNaN;
  EXPECT_FALSE(all_finite(M));
  M(1, 2) = -kInf;
  EXPECT_FALSE(all_finite(M));
}

TEST(PoseMatcher, FailsOnNaNAndExplains) {
  // The matcher itself (style.md practice 11): NaN never matches; the message gives the offsets.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d bad = T;
  bad.translation().x() = kNaN;
  EXPECT_THAT(T, PoseNear(T, kTight));
  EXPECT_THAT(bad, ::testing::Not(PoseNear(T, PoseTolerance{1e9, 1e9})));
  Eigen::Isometry3d moved = T;
  moved.translation().y() = 0.5;
  ::testing::StringMatchResultListener listener;
  EXPECT_FALSE(::testing::ExplainMatchResult(PoseNear(T, kTight), moved, &listener));
  EXPECT_THAT(listener.str(), HasSubstr("0.5 m off"));
}

// ---------------------------------------------------------------------------------------------
// Errors

TEST(Error, DescribeWithFileAndLine) {
  const InputError e("expected 16 numbers for T_fixed_moving", "guess.yaml", 3);
  EXPECT_EQ(e.describe(), "expected 16 numbers for T_fixed_moving, in guess.yaml:3");
  EXPECT_STREQ(e.what(), "expected 16 numbers for T_fixed_moving, in guess.yaml:3");
  EXPECT_EQ(e.message(), "expected 16 numbers for T_fixed_moving");
  EXPECT_EQ(e.file(), "guess.yaml");
  EXPECT_EQ(e.line(), 3);
}

TEST(Error, DescribeWithFileOnly) {
  const OutputError e("cannot create output", "/nonexistent/out.pcd");
  EXPECT_EQ(e.describe(), "cannot create output, in /nonexistent/out.pcd");
  EXPECT_EQ(e.line(), 0);
  const ComputationError zero("no convergence", "maps/000001.pcd", 0);
  EXPECT_EQ(zero.describe(), "no convergence, in maps/000001.pcd");
}

TEST(Error, DescribeWithoutFile) {
  const UsageError e("unknown flag --foo");
  EXPECT_EQ(e.describe(), "unknown flag --foo");
  EXPECT_EQ(e.file(), "");
  EXPECT_EQ(e.line(), 0);
  // A line without a file is not shown (there is nothing to attach it to).
  EXPECT_EQ(Error("x", "", 5).describe(), "x");
}

TEST(Error, HierarchyIsCatchable) {
  try {
    throw InputError("bad", "f.csv", 2);
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(), "bad, in f.csv:2");
  }
  EXPECT_THROW(throw ComputationError("c"), std::runtime_error);
  EXPECT_THROW(throw InternalError("i"), Error);
  EXPECT_THROW(throw OutputError("o"), std::exception);
}

TEST(Error, AssertThrowsInternalErrorWithWhere) {
  const int expected_line = __LINE__ + 2;
  try {
    ROVERKIT_ASSERT(1 + 1 == 3, "arithmetic");
    FAIL() << "ROVERKIT_ASSERT did not throw";
  } catch (const InternalError& e) {
    EXPECT_THAT(e.message(), HasSubstr("1 + 1 == 3"));
    EXPECT_THAT(e.message(), HasSubstr("arithmetic"));
    EXPECT_THAT(e.file(), ::testing::EndsWith("test_core.cpp"));
    EXPECT_EQ(e.line(), expected_line);
    EXPECT_THAT(e.describe(), HasSubstr("test_core.cpp:" + std::to_string(expected_line)));
  }
  EXPECT_NO_THROW(ROVERKIT_ASSERT(2 > 1, "never"));
  // The macro is one statement: it works as the body of an unbraced if/else.
  bool reached_else = false;
  if (false)
    ROVERKIT_ASSERT(false, "not evaluated");
  else
    reached_else = true;
  EXPECT_TRUE(reached_else);
}

// ---------------------------------------------------------------------------------------------
// Logging and progress (stderr only)

// Restores the process-wide log settings after each test.
class LogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    saved_level_ = log_level();
    saved_name_ = log_tool_name();
    set_log_tool_name("unit");
  }
  void TearDown() override {
    set_log_level(saved_level_);
    set_log_tool_name(saved_name_);
  }
  LogLevel saved_level_ = LogLevel::kWarning;
  std::string saved_name_;
};

TEST_F(LogTest, DefaultNameAndLevel) {
  EXPECT_EQ(saved_name_, "roverkit");
  EXPECT_EQ(saved_level_, LogLevel::kWarning);
  EXPECT_EQ(log_tool_name(), "unit");
}

TEST_F(LogTest, LinesGoToStderrWithPrefix) {
  set_log_level(LogLevel::kInfo);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  log_info("read ", 397, " points from ", "bun0.pcd");
  log_warning("slow");
  log_debug("not shown at info");
  log_line(LogLevel::kError, "boom");
  const std::string err = ::testing::internal::GetCapturedStderr();
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(err, "unit: info: read 397 points from bun0.pcd\nunit: warning: slow\nunit: error: boom\n");
  EXPECT_EQ(out, "");  // stdout is for data only
}

TEST_F(LogTest, LevelsFilter) {
  set_log_level(LogLevel::kWarning);
  ::testing::internal::CaptureStderr();
  log_info("hidden");
  log_debug("hidden");
  log_warning("shown");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "unit: warning: shown\n");

  set_log_level(LogLevel::kQuiet);
  ::testing::internal::CaptureStderr();
  log_warning("hidden");
  log_line(LogLevel::kError, "hidden too");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");

  set_log_level(LogLevel::kDebug);
  ::testing::internal::CaptureStderr();
  log_debug("x=", 1.5);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "unit: debug: x=1.5\n");
}

// A numpunct that groups thousands with ',' and uses ',' as decimal point.
struct GroupingPunct : std::numpunct<char> {
  char do_decimal_point() const override { return ','; }
  char do_thousands_sep() const override { return '.'; }
  std::string do_grouping() const override { return "\3"; }
};

TEST_F(LogTest, MessagesUseTheClassicLocale) {
  const std::locale saved = std::locale::global(std::locale(std::locale::classic(), new GroupingPunct));
  set_log_level(LogLevel::kInfo);
  ::testing::internal::CaptureStderr();
  log_info(1234567, " ", 2.5);
  const std::string err = ::testing::internal::GetCapturedStderr();
  std::locale::global(saved);
  EXPECT_EQ(err, "unit: info: 1234567 2.5\n");
}

TEST_F(LogTest, ProgressLineModePrintsOneLinePerItem) {
  set_log_level(LogLevel::kInfo);
  ::testing::internal::CaptureStderr();
  {
    ProgressBar bar("maps", 3, false);
    bar.tick("000000");
    bar.tick();
    EXPECT_EQ(bar.done(), 2u);
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "unit: maps 1/3 000000\nunit: maps 2/3\n");
}

TEST_F(LogTest, ProgressLineModePrintsAtTheDefaultLevel) {
  // design.md: a line per item when stderr is not a terminal; only --quiet silences it.
  set_log_level(LogLevel::kWarning);
  ::testing::internal::CaptureStderr();
  {
    ProgressBar bar("maps", 2, false);
    bar.tick("a");
    bar.tick("b");
    EXPECT_EQ(bar.done(), 2u);
    bar.finish();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "unit: maps 1/2 a\nunit: maps 2/2 b\n");
}

TEST_F(LogTest, ProgressTerminalModeRedrawsAndEndsWithOneNewline) {
  set_log_level(LogLevel::kWarning);
  ::testing::internal::CaptureStderr();
  {
    ProgressBar bar("frames", 2, true);
    bar.tick("x");
    bar.tick("y");
    bar.finish();
    bar.finish();  // idempotent; the destructor adds nothing either
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, StartsWith("\runit: frames [" + std::string(30, ' ') + "] 0/2 "));
  EXPECT_THAT(err, HasSubstr("\runit: frames [" + std::string(15, '#') + std::string(15, ' ') + "] 1/2 "));
  EXPECT_THAT(err, HasSubstr("\runit: frames [" + std::string(30, '#') + "] 2/2 "));
  EXPECT_EQ(std::count(err.begin(), err.end(), '\r'), 3);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1);
  EXPECT_EQ(err.back(), '\n');
  EXPECT_EQ(err.find("x"), std::string::npos);  // item names only in line mode
}

TEST_F(LogTest, ProgressIsSilentWhenQuiet) {
  set_log_level(LogLevel::kQuiet);
  ::testing::internal::CaptureStderr();
  {
    ProgressBar term("a", 2, true);
    term.tick();
    ProgressBar lines("b", 2, false);
    lines.tick("x");
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST(Version, StartsWithProjectVersion) {
  const std::string v = version_string();
  EXPECT_THAT(v, ::testing::MatchesRegex("[0-9]+\\.[0-9]+\\.[0-9]+.*"));
}

// ---------------------------------------------------------------------------------------------
// RangeMap

RangeMap numbered_map(int n) {
  RangeMap m;
  m.points.resize(3, n);
  for (int i = 0; i < n; ++i) {
    m.points.col(i) = Eigen::Vector3f(static_cast<float>(i), static_cast<float>(10 * i),
                                      static_cast<float>(-i));
    m.intensity.push_back(static_cast<float>(i));
    m.sigma.push_back(0.5f * static_cast<float>(i));
  }
  return m;
}

TEST(RangeMap, EmptyByDefault) {
  const RangeMap m;
  EXPECT_TRUE(m.empty());
  EXPECT_EQ(m.size(), 0u);
  EXPECT_FALSE(m.has_intensity());
  EXPECT_FALSE(m.has_sigma());
  EXPECT_EQ(m.frame, "rover");
  EXPECT_NO_THROW(m.check_consistent());
}

TEST(RangeMap, RemoveNonFiniteKeepsFieldsAligned) {
  RangeMap m = numbered_map(10);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  m.points(0, 0) = nan;   // first
  m.points(1, 3) = inf;   // middle
  m.points(2, 4) = -inf;  // adjacent
  m.points(2, 9) = nan;   // last
  EXPECT_EQ(m.remove_non_finite(), 4u);
  ASSERT_EQ(m.size(), 6u);
  ASSERT_EQ(m.intensity.size(), 6u);
  ASSERT_EQ(m.sigma.size(), 6u);
  const int kept[] = {1, 2, 5, 6, 7, 8};
  for (int k = 0; k < 6; ++k) {
    const float i = static_cast<float>(kept[k]);
    EXPECT_EQ(m.points.col(k), Eigen::Vector3f(i, 10 * i, -i)) << k;
    EXPECT_EQ(m.intensity[static_cast<std::size_t>(k)], i) << k;
    EXPECT_EQ(m.sigma[static_cast<std::size_t>(k)], 0.5f * i) << k;
  }
  EXPECT_TRUE(m.points.allFinite());
  EXPECT_EQ(m.remove_non_finite(), 0u);  // nothing more to do
  EXPECT_EQ(m.size(), 6u);
}

TEST(RangeMap, RemoveNonFiniteWithoutOptionalFields) {
  RangeMap m = numbered_map(5);
  m.intensity.clear();
  m.points(1, 2) = std::numeric_limits<float>::quiet_NaN();
  m.sigma[2] = 99.f;
  EXPECT_EQ(m.remove_non_finite(), 1u);
  EXPECT_FALSE(m.has_intensity());
  ASSERT_EQ(m.sigma.size(), 4u);
  EXPECT_EQ(m.sigma, (std::vector<float>{0.f, 0.5f, 1.5f, 2.f}));
  EXPECT_EQ(m.points(0, 2), 3.f);
}

TEST(RangeMap, RemoveNonFiniteCanEmptyTheMap) {
  RangeMap m = numbered_map(3);
  m.points.row(1).setConstant(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(m.remove_non_finite(), 3u);
  EXPECT_TRUE(m.empty());
  EXPECT_TRUE(m.intensity.empty());
  EXPECT_TRUE(m.sigma.empty());
}

TEST(RangeMap, InconsistentFieldsAreAnInternalError) {
  RangeMap m = numbered_map(4);
  m.intensity.pop_back();
  EXPECT_THROW(m.check_consistent(), InternalError);
  EXPECT_THROW(m.remove_non_finite(), InternalError);
  RangeMap s = numbered_map(4);
  s.sigma.push_back(1.f);
  EXPECT_THROW(s.check_consistent(), InternalError);
}

// A change of frame moves the points and the sensor together: each point keeps its place
// relative to the sensor, the fields stay, and the inverse change undoes it (to float rounding).
TEST(RangeMap, TransformedMovesThePointsAndTheSensorPose) {
  RangeMap m = numbered_map(5);
  m.T_map_sensor = Eigen::Translation3d(0.22, 0.05, 0.2) *
                   Eigen::AngleAxisd(-1.9, Eigen::Vector3d(0.6, -0.2, 0.77).normalized());
  const Eigen::Isometry3d T = Eigen::Translation3d(1.5, -2.0, 0.3) *
                              Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.1, 0.9, -0.4).normalized());
  const RangeMap t = m.transformed(T);
  ASSERT_EQ(t.size(), m.size());
  EXPECT_EQ(t.intensity, m.intensity);
  EXPECT_EQ(t.sigma, m.sigma);
  EXPECT_TRUE(t.T_map_sensor.isApprox(T * m.T_map_sensor, 1e-15));
  for (std::size_t i = 0; i < m.size(); ++i) {
    const auto c = static_cast<Eigen::Index>(i);
    const Eigen::Vector3d in_sensor = m.T_map_sensor.inverse() * m.points.col(c).cast<double>();
    const Eigen::Vector3d in_sensor_t = t.T_map_sensor.inverse() * t.points.col(c).cast<double>();
    EXPECT_LT((in_sensor - in_sensor_t).norm(), 1e-5) << i;
  }
  const RangeMap back = t.transformed(T.inverse());
  EXPECT_LT((back.points - m.points).cwiseAbs().maxCoeff(), 2e-6f);
  EXPECT_TRUE(back.T_map_sensor.isApprox(m.T_map_sensor, 1e-12));
}

// ---- ordered_parallel: results in task order, exceptions as in a plain loop ----

TEST(OrderedParallel, TakesResultsInTaskOrderWhateverTheJobs) {
  for (const int jobs : {1, 2, 4, 0}) {
    std::vector<std::size_t> taken;
    ordered_parallel(
        50, jobs,
        [](std::size_t i) {
          // Later tasks finish first: the order must come from ordered_parallel, not the timing.
          std::this_thread::sleep_for(std::chrono::microseconds(50 * (i % 7)));
          return 3 * i;
        },
        [&](std::size_t i, std::size_t r) {
          EXPECT_EQ(r, 3 * i);
          taken.push_back(i);
        });
    ASSERT_EQ(taken.size(), 50u) << "jobs " << jobs;
    for (std::size_t i = 0; i < taken.size(); ++i) EXPECT_EQ(taken[i], i) << "jobs " << jobs;
  }
}

TEST(OrderedParallel, RunsTasksConcurrently) {
  std::atomic<int> running{0}, most{0};
  ordered_parallel(
      8, 4,
      [&](std::size_t) {
        const int now = ++running;
        int seen = most.load();
        while (now > seen && !most.compare_exchange_weak(seen, now)) {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        --running;
        return 0;
      },
      [](std::size_t, int) {});
  EXPECT_GT(most.load(), 1);
}

TEST(OrderedParallel, FirstFailureIsRethrownAfterTheTasksBeforeIt) {
  for (const int jobs : {1, 3}) {
    std::vector<std::size_t> taken;
    std::atomic<std::size_t> started_after{0};
    try {
      ordered_parallel(
          40, jobs,
          [&](std::size_t i) {
            if (i > 12) ++started_after;
            if (i == 12) {
              // Later than task 20's failure where both run at once: the lower index still wins.
              if (jobs > 1) std::this_thread::sleep_for(std::chrono::milliseconds(30));
              throw std::runtime_error("task 12");
            }
            if (i == 20) throw std::runtime_error("task 20");
            return i;
          },
          [&](std::size_t i, std::size_t) { taken.push_back(i); });
      FAIL() << "no exception, jobs " << jobs;
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "task 12") << "jobs " << jobs;
    }
    ASSERT_EQ(taken.size(), 12u) << "jobs " << jobs;  // 0 .. 11, in order
    for (std::size_t i = 0; i < taken.size(); ++i) EXPECT_EQ(taken[i], i);
    // One job: a plain loop, nothing after the failure starts. (With several, the tasks already
    // taken finish, which timing decides.)
    if (jobs == 1) {
      EXPECT_EQ(started_after.load(), 0u);
    }
  }
}

TEST(OrderedParallel, AFailureInTakeStopsTheRest) {
  std::vector<std::size_t> taken;
  EXPECT_THROW(ordered_parallel(
                   30, 2, [](std::size_t i) { return i; },
                   [&](std::size_t i, std::size_t) {
                     if (i == 5) throw std::runtime_error("take 5");
                     taken.push_back(i);
                   }),
               std::runtime_error);
  EXPECT_EQ(taken.size(), 5u);
}

TEST(OrderedParallel, NoTasks) {
  int calls = 0;
  ordered_parallel(
      0, 4, [&](std::size_t) { return ++calls; }, [&](std::size_t, int) { ++calls; });
  EXPECT_EQ(calls, 0);
  EXPECT_GE(worker_count(0), 1);
  EXPECT_EQ(worker_count(3), 3);
}

}  // namespace
}  // namespace roverkit
