#pragma once
/// @file The arm's three joints q1..q3 (hardware.md §1), radians. Backends: `sim` (here),
/// `dynamixel` (hardware issue). The arm's optics (the cue in the cameras) belong to HIPS.

#include <Eigen/Core>

#include "roverkit/devices/device.hpp"
#include "roverkit/devices/motor_controller.hpp"

namespace roverkit::devices {

class ArmServos : public Device {
 public:
  /// Present joint angles (rad), commanded-angle convention (joint offsets not removed).
  virtual Eigen::Vector3d read() = 0;
  /// Moves every joint to q (rad) at most `rate_rad_s` per joint; refuses q outside the limits.
  virtual void start_move(const Eigen::Vector3d& q, double rate_rad_s) = 0;
  virtual MoveState poll() = 0;
  /// Turns the torque off (only when stowed).
  virtual void relax() = 0;
};

}  // namespace roverkit::devices
