#pragma once
/// @file The state the `sim` backends share (hardware.md §1: "the sim backends share one
/// sim::World"), so motion, images and groundtruth.tum agree: the world, the rover's true motion,
/// the renderer and the simulated clock.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/devices/clock.hpp"
#include "roverkit/sim/rover_config.hpp"
#include "roverkit/sim/rover_motion.hpp"
#include "roverkit/sim/stereo_renderer.hpp"
#include "roverkit/sim/world.hpp"

namespace roverkit::devices {

class SimSession {
 public:
  /// `start` is the rover's start pose in the map; the dataset's world frame is fixed there
  /// (yaw and position; z on the ground under the rover). The world must outlive the session.
  SimSession(const sim::RoverConfig& rover, const sim::World& world, camera::StereoRig rig,
             const sim::StartPose& start, std::uint64_t seed);
  SimSession(const sim::RoverConfig& rover, const sim::World&& world, camera::StereoRig rig,
             const sim::StartPose& start, std::uint64_t seed) = delete;  // kept by reference

  SimClock& clock() { return clock_; }
  sim::RoverMotion& motion() { return motion_; }
  const sim::RoverMotion& motion() const { return motion_; }
  const sim::StereoRenderer& renderer() const { return renderer_; }
  const sim::World& world() const { return world_; }
  std::uint64_t seed() const { return seed_; }

  /// T_map_world: the start frame (design.md: world fixed at the start pose, z up).
  const Eigen::Isometry3d& T_map_world() const { return T_map_world_; }
  /// The rover's true pose in the world frame: the ground truth of the dataset.
  Eigen::Isometry3d T_world_rover() const;

  /// While true, the stereo source skips rendering and returns blank images with the stamps it
  /// would have had (drive-rover --resume re-runs committed steps to restore the true state).
  bool skip_rendering = false;

 private:
  const sim::World& world_;
  std::uint64_t seed_;
  SimClock clock_;
  sim::RoverMotion motion_;
  sim::StereoRenderer renderer_;
  Eigen::Isometry3d T_map_world_;
};

}  // namespace roverkit::devices
