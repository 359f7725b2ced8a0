// The registration-only track (methods.md §2.5, §3.2): a straight chain, a square of 90 deg turns
// that closes exactly, a missing / failed / degenerate row bridged with the odometry arc, rows
// spanning a gap, rows from one keyframe, inverted rows, and rows that name steps odometry does not
// have.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/fusion/registration_track.hpp"

namespace roverkit::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;
const WheelGeometry kGeom{0.1, 0.5, 1.45};

// n + 1 odometry rows, steps 0..n, 1 s apart, encoders driving 1 rad (0.1 m) straight per step.
std::vector<io::OdometryRow> straight_odometry(int n) {
  std::vector<io::OdometryRow> rows;
  for (int i = 0; i <= n; ++i) rows.push_back({i, 10.0 + i, 1.0 * i, 1.0 * i});
  return rows;
}

io::RegistrationRow row(long long from, long long to, double dx, double dy, double dyaw,
                        int line = 0) {
  io::RegistrationRow r;
  r.from = from;
  r.to = to;
  r.delta << dx, dy, 0.0, 0.0, 0.0, dyaw;
  r.converged = true;
  r.line = line;
  return r;
}

Pose2 planar_at(const RegistrationTrack& t, std::size_t i) { return planar_from_pose(t.trajectory.poses[i]); }

TEST(RegistrationTrack, StraightChainAddsTheDeltas) {
  // Registration says 0.2 m per step where the encoders say 0.1 m: the track follows registration.
  std::vector<io::RegistrationRow> regs;
  for (int i = 0; i < 5; ++i) regs.push_back(row(i, i + 1, 0.2, 0.0, 0.0));
  const RegistrationTrack t = registration_track(straight_odometry(5), regs, kGeom, "r.csv");
  ASSERT_EQ(t.trajectory.size(), 6u);
  EXPECT_EQ(t.registered, 5u);
  EXPECT_EQ(t.bridged, 0u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_DOUBLE_EQ(t.trajectory.stamps[i], 10.0 + static_cast<double>(i));  // odometry's time_s
    const Pose2 p = planar_at(t, i);
    EXPECT_NEAR(p.x, 0.2 * static_cast<double>(i), 1e-12);
    EXPECT_NEAR(p.y, 0.0, 1e-15);
    EXPECT_NEAR(p.phi, 0.0, 1e-15);
  }
}

TEST(RegistrationTrack, SquareOfRightTurnsClosesOnItself) {
  // 1 m forward, then a 90 deg point turn, four times: back at the start, heading 0 (1e-9). The
  // deltas are in the previous body's frame, so a world/body mix-up would not close.
  std::vector<io::RegistrationRow> regs;
  for (int k = 0; k < 4; ++k) {
    regs.push_back(row(2 * k, 2 * k + 1, 1.0, 0.0, 0.0));
    regs.push_back(row(2 * k + 1, 2 * k + 2, 0.0, 0.0, kPi / 2.0));
  }
  const RegistrationTrack t = registration_track(straight_odometry(8), regs, kGeom, "r.csv");
  ASSERT_EQ(t.trajectory.size(), 9u);
  EXPECT_EQ(t.bridged, 0u);
  const Pose2 corner = planar_at(t, 2);  // after the first side and turn: (1, 0), facing +y
  EXPECT_NEAR(corner.x, 1.0, 1e-12);
  EXPECT_NEAR(corner.y, 0.0, 1e-12);
  EXPECT_NEAR(corner.phi, kPi / 2.0, 1e-12);
  const Pose2 side2 = planar_at(t, 3);  // forward along +y
  EXPECT_NEAR(side2.x, 1.0, 1e-12);
  EXPECT_NEAR(side2.y, 1.0, 1e-12);
  const Pose2 end = planar_at(t, 8);
  EXPECT_NEAR(end.x, 0.0, 1e-9);
  EXPECT_NEAR(end.y, 0.0, 1e-9);
  EXPECT_NEAR(wrap_to_pi(end.phi), 0.0, 1e-9);
}

TEST(RegistrationTrack, PlanarChainGivesTheRowsPlanarPart) {
  // spatial off: tilt and z are dropped (§2.5): dphi = atan2(R_10, R_00) of T_from_to.
  io::RegistrationRow r = row(0, 1, 0.1, 0.02, 0.3);
  r.delta[2] = 0.05;
  r.delta[3] = 0.04;
  r.delta[4] = -0.03;
  RegistrationTrackOptions o;
  o.spatial = false;
  const RegistrationTrack t = registration_track(straight_odometry(1), {r}, kGeom, "r.csv", o);
  const Pose2 expected = planar_from_pose(r.T_from_to());
  const Pose2 p = planar_at(t, 1);
  EXPECT_NEAR(p.x, 0.1, 1e-15);
  EXPECT_NEAR(p.y, 0.02, 1e-15);
  EXPECT_NEAR(p.phi, expected.phi, 1e-15);
  EXPECT_NEAR(t.trajectory.poses[1].translation().z(), 0.0, 1e-15);
}

TEST(RegistrationTrack, SpatialChainComposesTheWholeMotions) {
  // Two tilted turns: the default chain is exactly T_0_1 T_1_2; the sum of their planar yaws
  // is not the yaw of that product (yaw about tilted axes).
  io::RegistrationRow a = row(0, 1, 0.1, 0.0, 0.5), b = row(1, 2, 0.1, 0.01, 0.5);
  a.delta[3] = 0.1;   // roll [rad]
  b.delta[4] = -0.1;  // pitch [rad]
  a.delta[2] = 0.02;
  const RegistrationTrack t = registration_track(straight_odometry(2), {a, b}, kGeom, "r.csv");
  ASSERT_EQ(t.registered, 2u);
  const Eigen::Isometry3d expected = a.T_from_to() * b.T_from_to();
  EXPECT_LT((t.trajectory.poses[2].matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  const double planar_sum =
      planar_from_pose(a.T_from_to()).phi + planar_from_pose(b.T_from_to()).phi;
  EXPECT_GT(std::abs(planar_from_pose(expected).phi - planar_sum), 1e-3);
}

TEST(RegistrationTrack, MissingFailedAndDegenerateRowsAreBridgedWithOdometry) {
  // Odometry: step 1 -> 2 is a 90 deg point turn, every other step 0.1 m straight.
  std::vector<io::OdometryRow> odo = straight_odometry(4);
  const double dd = (kPi / 2.0) * kGeom.effective_track_m() / kGeom.wheel_radius_m;
  for (std::size_t i = 2; i < odo.size(); ++i) {
    odo[i].left_rad = odo[i - 1].left_rad + (i == 2 ? -0.5 * dd : 1.0);
    odo[i].right_rad = odo[i - 1].right_rad + (i == 2 ? 0.5 * dd : 1.0);
  }
  io::RegistrationRow failed = row(2, 3, 5.0, 5.0, 1.0);
  failed.converged = false;
  io::RegistrationRow degenerate = row(3, 4, 5.0, 5.0, 1.0);
  degenerate.degenerate = true;
  // Row 1 -> 2 missing.
  const std::vector<io::RegistrationRow> regs = {row(0, 1, 0.3, 0.0, 0.0), failed, degenerate};
  const RegistrationTrack t = registration_track(odo, regs, kGeom, "r.csv");
  ASSERT_EQ(t.trajectory.size(), 5u);
  EXPECT_EQ(t.registered, 1u);
  EXPECT_EQ(t.bridged, 3u);
  EXPECT_EQ(t.bridged_steps, (std::vector<long long>{2, 3, 4}));
  // The same arcs propagate_arc gives from the registered pose at step 1.
  PlanarState s{0.3, 0.0, 0.0};
  for (std::size_t i = 2; i < odo.size(); ++i) {
    s = propagate_arc(s, odo[i].left_rad - odo[i - 1].left_rad, odo[i].right_rad - odo[i - 1].right_rad, kGeom);
    const Pose2 p = planar_at(t, i);
    EXPECT_NEAR(p.x, s.x_m, 1e-12) << i;
    EXPECT_NEAR(p.y, s.y_m, 1e-12) << i;
    EXPECT_NEAR(p.phi, s.phi_rad, 1e-12) << i;
  }
  const Pose2 end = planar_at(t, 4);  // turned left at (0.3, 0), then 0.2 m along +y
  EXPECT_NEAR(end.x, 0.3, 1e-12);
  EXPECT_NEAR(end.y, 0.2, 1e-12);
  EXPECT_NEAR(end.phi, kPi / 2.0, 1e-12);
}

TEST(RegistrationTrack, NoRowsIsDeadReckoning) {
  const std::vector<io::OdometryRow> odo = straight_odometry(3);
  const RegistrationTrack t = registration_track(odo, {}, kGeom, "r.csv");
  const Trajectory dr = dead_reckoning(odo, kGeom);
  ASSERT_EQ(t.trajectory.size(), dr.size());
  EXPECT_EQ(t.bridged, 3u);
  for (std::size_t i = 0; i < dr.size(); ++i) {
    EXPECT_TRUE(t.trajectory.poses[i].isApprox(dr.poses[i], 1e-12)) << i;
  }
}

TEST(RegistrationTrack, RowAcrossAGapReanchorsAfterTheBridgedSteps) {
  // No map at step 2: register wrote 1 -> 3. Step 2 comes from odometry, step 3 from the row.
  const std::vector<io::RegistrationRow> regs = {row(0, 1, 0.2, 0.0, 0.0), row(1, 3, 0.5, 0.1, 0.2),
                                                 row(3, 4, 0.2, 0.0, 0.0)};
  const RegistrationTrack t = registration_track(straight_odometry(4), regs, kGeom, "r.csv");
  EXPECT_EQ(t.registered, 3u);
  EXPECT_EQ(t.bridged, 1u);
  EXPECT_NEAR(planar_at(t, 2).x, 0.3, 1e-12);  // 0.2 + odometry's 0.1
  const Pose2 p3 = planar_at(t, 3);
  EXPECT_NEAR(p3.x, 0.7, 1e-12);
  EXPECT_NEAR(p3.y, 0.1, 1e-12);
  EXPECT_NEAR(p3.phi, 0.2, 1e-12);
  const Pose2 p4 = planar_at(t, 4);
  EXPECT_NEAR(p4.x, 0.7 + 0.2 * std::cos(0.2), 1e-12);
  EXPECT_NEAR(p4.y, 0.1 + 0.2 * std::sin(0.2), 1e-12);
}

TEST(RegistrationTrack, RowsFromOneKeyframeAllHangFromIt) {
  // Steps 1, 2 and 3 each registered onto step 0 (a keyframe), then 4 onto 3. Every row is
  // used: each step takes its row from the step fewest links from the first; none is bridged.
  const std::vector<io::RegistrationRow> regs = {
      row(0, 1, 0.1, 0.0, 0.0), row(0, 2, 0.2, 0.01, 0.0), row(0, 3, 0.3, 0.02, 0.1),
      row(3, 4, 0.1, 0.0, 0.0)};
  const RegistrationTrack t = registration_track(straight_odometry(4), regs, kGeom, "r.csv");
  EXPECT_EQ(t.registered, 4u);
  EXPECT_EQ(t.bridged, 0u);
  EXPECT_EQ(t.unused_rows, 0u);
  EXPECT_NEAR(planar_at(t, 2).y, 0.01, 1e-12);
  const Pose2 p4 = planar_at(t, 4);
  EXPECT_NEAR(p4.x, 0.3 + 0.1 * std::cos(0.1), 1e-12);
  EXPECT_NEAR(p4.y, 0.02 + 0.1 * std::sin(0.1), 1e-12);
  EXPECT_NEAR(p4.phi, 0.1, 1e-12);
}

// Covariance over x y z roll pitch yaw: sigma_m on the translation, sigma_rad on the rotation.
Matrix6d covariance(double sigma_m, double sigma_rad) {
  Vector6d d;
  d << sigma_m, sigma_m, sigma_m, sigma_rad, sigma_rad, sigma_rad;
  return d.cwiseAbs2().asDiagonal();
}

TEST(RegistrationTrack, TwoRowsToAStepAreFusedInAPoseGraph) {
  // Step 2 is reached by 1 -> 2 (0.05 m to the left of 0 -> 2's claim) and by 0 -> 2 directly.
  std::vector<io::RegistrationRow> regs = {row(0, 1, 0.1, 0.0, 0.0), row(1, 2, 0.1, 0.05, 0.0),
                                           row(0, 2, 0.2, 0.0, 0.0)};
  // Equal translation sigmas, the headings held: the 5 cm misclosure splits in three.
  for (auto& r : regs) r.covariance = covariance(0.01, 1e-6);
  RegistrationTrack t = registration_track(straight_odometry(2), regs, kGeom, "r.csv");
  EXPECT_EQ(t.graph_rows, 3u);
  EXPECT_EQ(t.unused_rows, 0u);
  EXPECT_EQ(t.bridged, 0u);
  EXPECT_NEAR(planar_at(t, 1).y, -0.05 / 3.0, 1e-6);
  EXPECT_NEAR(planar_at(t, 2).y, 0.05 / 3.0, 1e-6);
  EXPECT_NEAR(planar_at(t, 2).x, 0.2, 1e-6);
  // A far surer direct row wins: step 2 stays at its claim, step 1 takes the misclosure.
  regs[2].covariance = covariance(1e-4, 1e-6);
  t = registration_track(straight_odometry(2), regs, kGeom, "r.csv");
  EXPECT_NEAR(planar_at(t, 2).y, 0.0, 1e-5);  // 0.05 x 1e-8 / (1e-8 + 2e-4) = 2.5e-6
  EXPECT_NEAR(planar_at(t, 1).y, -0.025, 1e-5);
}

TEST(RegistrationTrack, ConsistentExtraRowsLeaveTheChainWhereItWas) {
  // Rows 0 -> 2 and 1 -> 3 that agree with the consecutive rows, with a bridged step 4.
  const Pose2 a{0.1, 0.01, 0.05}, b{0.12, -0.02, -0.1}, c{0.08, 0.0, 0.2};
  const Pose2 ab = compose(a, b), bc = compose(b, c);
  std::vector<io::RegistrationRow> regs = {
      row(0, 1, a.x, a.y, a.phi), row(1, 2, b.x, b.y, b.phi), row(0, 2, ab.x, ab.y, ab.phi),
      row(2, 3, c.x, c.y, c.phi), row(1, 3, bc.x, bc.y, bc.phi)};
  for (auto& r : regs) r.covariance = covariance(0.005, 0.002);
  const RegistrationTrack graphed = registration_track(straight_odometry(4), regs, kGeom, "r.csv");
  regs.erase(regs.begin() + 4);
  regs.erase(regs.begin() + 2);
  const RegistrationTrack chained = registration_track(straight_odometry(4), regs, kGeom, "r.csv");
  EXPECT_EQ(graphed.graph_rows, 5u);
  EXPECT_EQ(chained.graph_rows, 0u);
  EXPECT_EQ(graphed.bridged, 1u);
  for (std::size_t i = 0; i <= 4; ++i)
    EXPECT_TRUE(graphed.trajectory.poses[i].isApprox(chained.trajectory.poses[i], 1e-9)) << i;
}

TEST(RegistrationTrack, BackwardRowIsInverted) {
  // T_1_0 given: the chain uses its inverse T_0_1.
  const Pose2 forward{0.2, 0.05, 0.3};
  const Pose2 back = inverse(forward);
  const RegistrationTrack t =
      registration_track(straight_odometry(1), {row(1, 0, back.x, back.y, back.phi)}, kGeom, "r.csv");
  EXPECT_EQ(t.bridged, 0u);
  const Pose2 p = planar_at(t, 1);
  EXPECT_NEAR(p.x, forward.x, 1e-12);
  EXPECT_NEAR(p.y, forward.y, 1e-12);
  EXPECT_NEAR(p.phi, forward.phi, 1e-12);
}

TEST(RegistrationTrack, RowNamingAStepOdometryLacksIsAnInputErrorWithItsLine) {
  const std::vector<io::RegistrationRow> regs = {row(0, 1, 0.1, 0.0, 0.0, 2), row(1, 7, 0.1, 0.0, 0.0, 3)};
  try {
    registration_track(straight_odometry(3), regs, kGeom, "ds/registration.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "ds/registration.csv");
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(e.message().find("step 7 is not an odometry step"), std::string::npos) << e.message();
  }
  // A gap in odometry's steps (0, 1, 3): a row to step 2 is refused too, even when not usable.
  std::vector<io::OdometryRow> odo = straight_odometry(3);
  odo.erase(odo.begin() + 2);
  io::RegistrationRow failed = row(1, 2, 0.1, 0.0, 0.0, 4);
  failed.converged = false;
  EXPECT_THROW(registration_track(odo, {failed}, kGeom, "r.csv"), InputError);
}

TEST(RegistrationTrack, TwoRowsForOneStepPairAreAnInputError) {
  const std::vector<io::RegistrationRow> regs = {row(0, 1, 0.1, 0.0, 0.0, 2), row(1, 0, -0.1, 0.0, 0.0, 5)};
  try {
    registration_track(straight_odometry(1), regs, kGeom, "r.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 5);
    EXPECT_NE(e.message().find("already measured on line 2"), std::string::npos) << e.message();
  }
}

}  // namespace
}  // namespace roverkit::fusion
