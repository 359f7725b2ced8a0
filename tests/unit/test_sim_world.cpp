// The world: objects and named starts in the world YAML (with their errors), the placed science
// rover and its cache frames in the map, and one ray caster for the ground and the objects.
#include <gtest/gtest.h>

#include <cmath>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/sim/world.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::sim {
namespace {

/// Expects an InputError whose message contains `what`, naming `file` (and `line` when > 0).
template <typename F>
void expect_bad(F&& f, const std::string& what, const std::string& file = {}, int line = 0) {
  const InputError e = roverkit::testing::expect_input_error(std::forward<F>(f));
  EXPECT_NE(e.message().find(what), std::string::npos) << e.what();
  if (!file.empty()) {
    EXPECT_EQ(e.file(), file) << e.what();
  }
  if (line > 0) {
    EXPECT_EQ(e.line(), line) << e.what();
  }
}

constexpr const char* kFlat = "terrain: {rms_height_m: 0.0}\nrocks: {density_per_m2: 0.0}\nsoil: {patches: 0}\n";

TEST(WorldConfig, ReadsObjectsAndStarts) {
  const WorldConfig c = parse_world_config(std::string(kFlat) +
                                               "objects:\n"
                                               "  - {model: science_rover, x_m: 2.0, y_m: 1.0, yaw_deg: 90}\n"
                                               "  - {model: lander, x_m: -3.0, y_m: 0.0}\n"
                                               "starts:\n"
                                               "  near: {x_m: 1.0, y_m: -1.0, yaw_deg: 45}\n",
                                           "w.yaml");
  ASSERT_EQ(c.objects.size(), 2u);
  EXPECT_EQ(c.objects[0].model, "science_rover");
  EXPECT_DOUBLE_EQ(c.objects[0].yaw_deg, 90.0);
  EXPECT_DOUBLE_EQ(c.objects[1].sink_m, 0.01);  // the default
  EXPECT_DOUBLE_EQ(c.start("near").yaw_deg, 45.0);
  EXPECT_DOUBLE_EQ(c.start("origin").x_m, 0.0);
}

TEST(WorldConfig, RefusesBadObjectsAndStarts) {
  expect_bad([] { parse_world_config("objects:\n  - {model: tree, x_m: 1, y_m: 1}\n", "w.yaml"); },
                     "science_rover or lander", "w.yaml", 2);
  expect_bad([] { parse_world_config("objects:\n  - {model: lander, x_m: 1}\n", "w.yaml"); },
                     "y_m", "w.yaml");
  expect_bad([] { parse_world_config("objects:\n  - {model: lander, x_m: 1, y_m: 1, colour: 3}\n", "w.yaml"); },
                     "colour", "w.yaml");
  expect_bad([] { parse_world_config("objects:\n  - {model: lander, x_m: 100, y_m: 1}\n", "w.yaml"); },
                     "inside the map", "w.yaml");
  expect_bad([] { parse_world_config("starts:\n  a: {x_m: 1, y_m: nan}\n", "w.yaml"); }, "", "w.yaml");
  const WorldConfig c = parse_world_config("starts:\n  a: {x_m: 1, y_m: 2}\n", "w.yaml");
  expect_bad([&] { c.start("b"); }, "known: origin, a");
}

TEST(WorldConfig, AStartOutsideTheMapIsRefused) {
  // Audit: drive-rover --start 1000,0,0 recorded featureless frames off the 12 m world.
  const WorldConfig c = parse_world_config(kFlat, "w.yaml");
  EXPECT_TRUE(c.inside_start_area(StartPose{"custom", 4.9, -4.9, 30.0}));
  EXPECT_NO_THROW(c.check_start(StartPose{"custom", 0.0, 0.0, 0.0}));
  expect_bad(
      [&] {
        c.check_start(StartPose{"custom", 1000.0, 0.0, 0.0});
      },
      "start 'custom' at (1000, 0) m lies outside the world's extent: its map is 12 m square");
  expect_bad([&] { c.check_start(StartPose{"custom", 0.0, -5.5, 0.0}); }, "below 5 m");
  expect_bad([&] { c.check_start(StartPose{"custom", 0.0, 0.0, std::nan("")}); }, "heading");
}

TEST(World, PlacesTheScienceRoverAndCastsRaysAtIt) {
  const World world(parse_world_config(std::string(kFlat) +
                                           "objects:\n  - {model: science_rover, x_m: 2.0, y_m: 0.0, yaw_deg: 90, sink_m: 0}\n",
                                       "w.yaml"));
  ASSERT_EQ(world.objects().size(), 1u);
  const std::optional<TargetInWorld> t = world.target();
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(t->T_map_target.translation().x(), 2.0, 1e-12);
  // The cache sits on the rear deck: behind the centre along the target's -x (map -y here),
  // well above the ground; the handle is above the cache.
  EXPECT_LT(t->T_map_cache.translation().y(), -0.05);
  EXPECT_GT(t->T_map_cache.translation().z(), 0.3);
  EXPECT_GT(t->T_map_handle.translation().z(), t->T_map_cache.translation().z());
  // A horizontal ray at body height from the origin towards the rover hits its mesh before the
  // ground; one above the mast misses everything within 5 m.
  SceneHit hit;
  ASSERT_TRUE(world.intersect(Eigen::Vector3d(0.0, 0.0, 0.27), Eigen::Vector3d::UnitX(), 20.0, 0.0, hit));
  EXPECT_EQ(hit.object, 0);
  EXPECT_NEAR(hit.t_m, 2.0 - 0.20 - 0.02, 0.03);  // the body's side (0.40 m wide, deck +2 cm)
  EXPECT_NEAR(hit.normal.x(), -1.0, 1e-6);
  EXPECT_FALSE(world.intersect(Eigen::Vector3d(0.0, 0.0, 2.0), Eigen::Vector3d::UnitX(), 5.0, 0.0, hit));
  EXPECT_TRUE(world.occluded(Eigen::Vector3d(0.0, 0.0, 0.27), Eigen::Vector3d::UnitX(), 5.0));
}

TEST(World, TheDefaultPitHasItsObjectsAndTheApproachStart) {
  const World world = World::from_file(std::string(ROVERKIT_DATA_DIR) + "/worlds/pit.yaml");
  EXPECT_EQ(world.objects().size(), 2u);
  ASSERT_TRUE(world.target().has_value());
  const StartPose a = world.start("approach");
  // 1 m short of the retrieval pose, 0.90 m behind the target's centre, facing it.
  const Eigen::Vector3d to_target = world.target()->T_map_target.translation() - Eigen::Vector3d(a.x_m, a.y_m, 0.0);
  EXPECT_NEAR(std::hypot(to_target.x(), to_target.y()), 1.9, 0.02);
  EXPECT_NEAR(std::atan2(to_target.y(), to_target.x()) * 180.0 / 3.14159265358979323846, a.yaw_deg, 1.0);
}

}  // namespace
}  // namespace roverkit::sim
