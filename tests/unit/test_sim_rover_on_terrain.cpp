// The two halves of the simulated world joined: the SRR-like rover driving on the default pit
// terrain (data/worlds/pit.yaml) through the GroundModel interface that Terrain implements.

#include <gtest/gtest.h>

#include <cmath>

#include "roverkit/core/pose.hpp"
#include "roverkit/sim/rover_config.hpp"
#include "roverkit/sim/rover_motion.hpp"
#include "roverkit/sim/terrain.hpp"
#include "roverkit/sim/world_config.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::sim {
namespace {

TEST(RoverOnTerrain, FollowsThePitGroundAndSlipsWhileTheEncodersSeeTheCommand) {
  const Terrain terrain(read_world_config(std::string(ROVERKIT_DATA_DIR) + "/worlds/pit.yaml"));
  const RoverConfig srr = read_rover_config(std::string(ROVERKIT_DATA_DIR) + "/rovers/srr-sim.yaml");
  RoverMotion rover(srr, terrain, 7);
  double commanded_m = 0.0, driven_m = 0.0;
  for (int step = 0; step < 10; ++step) {  // ten 10 cm drives, a 10 degree turn after every other
    const PlanarPose before = rover.planar_pose();
    rover.apply(drive_command(0.10, srr));
    commanded_m += 0.10;
    // A drive turns both sides alike, so it is straight: its displacement is the distance moved.
    const PlanarPose after = rover.planar_pose();
    driven_m += std::hypot(after.x_m - before.x_m, after.y_m - before.y_m);
    if (step % 2 == 1) rover.apply(turn_command(deg_to_rad(10.0), srr));
    // The body rides on the ground: its origin (on the ground under the wheelbase centre, REP
    // 103) stays within a few cm of the terrain there, rocks and relief included.
    const PlanarPose p = rover.planar_pose();
    EXPECT_NEAR(rover.z_m(), terrain.height(p.x_m, p.y_m), 0.05) << "step " << step;
    EXPECT_TRUE(rover.T_map_rover().matrix().allFinite());
  }
  // Encoders: the commanded wheel rotation, quantised (within one count per side).
  const double count_rad = 2.0 * M_PI / srr.sim->encoder_counts_per_rev;
  const double turn_rad = turn_command(deg_to_rad(10.0), srr).right_rad * 5.0;
  const double left_cmd = commanded_m / srr.wheel_radius - turn_rad;
  const double right_cmd = commanded_m / srr.wheel_radius + turn_rad;
  EXPECT_NEAR(rover.encoder_rad().left_rad, left_cmd, count_rad + 1e-9);
  EXPECT_NEAR(rover.encoder_rad().right_rad, right_cmd, count_rad + 1e-9);
  // The body slipped (firm-ground slip is 2 % for this rover, up to 12 % in soft soil; slopes
  // foreshorten the planar distance a little more): less than commanded, but not wildly so.
  EXPECT_LT(driven_m, 0.99 * commanded_m);
  EXPECT_GT(driven_m, 0.80 * commanded_m);
}

}  // namespace
}  // namespace roverkit::sim
