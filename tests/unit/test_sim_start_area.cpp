// The world's start and safe areas (audit defects 1 and 3): a start heading must be finite and
// within a full turn either way (a finite 1e308 deg overflowed to NaN poses), named starts
// included; and the safe area, in which a start lies and which drive-rover keeps a plan's
// dead-reckoned path, is the map less 1 m at each edge.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/sim/world_config.hpp"

namespace roverkit::sim {
namespace {

constexpr const char* kFlat =
    "terrain: {rms_height_m: 0.0}\nrocks: {density_per_m2: 0.0}\nsoil: {patches: 0}\n";

std::string message_of(const std::function<void()>& f) {
  return roverkit::testing::expect_input_error(f).message();
}

TEST(StartArea, TheHeadingMustBeFiniteAndWithinAFullTurn) {
  const WorldConfig c = parse_world_config(kFlat, "w.yaml");
  EXPECT_NO_THROW(c.check_start(StartPose{"custom", 0.0, 0.0, 360.0}));
  EXPECT_NO_THROW(c.check_start(StartPose{"custom", 0.0, 0.0, -360.0}));
  EXPECT_FALSE(c.inside_start_area(StartPose{"custom", 0.0, 0.0, 1e308}));
  EXPECT_FALSE(c.inside_start_area(StartPose{"custom", 0.0, 0.0, 360.5}));
  EXPECT_EQ(message_of([&] {
              c.check_start(StartPose{"custom", 0.0, 0.0, 1e308});
            }),
            "start 'custom': the heading 1e+308 deg must be finite and in [-360, 360] deg");
  EXPECT_NE(message_of([&] {
              c.check_start(StartPose{"custom", 0.0, 0.0, -400.0});
            }).find("heading -400 deg"),
            std::string::npos);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NE(message_of([&] {
              c.check_start(StartPose{"custom", 0.0, 0.0, inf});
            }).find("heading inf deg"),
            std::string::npos);
}

TEST(StartArea, NamedStartsAreHeldToTheSameHeadings) {
  for (const char* yaw : {"1e308", "400", "-361"}) {
    const InputError e = roverkit::testing::expect_input_error([&] {
      parse_world_config(
          std::string(kFlat) + "starts:\n  far: {x_m: 1.0, y_m: 0.0, yaw_deg: " + yaw + "}\n",
          "w.yaml");
    });
    EXPECT_EQ(e.message(), "'starts.yaw_deg' must be a finite heading in [-360, 360] deg") << yaw;
    EXPECT_EQ(e.file(), "w.yaml");
  }
  const WorldConfig c = parse_world_config(
      std::string(kFlat) + "starts:\n  back: {x_m: 1.0, y_m: 0.0, yaw_deg: -180}\n", "w.yaml");
  EXPECT_DOUBLE_EQ(c.start("back").yaw_deg, -180.0);
}

TEST(SafeArea, IsTheMapLessOneMetreAtEachEdge) {
  const WorldConfig c = parse_world_config(kFlat, "w.yaml");  // 12 m
  EXPECT_DOUBLE_EQ(c.safe_half_extent_m(), 5.0);
  EXPECT_TRUE(c.inside_safe_area(4.99, -4.99));
  EXPECT_FALSE(c.inside_safe_area(5.0, 0.0));
  EXPECT_FALSE(c.inside_safe_area(0.0, -5.0));
  EXPECT_FALSE(c.inside_safe_area(std::nan(""), 0.0));
  EXPECT_FALSE(c.inside_safe_area(0.0, std::numeric_limits<double>::infinity()));
  WorldConfig big = c;
  big.terrain.size_m = 16.0;
  EXPECT_DOUBLE_EQ(big.safe_half_extent_m(), 7.0);
  EXPECT_TRUE(big.inside_safe_area(6.9, 6.9));
}

}  // namespace
}  // namespace roverkit::sim
