// Rover config (data/rovers/*.yaml) and the simulated rover's true motion (issue 3).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/sim/rover_config.hpp"
#include "roverkit/sim/rover_motion.hpp"
#include "roverkit_test_config.hpp"

namespace {

using roverkit::InputError;
using roverkit::testing::expect_input_error;
using namespace roverkit::sim;

constexpr double kPi = 3.14159265358979323846;
const std::string kRovers = std::string(ROVERKIT_DATA_DIR) + "/rovers/";

/// A nominal rover whose truth equals its config, with no slip and no dig-in.
RoverConfig ideal_config(int wheels = 4) {
  RoverConfig c;
  c.name = "ideal";
  c.wheels = wheels;
  c.wheel_radius = 0.0635;
  c.track_width = 0.38;
  c.wheelbase = 0.40;
  c.effective_track_factor = 1.45;
  c.rig = "rig.yaml";
  c.devices.drive.backend = "sim";
  c.devices.cameras.backend = "sim";
  SimRoverParams s;
  s.firm_slip = 0.0;
  s.soil_slip_gain = 0.0;
  s.track_factor_soil_gain = 0.0;
  s.dig_in_std = 0.0;
  c.sim = s;
  return c;
}

const char* kMinimalYaml =
    "name: t\n"
    "wheels: 4\n"
    "wheel_radius: 0.1\n"
    "track_width: 0.5\n"
    "wheelbase: 0.6\n"
    "rig: r.yaml\n"
    "devices:\n"
    "  drive: {backend: sim}\n"
    "  cameras: {backend: sim}\n";

// ---------------------------------------------------------------------------- config

TEST(RoverConfig, DataFilesLoadAndPassCheck) {
  const RoverConfig srr = read_rover_config(kRovers + "srr-sim.yaml");
  EXPECT_EQ(srr.name, "srr-sim");
  EXPECT_EQ(srr.wheels, 4);
  EXPECT_DOUBLE_EQ(srr.wheel_radius, 0.0635);
  EXPECT_DOUBLE_EQ(srr.track_width, 0.38);
  EXPECT_DOUBLE_EQ(srr.wheelbase, 0.40);
  EXPECT_DOUBLE_EQ(srr.effective_track_factor, 1.45);
  EXPECT_EQ(srr.rig, "../rigs/hazcam.yaml");
  EXPECT_EQ(srr.resolve(srr.rig), (std::string(ROVERKIT_DATA_DIR) + "/rigs/hazcam.yaml"));
  EXPECT_EQ(srr.devices.drive.backend, "sim");
  EXPECT_EQ(srr.devices.arm.backend, "sim");
  EXPECT_EQ(srr.devices.arm.node["model"].as<std::string>(), "../arms/sra-arm.yaml");
  EXPECT_EQ(srr.devices.cameras.backend, "sim");
  ASSERT_TRUE(srr.sim.has_value());
  EXPECT_EQ(srr.sim->encoder_counts_per_rev, 4096);
  EXPECT_NO_THROW(srr.check());

  const RoverConfig lsr = read_rover_config(kRovers + "lsr-sim.yaml");
  EXPECT_EQ(lsr.wheels, 6);
  EXPECT_EQ(lsr.devices.arm.backend, "none");
  ASSERT_TRUE(lsr.sim.has_value());
  // The LSR is the more slip-prone rover.
  EXPECT_GT(lsr.sim->firm_slip + lsr.sim->soil_slip_gain,
            srr.sim->firm_slip + srr.sim->soil_slip_gain);
  EXPECT_GT(lsr.sim->track_factor_soil_gain, srr.sim->track_factor_soil_gain);
  EXPECT_GT(lsr.wheel_radius, srr.wheel_radius);
  EXPECT_NE(lsr.true_wheel_radius(), lsr.wheel_radius);  // truth differs from the nominal config
  EXPECT_NO_THROW(lsr.check());
}

TEST(RoverConfig, DefaultsWithoutSimAndSafety) {
  const RoverConfig c = parse_rover_config(kMinimalYaml, "min.yaml");
  EXPECT_FALSE(c.sim.has_value());
  EXPECT_DOUBLE_EQ(c.effective_track_factor, 1.0);
  EXPECT_EQ(c.devices.arm.backend, "none");
  EXPECT_DOUBLE_EQ(c.safety.max_step_m, SafetyLimits{}.max_step_m);
  EXPECT_DOUBLE_EQ(c.true_wheel_radius(), 0.1);
  EXPECT_DOUBLE_EQ(c.true_track_factor(), 1.0);
  // An empty sim block takes SimRoverParams' defaults, truth from the nominal values.
  const RoverConfig s = parse_rover_config(std::string(kMinimalYaml) + "sim: {}\n", "s.yaml");
  ASSERT_TRUE(s.sim.has_value());
  EXPECT_DOUBLE_EQ(s.sim->firm_slip, SimRoverParams{}.firm_slip);
  EXPECT_FALSE(s.sim->true_wheel_radius_m.has_value());
}

TEST(RoverConfig, UnknownKeysHaveTheirLine) {
  const InputError top = expect_input_error(
      [] { parse_rover_config(std::string(kMinimalYaml) + "wheel_radus: 0.1\n", "top.yaml"); });
  EXPECT_NE(top.message().find("unknown key 'wheel_radus'"), std::string::npos) << top.what();
  EXPECT_EQ(top.file(), "top.yaml");
  EXPECT_EQ(top.line(), 10);

  const InputError sim = expect_input_error([] {
    parse_rover_config(std::string(kMinimalYaml) + "sim:\n  firm_slip: 0.1\n  slipp: 2\n",
                       "s.yaml");
  });
  EXPECT_NE(sim.message().find("'sim.slipp'"), std::string::npos) << sim.what();
  EXPECT_EQ(sim.line(), 12);

  const InputError dev = expect_input_error([] {
    parse_rover_config(std::string(kMinimalYaml) + "  lidar: {backend: sim}\n", "d.yaml");
  });
  EXPECT_NE(dev.message().find("'devices.lidar'"), std::string::npos) << dev.what();
  EXPECT_EQ(dev.line(), 10);

  const InputError safety = expect_input_error([] {
    parse_rover_config(std::string(kMinimalYaml) + "safety: {max_sped_mps: 1}\n", "f.yaml");
  });
  EXPECT_NE(safety.message().find("'safety.max_sped_mps'"), std::string::npos) << safety.what();

  const InputError backend = expect_input_error([] {
    parse_rover_config(
        "name: t\nwheels: 4\nwheel_radius: 0.1\ntrack_width: 0.5\nwheelbase: 0.6\nrig: r.yaml\n"
        "devices:\n  drive: {backend: roboclow}\n  cameras: {backend: sim}\n",
        "b.yaml");
  });
  EXPECT_NE(backend.message().find("devices.drive.backend"), std::string::npos) << backend.what();
  EXPECT_EQ(backend.line(), 8);
}

TEST(RoverConfig, ImplausibleGeometryAndLimitsAreRefusedNamingTheKeyAndLine) {
  // Audit: wheel_radius 1e-300 passed and commanded 5e+298 rad to the motors.
  const std::string m = kMinimalYaml;
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = m;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  struct Case {
    std::string text;
    std::string key;
    int line;
  };
  const Case cases[] = {
      {replaced("wheel_radius: 0.1", "wheel_radius: 1e-300"),
       "'wheel_radius' must be a finite number in [0.01, 1] m (got 1e-300)", 3},
      {replaced("wheel_radius: 0.1", "wheel_radius: 1e300"), "'wheel_radius'", 3},
      {replaced("track_width: 0.5", "track_width: 500"), "'track_width'", 4},
      {replaced("wheelbase: 0.6", "wheelbase: 0.001"), "'wheelbase'", 5},
      {m + "effective_track_factor: 50\n", "'effective_track_factor'", 10},
      {m + "safety: {max_speed_mps: 1e9}\n", "'safety.max_speed_mps'", 10},
      {m + "safety:\n  max_step_m: 0.25\n  deadline_factor: 1e6\n", "'safety.deadline_factor'", 12},
      {m + "sim:\n  true_wheel_radius: 1e-300\n", "'sim.true_wheel_radius'", 11},
      {m + "sim: {encoder_counts_per_rev: 2000000000}\n", "'sim.encoder_counts_per_rev'", 10},
  };
  for (const Case& c : cases) {
    const InputError e = expect_input_error([&] { parse_rover_config(c.text, "bounds.yaml"); });
    EXPECT_NE(e.message().find(c.key), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), "bounds.yaml") << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
  }
  // The data rovers lie well inside.
  EXPECT_NO_THROW(read_rover_config(kRovers + "lsr-sim.yaml"));
  EXPECT_NO_THROW(
      parse_rover_config(replaced("wheel_radius: 0.1", "wheel_radius: 0.01"), "edge.yaml"));
}

TEST(RoverConfig, RejectsBadValuesNamingTheKey) {
  const auto message_of = [](const std::string& text) {
    return expect_input_error([&] { parse_rover_config(text, "bad.yaml"); }).message();
  };
  const std::string m = kMinimalYaml;
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = m;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  EXPECT_NE(message_of(replaced("wheels: 4", "wheels: 5")).find("'wheels'"), std::string::npos);
  EXPECT_NE(message_of(replaced("wheel_radius: 0.1", "wheel_radius: -0.1")).find("'wheel_radius'"),
            std::string::npos);
  EXPECT_NE(message_of(replaced("track_width: 0.5", "track_width: .nan")).find("'track_width'"),
            std::string::npos);
  EXPECT_NE(message_of(m + "effective_track_factor: 0.9\n").find("'effective_track_factor'"),
            std::string::npos);
  EXPECT_NE(message_of(m + "sim: {firm_slip: 0.2, soil_slip_gain: 0.1}\n").find("soil_slip_gain"),
            std::string::npos);
  EXPECT_NE(message_of(m + "sim: {encoder_counts_per_rev: 0}\n").find("encoder_counts_per_rev"),
            std::string::npos);
  EXPECT_NE(message_of(m + "sim: {true_track_factor: 0.5}\n").find("true_track_factor"),
            std::string::npos);
  EXPECT_THROW(parse_rover_config(replaced("wheels: 4", "wheels: four"), "w.yaml"), InputError);

  // check() on a struct built in code: NaN fails, naming the key.
  RoverConfig c = ideal_config();
  EXPECT_NO_THROW(c.check());
  c.wheel_radius = std::numeric_limits<double>::quiet_NaN();
  const InputError nan = expect_input_error([&] { c.check(); });
  EXPECT_NE(nan.message().find("'wheel_radius'"), std::string::npos) << nan.what();
  c = ideal_config();
  c.sim->dig_in_std = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(c.check(), InputError);
  c = ideal_config();
  c.wheels = 5;
  EXPECT_THROW(c.check(), InputError);
  const FlatGround flat;
  EXPECT_THROW(RoverMotion(c, flat, 1), InputError);
}

// ---------------------------------------------------------------------------- motion

TEST(RoverMotion, CommandsUseTheNominalConfig) {
  const RoverConfig c = ideal_config();
  const WheelCommand d = drive_command(1.0, c);
  EXPECT_DOUBLE_EQ(d.left_rad, 1.0 / 0.0635);
  EXPECT_DOUBLE_EQ(d.right_rad, 1.0 / 0.0635);
  const WheelCommand t = turn_command(0.5, c);  // CCW: left backwards
  EXPECT_DOUBLE_EQ(t.left_rad, -0.5 * 1.45 * 0.19 / 0.0635);
  EXPECT_DOUBLE_EQ(t.right_rad, 0.5 * 1.45 * 0.19 / 0.0635);
}

TEST(RoverMotion, IdealDriveAndTurnAreExact) {
  const FlatGround ground;
  for (int wheels : {4, 6}) {
    RoverMotion rover(ideal_config(wheels), ground, 7);
    rover.apply(drive_command(1.0, rover.config()));
    EXPECT_NEAR(rover.planar_pose().x_m, 1.0, 1e-9);
    EXPECT_NEAR(rover.planar_pose().y_m, 0.0, 1e-9);
    EXPECT_NEAR(rover.planar_pose().phi_rad, 0.0, 1e-12);

    rover.apply(turn_command(kPi / 2.0, rover.config()));
    EXPECT_NEAR(rover.planar_pose().x_m, 1.0, 1e-9);  // in place
    EXPECT_NEAR(rover.planar_pose().y_m, 0.0, 1e-9);
    EXPECT_NEAR(rover.planar_pose().phi_rad, kPi / 2.0, 1e-9);
    EXPECT_NEAR(rover.z_m(), 0.0, 1e-12);
    EXPECT_NEAR(rover.roll_rad(), 0.0, 1e-12);
    EXPECT_NEAR(rover.pitch_rad(), 0.0, 1e-12);
  }
}

TEST(RoverMotion, IdealSequenceLandsOnTheExpectedPose) {
  const FlatGround ground;
  RoverMotion rover(ideal_config(), ground, 1, PlanarPose{2.0, -1.0, 0.25});
  const RoverConfig& c = rover.config();
  rover.apply(drive_command(1.5, c));       // to (2 + 1.5 cos .25, -1 + 1.5 sin .25)
  rover.apply(turn_command(kPi / 2.0, c));  // heading .25 + pi/2
  rover.apply(drive_command(0.5, c));
  rover.apply(turn_command(-3.0 * kPi / 4.0, c));  // heading .25 - pi/4
  rover.apply(drive_command(-0.3, c));             // reversing
  double x = 2.0 + 1.5 * std::cos(0.25);
  double y = -1.0 + 1.5 * std::sin(0.25);
  x += 0.5 * std::cos(0.25 + kPi / 2.0);
  y += 0.5 * std::sin(0.25 + kPi / 2.0);
  x -= 0.3 * std::cos(0.25 - kPi / 4.0);
  y -= 0.3 * std::sin(0.25 - kPi / 4.0);
  EXPECT_NEAR(rover.planar_pose().x_m, x, 1e-9);
  EXPECT_NEAR(rover.planar_pose().y_m, y, 1e-9);
  EXPECT_NEAR(rover.planar_pose().phi_rad, 0.25 - kPi / 4.0, 1e-9);

  // A simultaneous arc (unequal wheels) is exact too: radius R, angle a.
  RoverMotion arc(ideal_config(), ground, 1);
  const double a = 0.8;
  const double R = 2.0;
  const double half_eff = 1.45 * 0.38 / 2.0;
  arc.apply({a * (R - half_eff) / 0.0635, a * (R + half_eff) / 0.0635});
  EXPECT_NEAR(arc.planar_pose().x_m, R * std::sin(a), 1e-9);
  EXPECT_NEAR(arc.planar_pose().y_m, R * (1.0 - std::cos(a)), 1e-9);
  EXPECT_NEAR(arc.planar_pose().phi_rad, a, 1e-9);
}

TEST(RoverMotion, SlipShortensDrivesWhileEncodersSeeTheCommand) {
  RoverConfig c = ideal_config();
  c.sim->firm_slip = 0.02;
  c.sim->soil_slip_gain = 0.10;
  for (double soil : {0.0, 0.5, 1.0}) {
    const FlatGround ground(soil);
    RoverMotion rover(c, ground, 3);
    const WheelCommand cmd = drive_command(2.0, c);
    rover.apply(cmd);
    const double s = 0.02 + 0.10 * soil;
    EXPECT_NEAR(rover.last_slip(), s, 1e-15);
    EXPECT_NEAR(rover.planar_pose().x_m, (1.0 - s) * 2.0, 1e-9) << "soil " << soil;
    EXPECT_NEAR(rover.planar_pose().y_m, 0.0, 1e-12);
    // The wheels turned exactly as commanded; the encoders say so to within one count.
    EXPECT_DOUBLE_EQ(rover.wheel_rad().left_rad, cmd.left_rad);
    const double count_rad = 2.0 * kPi / 4096.0;
    EXPECT_NEAR(rover.encoder_rad().left_rad, cmd.left_rad, count_rad);
    EXPECT_NEAR(rover.encoder_rad().right_rad, cmd.right_rad, count_rad);
    EXPECT_LE(rover.encoder_rad().left_rad, cmd.left_rad);  // floor
  }
  // A true wheel radius other than the nominal one scales the drive.
  c.sim->firm_slip = 0.0;
  c.sim->soil_slip_gain = 0.0;
  c.sim->true_wheel_radius_m = 0.0635 * 1.01;
  const FlatGround firm;
  RoverMotion big(c, firm, 3);
  big.apply(drive_command(1.0, c));
  EXPECT_NEAR(big.planar_pose().x_m, 1.01, 1e-9);
}

TEST(RoverMotion, TurnsComeOutShortInSoftSoil) {
  RoverConfig c = ideal_config();
  c.sim->track_factor_soil_gain = 0.3;
  c.sim->firm_slip = 0.05;  // along-track slip does not touch a point turn
  for (double soil : {0.0, 0.5, 1.0}) {
    const FlatGround ground(soil);
    RoverMotion rover(c, ground, 3);
    rover.apply(turn_command(kPi / 2.0, c));
    const double factor = 1.45 + 0.3 * soil;
    EXPECT_NEAR(rover.last_track_factor(), factor, 1e-15);
    EXPECT_NEAR(rover.planar_pose().phi_rad, kPi / 2.0 * 1.45 / factor, 1e-9) << "soil " << soil;
    EXPECT_NEAR(rover.planar_pose().x_m, 0.0, 1e-12);
    // Encoders still report the full commanded turn.
    EXPECT_NEAR(rover.encoder_rad().right_rad, turn_command(kPi / 2.0, c).right_rad,
                2.0 * kPi / 4096.0);
  }
  // A true factor above the nominal one makes turns short on firm ground too.
  c.sim->true_track_factor = 1.6;
  const FlatGround firm;
  RoverMotion rover(c, firm, 3);
  rover.apply(turn_command(1.0, c));
  EXPECT_NEAR(rover.planar_pose().phi_rad, 1.45 / 1.6, 1e-9);
}

TEST(RoverMotion, DigInIsSeededAndProportionalToTheTurn) {
  RoverConfig c = ideal_config();
  c.sim->dig_in_std = 0.02;
  const FlatGround ground;
  const auto run = [&](std::uint64_t seed, double turn_rad) {
    RoverMotion rover(c, ground, seed);
    rover.apply(turn_command(turn_rad, c));
    return rover.planar_pose().phi_rad;
  };
  const double a = run(42, 1.0);
  EXPECT_EQ(a, run(42, 1.0));  // deterministic for a seed
  EXPECT_NE(a, run(43, 1.0));  // another seed, another error
  EXPECT_NE(a, 1.0);
  EXPECT_LE(std::abs(a - 1.0), 3.0 * 0.02 + 1e-12);  // clamped at 3 sigma
  // Same draw, half the turn: half the error.
  EXPECT_NEAR(run(42, 0.5) - 0.5, (a - 1.0) / 2.0, 1e-12);
  // A straight drive has no yaw to scale.
  RoverMotion straight(c, ground, 42);
  straight.apply(drive_command(1.0, c));
  EXPECT_NEAR(straight.planar_pose().phi_rad, 0.0, 1e-12);
  // seed_offset shifts the stream.
  c.sim->seed_offset = 1;
  EXPECT_EQ(run(42, 1.0), [&] {
    RoverConfig c0 = c;
    c0.sim->seed_offset = 0;
    RoverMotion rover(c0, ground, 43);
    rover.apply(turn_command(1.0, c0));
    return rover.planar_pose().phi_rad;
  }());
  // Many turns: the errors average out (zero-mean), spread near dig_in_std.
  c.sim->seed_offset = 0;
  double sum = 0.0;
  double sum2 = 0.0;
  RoverMotion many(c, ground, 5);
  const int n = 400;
  double before = 0.0;
  for (int i = 0; i < n; ++i) {
    many.apply(turn_command(0.1, c));
    const double e = roverkit::wrap_to_pi(many.planar_pose().phi_rad - before) / 0.1 - 1.0;
    before = many.planar_pose().phi_rad;
    sum += e;
    sum2 += e * e;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.004);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.02, 0.004);
}

TEST(RoverMotion, FollowsATiltedPlane) {
  const double z0 = 0.3, gx = 0.1, gy = -0.05;
  const PlaneGround plane(z0, gx, gy);
  for (int wheels : {4, 6}) {
    for (double yaw : {0.0, 0.6, -2.0}) {
      RoverMotion rover(ideal_config(wheels), plane, 1, PlanarPose{1.0, 2.0, yaw});
      const Eigen::Isometry3d T = rover.T_map_rover();
      // Origin on the plane, body z along its normal, body x and y in it.
      EXPECT_NEAR(T.translation().z(), z0 + gx * 1.0 + gy * 2.0, 1e-12);
      const Eigen::Vector3d n = Eigen::Vector3d(-gx, -gy, 1.0).normalized();
      EXPECT_NEAR((T.linear().col(2) - n).norm(), 0.0, 1e-12) << wheels << " " << yaw;
      EXPECT_NEAR(T.linear().col(0).dot(n), 0.0, 1e-12);
      // Heading is kept: body x projects onto the yaw direction.
      EXPECT_NEAR(std::atan2(T.linear()(1, 0), T.linear()(0, 0)), yaw, 1e-12);
      // Slopes along and across the heading: nose down positive pitch, left up positive roll.
      const double b = gx * std::cos(yaw) + gy * std::sin(yaw);
      const double c = -gx * std::sin(yaw) + gy * std::cos(yaw);
      EXPECT_NEAR(rover.pitch_rad(), -std::atan(b), 1e-12);
      EXPECT_NEAR(rover.roll_rad(), std::asin(c / std::sqrt(1.0 + b * b + c * c)), 1e-12);
    }
  }
  // Driving up the x slope: 1 m along the ground covers cos(pitch) horizontally, and z follows.
  const PlaneGround slope(0.0, 0.1, 0.0);  // RoverMotion keeps the ground by reference
  RoverMotion rover(ideal_config(), slope, 1);
  rover.apply(drive_command(1.0, rover.config()));
  EXPECT_NEAR(rover.planar_pose().x_m, std::cos(std::atan(0.1)), 1e-9);
  EXPECT_NEAR(rover.z_m(), 0.1 * rover.planar_pose().x_m, 1e-9);
  EXPECT_NEAR(rover.pitch_rad(), -std::atan(0.1), 1e-12);
}

/// A bump under one wheel: the body rests on it, no wheel sinks into the ground.
class BumpGround : public GroundModel {
 public:
  double height(double x_m, double y_m) const override {
    return (x_m > 0.1 && y_m > 0.1) ? 0.04 : 0.0;  // the front-left wheel only
  }
  double soil_slip(double, double) const override { return 0.0; }
};

TEST(RoverMotion, RestsOnTheContactsOfUnevenGround) {
  const BumpGround bump;
  RoverMotion rover(ideal_config(), bump, 1);
  const Eigen::Isometry3d T = rover.T_map_rover();
  for (double x : {0.2, -0.2}) {
    for (double y : {0.19, -0.19}) {
      const Eigen::Vector3d contact = T * Eigen::Vector3d(x, y, 0.0);
      EXPECT_GE(contact.z(), bump.height(contact.x(), contact.y()) - 1e-3) << x << " " << y;
    }
  }
  EXPECT_LT(rover.pitch_rad(), 0.0);  // front up
  EXPECT_GT(rover.roll_rad(), 0.0);   // left up
}

TEST(RoverMotion, EncodersQuantiseByFloor) {
  RoverConfig c = ideal_config();
  c.sim->encoder_counts_per_rev = 100;
  const FlatGround ground;
  RoverMotion rover(c, ground, 1);
  const double count_rad = 2.0 * kPi / 100.0;
  rover.apply({10.5 * count_rad, -0.5 * count_rad});
  EXPECT_EQ(rover.encoder_counts().left, 10);
  EXPECT_EQ(rover.encoder_counts().right, -1);
  EXPECT_DOUBLE_EQ(rover.encoder_rad().left_rad, 10.0 * count_rad);
  EXPECT_DOUBLE_EQ(rover.encoder_rad().right_rad, -count_rad);
  rover.apply({100.0 * count_rad, 0.0});  // one more revolution
  EXPECT_EQ(rover.encoder_counts().left, 110);
}

TEST(RoverMotion, DataRoversSlipAsConfigured) {
  // Firm and soft soil on both data rovers: drives and turns come out short by the model.
  for (const char* name : {"srr-sim.yaml", "lsr-sim.yaml"}) {
    const RoverConfig c = read_rover_config(kRovers + name);
    const SimRoverParams& s = *c.sim;
    for (double soil : {0.0, 1.0}) {
      const FlatGround ground(soil);
      RoverMotion drive(c, ground, 11);
      drive.apply(drive_command(1.0, c));
      const double r_ratio = c.true_wheel_radius() / c.wheel_radius;
      EXPECT_NEAR(drive.planar_pose().x_m, r_ratio * (1.0 - s.firm_slip - s.soil_slip_gain * soil),
                  1e-9)
          << name << " soil " << soil;
      EXPECT_GE(drive.planar_pose().x_m, 0.75);
      RoverMotion turn(c, ground, 11);
      turn.apply(turn_command(kPi / 2.0, c));
      const double nominal_ratio = r_ratio * c.effective_track_factor /
                                   (c.true_track_factor() + s.track_factor_soil_gain * soil);
      EXPECT_NEAR(turn.planar_pose().phi_rad / (kPi / 2.0), nominal_ratio,
                  3.0 * s.dig_in_std + 1e-12);
      EXPECT_LT(turn.planar_pose().phi_rad, kPi / 2.0 * 1.07);
    }
  }
}

}  // namespace
