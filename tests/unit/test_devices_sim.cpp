// The sim device backends behind the hardware.md interfaces: encoders report the commanded wheel
// rotation (quantised) while the true body moves by the slip model; moves follow the trapezoidal
// profile on the simulated clock; motion needs arm(); the arm refuses goals beyond its limits.
#include <gtest/gtest.h>

#include <cmath>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/devices/backends.hpp"
#include "roverkit/devices/clock.hpp"
#include "roverkit/devices/sim_arm_servos.hpp"
#include "roverkit/devices/sim_motor_controller.hpp"
#include "roverkit/devices/sim_session.hpp"
#include "roverkit/devices/sim_stereo_source.hpp"
#include "roverkit/sim/rover_config.hpp"
#include "roverkit/sim/world.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::devices {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string data(const std::string& rel) { return std::string(ROVERKIT_DATA_DIR) + "/" + rel; }

sim::WorldConfig flat_world(int soil_patches, double soil_slip) {
  sim::WorldConfig c;
  c.terrain.rms_height_m = 0.0;
  c.rocks.density_per_m2 = 0.0;
  c.soil.patches = soil_patches;
  c.soil.slip = soil_slip;
  c.soil.radius_min_m = 5.0;
  c.soil.radius_max_m = 6.0;
  return c;
}

/// The SRR on a flat world (soil everywhere when soil_slip > 0) with its sim session.
struct SimRig {
  explicit SimRig(double soil_slip, std::uint64_t seed = 1)
      : rover(sim::read_rover_config(data("rovers/srr-sim.yaml"))),
        world(flat_world(soil_slip > 0.0 ? 1 : 0, soil_slip)),
        session(rover, world, camera::read_stereo_rig(data("rigs/hazcam.yaml")), sim::StartPose{}, seed) {}
  sim::RoverConfig rover;
  sim::World world;
  SimSession session;
};

/// Runs a move to completion on the simulated clock, polling at 20 Hz like drive-rover.
void run_move(SimSession& s, MotorController& m, const WheelMove& move) {
  m.start_move(move);
  while (m.poll() == MoveState::kRunning) s.clock().sleep_for_s(0.05);
}

TEST(Trapezoid, DurationAndPositionMatchTheProfile) {
  // 10 rad at 2 rad/s, 1 rad/s^2: 2 s ramps, 3 s cruise: 7 s.
  EXPECT_DOUBLE_EQ(trapezoid_duration_s(10.0, 2.0, 1.0), 7.0);
  EXPECT_DOUBLE_EQ(trapezoid_position(10.0, 2.0, 1.0, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(trapezoid_position(10.0, 2.0, 1.0, 3.0), 4.0);
  EXPECT_DOUBLE_EQ(trapezoid_position(10.0, 2.0, 1.0, 7.0), 10.0);
  EXPECT_DOUBLE_EQ(trapezoid_position(-10.0, 2.0, 1.0, 3.0), -4.0);
  // A triangle: 1 rad never reaches 2 rad/s.
  EXPECT_DOUBLE_EQ(trapezoid_duration_s(1.0, 2.0, 1.0), 2.0);
  EXPECT_NEAR(trapezoid_position(1.0, 2.0, 1.0, 1.0), 0.5, 1e-15);
}

TEST(SimDrive, EncodersSeeTheCommandWhileTheBodySlips) {
  // Soft soil everywhere: the encoders count the full commanded rotation; the body covers less.
  SimRig r(1.0, 1);
  const sim::RoverConfig& rover = r.rover;
  const sim::World& world = r.world;
  SimSession& session = r.session;
  SimMotorController drive(session);
  drive.open();
  drive.arm();
  const sim::WheelCommand cmd = sim::drive_command(1.0, rover);
  const WheelMove move{{cmd.left_rad, cmd.right_rad}, 0.04 / rover.wheel_radius, 0.05 / rover.wheel_radius};
  const std::int64_t t0 = session.clock().now_mono_ns();
  run_move(session, drive, move);
  const WheelRad enc = drive.read();
  const double count_rad = 2.0 * kPi / rover.sim->encoder_counts_per_rev;
  EXPECT_NEAR(enc.left_rad, cmd.left_rad, count_rad);
  EXPECT_NEAR(enc.right_rad, cmd.right_rad, count_rad);
  EXPECT_LE(enc.left_rad, cmd.left_rad);  // floor quantisation
  // The soil under the rover is the patch's slip (1.0) where the patch covers it.
  const double soil = world.terrain().soil_slip(0.5, 0.0);
  const double slip = rover.sim->firm_slip + rover.sim->soil_slip_gain * soil;
  const Eigen::Vector3d p = session.T_world_rover().translation();
  EXPECT_NEAR(p.x(), 1.0 * (1.0 - slip), 2e-3);
  EXPECT_GT(1.0 - p.x(), 0.05);  // the gap fusion must close
  // The move took the trapezoid's time on the simulated clock (within one poll).
  const double took = static_cast<double>(session.clock().now_mono_ns() - t0) * 1e-9;
  EXPECT_NEAR(took, trapezoid_duration_s(cmd.left_rad, move.rate_rad_s, move.accel_rad_s2), 0.051);
}

TEST(SimDrive, TurnsComeOutShortInSoilWhileTheEncodersAreExact) {
  SimRig r(1.0, 2);
  const sim::RoverConfig& rover = r.rover;
  const sim::World& world = r.world;
  SimSession& session = r.session;
  SimMotorController drive(session);
  drive.open();
  drive.arm();
  const sim::WheelCommand cmd = sim::turn_command(kPi / 2.0, rover);
  run_move(session, drive, {{cmd.left_rad, cmd.right_rad}, 0.5, 0.5});
  const WheelRad enc = drive.read();
  EXPECT_NEAR(enc.right_rad - enc.left_rad, cmd.right_rad - cmd.left_rad, 2.0 * 2.0 * kPi / 4096);
  const double yaw = std::atan2(session.T_world_rover().linear()(1, 0), session.T_world_rover().linear()(0, 0));
  // True track factor in soil: chi + gain * soil; the turn is short by that ratio (+-3 sigma dig-in).
  const double soil = world.terrain().soil_slip(0.0, 0.0);
  const double chi_true = rover.true_track_factor() + rover.sim->track_factor_soil_gain * soil;
  const double expected = (kPi / 2.0) * rover.effective_track_factor / chi_true;
  EXPECT_NEAR(yaw, expected, 3.0 * rover.sim->dig_in_std * expected + 1e-3);
  EXPECT_LT(yaw, kPi / 2.0 - 0.05);
}

TEST(SimDrive, MotionNeedsArm) {
  SimRig r(0.0, 1);
  SimSession& session = r.session;
  SimMotorController drive(session);
  drive.open();
  EXPECT_THROW(drive.start_move({{1.0, 1.0}, 1.0, 1.0}), ComputationError);
  EXPECT_EQ(drive.read().left_rad, 0.0);
}

TEST(SimDrive, AStopMidMoveLeavesThePartDone) {
  SimRig r(0.0, 1);
  SimSession& session = r.session;
  SimMotorController drive(session);
  drive.open();
  drive.arm();
  drive.start_move({{10.0, 10.0}, 1.0, 1.0});  // 11 s
  session.clock().sleep_for_s(3.0);
  const WheelRad mid = drive.read();
  EXPECT_NEAR(mid.left_rad, 2.5, 2e-3);  // 0.5 + 2 rad
  drive.stop();
  EXPECT_EQ(drive.poll(), MoveState::kDone);
  EXPECT_NEAR(drive.read().left_rad, 2.5, 2e-3);
  EXPECT_GT(session.T_world_rover().translation().x(), 0.1);
}

TEST(SimCameras, GrabRendersFromTheTruePoseAtTheRequestedTime) {
  SimRig r(0.0, 1);
  SimSession& session = r.session;
  SimStereoSource cameras(session);
  cameras.open();
  const StereoFrame a = cameras.grab(2'000'000'000, 1.0);
  EXPECT_EQ(a.left.t_mono_ns, 2'000'000'000);
  EXPECT_EQ(a.skew_ns, 0);
  EXPECT_EQ(a.left.image.cols, 640);
  EXPECT_EQ(a.left.image.rows, 480);
  const StereoFrame b = cameras.grab(0, 1.0);  // not before 0: now, after a's readout
  EXPECT_GT(b.left.t_mono_ns, a.left.t_mono_ns);
  EXPECT_EQ(b.left.sequence, a.left.sequence + 1);
}

TEST(SimArm, RefusesGoalsOutsideTheLimitsAndReachesTheOthers) {
  SimClock clock;
  const JointLimits limits = read_joint_limits(data("arms/sra-arm.yaml"));
  SimArmServos arm(clock, limits);
  arm.open();
  EXPECT_THROW(arm.start_move(Eigen::Vector3d(0.1, 0.2, -0.3), 0.5), ComputationError);  // not armed
  arm.arm();
  EXPECT_THROW(arm.start_move(Eigen::Vector3d(0.0, 0.0, 0.5), 0.5), InputError);  // q3 > 0
  EXPECT_THROW(arm.start_move(Eigen::Vector3d(2.0, 0.0, -0.5), 0.5), InputError);
  arm.start_move(Eigen::Vector3d(0.5, 1.0, -1.0), 0.5);
  int polls = 0;
  while (arm.poll() == MoveState::kRunning) {
    clock.sleep_for_s(0.05);
    ++polls;
  }
  EXPECT_NEAR(polls, 40, 1);  // the farthest joint moves 1 rad at 0.5 rad/s: 2 s
  EXPECT_TRUE(arm.read().isApprox(Eigen::Vector3d(0.5, 1.0, -1.0)));
}

TEST(DriveLimits, MovesOutsideTheDriversRangeOrBelowTheEncodersAreNamed) {
  DriveLimits lim;  // 4096 counts per revolution, RoboClaw's command ranges
  const double count = lim.rad_per_count();
  EXPECT_EQ(move_problem(WheelMove{{10 * count, -10 * count}, 1.0, 1.0}, lim), "");
  EXPECT_EQ(move_problem(WheelMove{{5 * count, 0.0}, 1.0, 1.0}, lim), "");
  // Audit: wheel_radius 1e-300 commanded 5e+298 rad; 1e-5 m drives were 0.1 count.
  EXPECT_NE(move_problem(WheelMove{{5e298, 5e298}, 1.0, 1.0}, lim).find("beyond the drive's"),
            std::string::npos);
  EXPECT_NE(
      move_problem(WheelMove{{0.1 * count, 0.1 * count}, 1.0, 1.0}, lim).find("below the 5 counts"),
      std::string::npos);
  EXPECT_NE(move_problem(WheelMove{{std::nan(""), 1.0}, 1.0, 1.0}, lim).find("not finite"),
            std::string::npos);
  EXPECT_NE(move_problem(WheelMove{{1.0, 1.0}, 1e12, 1.0}, lim).find("wheel rate"),
            std::string::npos);
  EXPECT_NE(move_problem(WheelMove{{1.0, 1.0}, 1.0, 0.0}, lim).find("acceleration"),
            std::string::npos);
  // The limits of a rover config: the sim encoders' counts.
  sim::RoverConfig rover = sim::read_rover_config(data("rovers/srr-sim.yaml"));
  rover.sim->encoder_counts_per_rev = 1024;
  EXPECT_EQ(drive_limits(rover).counts_per_rev, 1024.0);
}

TEST(SimDrive, RefusesAMoveBeyondTheDriversRange) {
  SimRig r(0.0);
  SimMotorController drive(r.session);
  drive.open();
  drive.arm();
  EXPECT_THROW(drive.start_move(WheelMove{{5e298, 5e298}, 1.0, 1.0}), InternalError);
  EXPECT_THROW(drive.start_move(WheelMove{{1.0, 1.0}, 1e-12, 1.0}), InternalError);  // 1e12 s
  EXPECT_EQ(drive.poll(), MoveState::kDone);  // nothing started
}

TEST(Backends, UnbuiltBackendsAreInputErrors) {
  sim::RoverConfig rover = sim::read_rover_config(data("rovers/srr-sim.yaml"));
  rover.devices.drive.backend = "roboclaw";
  EXPECT_FALSE(is_simulated(rover));
  EXPECT_THROW(make_devices(rover, nullptr), InputError);
  sim::RoverConfig sim_rover = sim::read_rover_config(data("rovers/srr-sim.yaml"));
  EXPECT_TRUE(is_simulated(sim_rover));
  EXPECT_THROW(make_devices(sim_rover, nullptr), InputError);  // sim needs the world
}

}  // namespace
}  // namespace roverkit::devices
