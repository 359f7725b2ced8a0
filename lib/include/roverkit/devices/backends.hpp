#pragma once
/// @file Opens the devices a rover config names (hardware.md §1: `devices:` chooses each backend).
/// This build has the `sim` backends; an unknown or unbuilt backend is an InputError (exit 2).

#include <memory>

#include "roverkit/devices/arm_servos.hpp"
#include "roverkit/devices/motor_controller.hpp"
#include "roverkit/devices/sim_session.hpp"
#include "roverkit/devices/stereo_source.hpp"
#include "roverkit/sim/rover_config.hpp"

namespace roverkit::devices {

struct RoverDeviceSet {
  std::unique_ptr<MotorController> drive;
  std::unique_ptr<StereoSource> cameras;
  std::unique_ptr<ArmServos> arm;  ///< null for `arm: none`
  /// Stops every device (the one stop path); noexcept.
  void stop_all() noexcept;
};

/// Makes (does not open) the backends of `rover.devices`. `session` is needed when any backend is
/// `sim` (InputError naming the rover file otherwise); it must outlive the devices.
RoverDeviceSet make_devices(const sim::RoverConfig& rover, SimSession* session);

/// The limits of the drive the rover config names (before any device is made, so a plan can be
/// checked first): counts per wheel revolution from `sim.encoder_counts_per_rev` (sim) or
/// `devices.drive.counts_per_wheel_rev` (roboclaw; hardware.md §1), the command ranges of
/// RoboClaw cmd 46 for both. InputError naming the rover file for a bad counts_per_wheel_rev.
DriveLimits drive_limits(const sim::RoverConfig& rover);

/// Whether every backend of the rover is `sim` (or the arm is none): a simulated run.
bool is_simulated(const sim::RoverConfig& rover);

}  // namespace roverkit::devices
