// The simulated drive at the edge of the world (audit defect 3: a plan drove the simulated rover
// off the 12 m map, exit 0). A move that would take the rover's footprint (the circle through its
// wheel contacts) over the map's edge stops where it touches, and poll() faults; the fault
// latches. Moves that stay on the map run exactly as before: the edge is found on copies of the
// true motion, so the noise stream and the datasets are unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "expect_error.hpp"
#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/devices/sim_motor_controller.hpp"
#include "roverkit/devices/sim_session.hpp"
#include "roverkit/sim/rover_config.hpp"
#include "roverkit/sim/rover_motion.hpp"
#include "roverkit/sim/world.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::devices {
namespace {

std::string data(const std::string& rel) { return std::string(ROVERKIT_DATA_DIR) + "/" + rel; }

sim::WorldConfig flat_world() {
  sim::WorldConfig c;  // 12 m map: the edge at |x|, |y| = 6 m
  c.terrain.rms_height_m = 0.0;
  c.rocks.density_per_m2 = 0.0;
  c.soil.patches = 0;
  return c;
}

/// The SRR on a flat 12 m world, started at `start` (map frame), with its drive armed.
struct EdgeRig {
  explicit EdgeRig(const sim::StartPose& start)
      : rover(sim::read_rover_config(data("rovers/srr-sim.yaml"))),
        world(flat_world()),
        session(rover, world, camera::read_stereo_rig(data("rigs/hazcam.yaml")), start, 7),
        drive(session) {
    drive.open();
    drive.arm();
  }
  WheelMove drive_of(double metres) const {
    const sim::WheelCommand c = sim::drive_command(metres, rover);
    return {{c.left_rad, c.right_rad}, 0.05 / rover.wheel_radius, 0.05 / rover.wheel_radius};
  }
  /// Polls at 20 Hz like drive-rover until done; returns the fault's message, or "" when none.
  std::string run(const WheelMove& move) {
    drive.start_move(move);
    try {
      while (drive.poll() == MoveState::kRunning) session.clock().sleep_for_s(0.05);
    } catch (const ComputationError& e) {
      return e.message();
    }
    return {};
  }
  /// Distance from the body origin to the farthest wheel contact.
  double reach_m() const { return std::hypot(0.5 * rover.wheelbase, 0.5 * rover.track_width); }

  sim::RoverConfig rover;
  sim::World world;
  SimSession session;
  SimMotorController drive;
};

TEST(SimDriveEdge, AMoveOverTheEdgeStopsWhereTheFootprintTouchesItAndFaults) {
  EdgeRig r(sim::StartPose{"near_edge", 5.0, 0.0, 0.0});
  const std::int64_t t0 = r.session.clock().now_mono_ns();
  const std::string fault = r.run(r.drive_of(1.0));
  EXPECT_NE(fault.find("sim drive: the rover reached the edge of the world at (5.72, 0.00) m"),
            std::string::npos)
      << fault;
  const sim::PlanarPose p = r.session.motion().planar_pose();
  EXPECT_LT(p.x_m + r.reach_m(), 6.0);
  EXPECT_NEAR(p.x_m + r.reach_m(), 6.0, 1e-6);
  // It stopped early: the 1 m move (about 21 s) was cut off after about 0.72 m of wheel travel,
  // and the encoders read what the wheels turned.
  const double took_s = static_cast<double>(r.session.clock().now_mono_ns() - t0) * 1e-9;
  EXPECT_LT(took_s, 20.0);
  const double travelled_m = r.drive.read().left_rad * r.rover.wheel_radius;
  EXPECT_GT(travelled_m, 0.72);  // the body covers less than the wheels (firm-ground slip)
  EXPECT_LT(travelled_m, 0.9);
  // The fault latches: no motion, and pre-flight health says why.
  EXPECT_FALSE(r.drive.health().ok);
  EXPECT_NE(r.drive.health().detail.find("edge of the world"), std::string::npos);
  const ComputationError again = roverkit::testing::expect_error<ComputationError>(
      [&] { r.drive.start_move(r.drive_of(-0.1)); });
  EXPECT_NE(again.message().find("motion refused after a fault"), std::string::npos)
      << again.what();
  r.drive.stop();  // noexcept, any number of times
  EXPECT_EQ(r.drive.poll(), MoveState::kDone);
}

TEST(SimDriveEdge, EveryEdgeCounts) {
  // Reversing toward -x, and driving along +y after a start facing it.
  EdgeRig back(sim::StartPose{"back", -5.3, 1.0, 0.0});
  EXPECT_NE(back.run(back.drive_of(-0.8)).find("edge of the world at (-5.72, 1.00)"),
            std::string::npos);
  EdgeRig up(sim::StartPose{"up", -2.0, 5.4, 90.0});
  EXPECT_NE(up.run(up.drive_of(0.8)).find("edge of the world at (-2.00, 5.72)"), std::string::npos);
}

TEST(SimDriveEdge, ARoverAlreadyAtTheEdgeDoesNotMove) {
  EdgeRig r(sim::StartPose{"over", 5.9, 0.0, 0.0});
  const sim::PlanarPose before = r.session.motion().planar_pose();
  EXPECT_NE(r.run(r.drive_of(0.1)).find("edge of the world"), std::string::npos);
  EXPECT_EQ(r.session.motion().planar_pose().x_m, before.x_m);
  EXPECT_EQ(r.drive.read().left_rad, 0.0);
}

TEST(SimDriveEdge, MovesOnTheMapAreExactlyTheMotionModels) {
  // The same rover, ground, seed and start through RoverMotion directly: bit for bit the same
  // true poses after each move (the edge search must not draw from the noise stream), a turn in
  // place right by the edge included (the footprint does not grow as it turns).
  EdgeRig r(sim::StartPose{"near", 5.0, 0.0, 0.0});
  sim::RoverMotion ref(r.rover, r.world.terrain(), 7, sim::PlanarPose{5.0, 0.0, 0.0});
  const sim::WheelCommand turn = sim::turn_command(0.3, r.rover);
  const sim::WheelCommand fwd = sim::drive_command(0.25, r.rover);
  for (const sim::WheelCommand& c : {fwd, turn, turn, fwd}) {
    ASSERT_EQ(r.run({{c.left_rad, c.right_rad}, 0.5, 0.5}), "");
    ref.apply(c);
    EXPECT_EQ(r.session.motion().planar_pose().x_m, ref.planar_pose().x_m);
    EXPECT_EQ(r.session.motion().planar_pose().y_m, ref.planar_pose().y_m);
    EXPECT_EQ(r.session.motion().planar_pose().phi_rad, ref.planar_pose().phi_rad);
  }
  EXPECT_TRUE(r.drive.health().ok);
}

}  // namespace
}  // namespace roverkit::devices
