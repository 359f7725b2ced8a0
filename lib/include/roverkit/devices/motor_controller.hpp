#pragma once
/// @file The skid-steer drive (hardware.md §1): cumulative wheel rotations per side, and
/// distance-bounded moves. Backends: `sim` (here), `roboclaw` (hardware issue).

#include "roverkit/devices/device.hpp"

namespace roverkit::devices {

/// Cumulative rotation of the left and right wheel sets (rad); positive rolls forward.
struct WheelRad {
  double left_rad = 0.0;
  double right_rad = 0.0;
};

/// A distance-bounded move: each side turns by its delta (rad), at most `rate` (rad/s, of the
/// faster side; the slower side is scaled so both finish together) with acceleration `accel`
/// (rad/s^2): a trapezoidal profile.
struct WheelMove {
  WheelRad delta;
  double rate_rad_s = 0.0;
  double accel_rad_s2 = 0.0;
};

enum class MoveState { kRunning, kDone };

/// Duration (s) of the trapezoidal profile that covers `distance_rad` at `rate` and `accel`.
double trapezoid_duration_s(double distance_rad, double rate_rad_s, double accel_rad_s2);
/// Distance (rad) covered after `t_s` of that profile (0 before, distance_rad after the end).
double trapezoid_position(double distance_rad, double rate_rad_s, double accel_rad_s2, double t_s);

class MotorController : public Device {
 public:
  /// Encoder reading, converted to rad (quantised by the encoder).
  virtual WheelRad read() = 0;
  /// Starts a move; throws (ComputationError) when not armed or after a fault.
  virtual void start_move(const WheelMove& move) = 0;
  /// Whether the move runs; a fault throws and latches.
  virtual MoveState poll() = 0;
};

}  // namespace roverkit::devices
