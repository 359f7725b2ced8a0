#pragma once
/// @file The skid-steer drive (hardware.md §1): cumulative wheel rotations per side, and
/// distance-bounded moves. Backends: `sim` (here), `roboclaw` (hardware issue).

#include <string>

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

/// What a drive can execute, in encoder counts (hardware.md §2.1: RoboClaw cmd 46 takes u32
/// distances and accelerations and i32 speeds in counts per second; the sim backend keeps the
/// same limits). A move outside them must never be sent: drive-rover checks every step of the
/// plan against them before the first move (exit 2), and again before each start_move.
struct DriveLimits {
  double counts_per_rev = 4096.0;             ///< encoder counts per wheel revolution
  double max_counts = 4294967295.0;           ///< largest distance of one move (u32)
  double max_rate_counts_s = 2147483647.0;    ///< largest speed (i32 QPPS)
  double max_accel_counts_s2 = 4294967295.0;  ///< largest acceleration (u32)
  /// Fewest counts a move must span on its longer side. The encoders resolve one count, and the
  /// shortfall check (20 % short is a fault, hardware.md §2.1) needs that count to be at most 20 %
  /// of the move; anything shorter could not be told from a stalled wheel.
  double min_counts = 5.0;

  double counts_per_rad() const;
  /// One encoder count, in wheel radians.
  double rad_per_count() const;
};

/// Empty when `move` is finite and within `limits` (deltas, rate and acceleration), else what is
/// wrong, in one phrase ("the left wheel's 5e+298 rad is 3.3e+302 encoder counts, beyond the
/// drive's 4294967295 a move"). Moves too short for the encoders count as wrong too.
std::string move_problem(const WheelMove& move, const DriveLimits& limits);

/// Duration (s) of the trapezoidal profile that covers `distance_rad` at `rate` and `accel`.
double trapezoid_duration_s(double distance_rad, double rate_rad_s, double accel_rad_s2);
/// Distance (rad) covered after `t_s` of that profile (0 before, distance_rad after the end).
double trapezoid_position(double distance_rad, double rate_rad_s, double accel_rad_s2, double t_s);

/// Stall detection of a running move (hardware.md §2.1 step 4, §5 layer 5): encoders still for
/// longer than `stall_s` while the commanded profile should have turned the faster wheel by at
/// least kStallCounts encoder counts in that time. A slow move (a low speed, the start or end of a
/// gentle ramp, a coarse encoder) changes its counts less often than every stall_s, and that is
/// not a stall; a move that advances kStallCounts within stall_s stalls after stall_s, as before.
class StallDetector {
 public:
  /// One count is where an exact encoder must have changed; the second is slack for the
  /// controller's following error and the command's latency (the host starts the profile's clock
  /// before the controller does, so it expects more than the wheel has done on the ramp).
  static constexpr double kStallCounts = 2.0;

  /// `start`: the reading before the move (the before counts); time 0 is the move's start.
  StallDetector(const WheelMove& move, const DriveLimits& limits, double stall_s,
                const WheelRad& start);
  /// Takes the reading at `t_s` (s after the move's start); true when the move has stalled.
  bool update(double t_s, const WheelRad& reading);
  /// How long the encoders had been still at the last update (s).
  double still_s() const { return still_s_; }

 private:
  /// Counts the faster wheel should turn between two times of the profile.
  double expected_counts(double from_s, double to_s) const;

  WheelMove move_;
  double peak_rad_ = 0.0;  // the faster wheel's distance, rad
  double counts_per_rad_ = 0.0;
  double stall_s_ = 0.0;
  WheelRad last_;
  double last_change_s_ = 0.0;
  double still_s_ = 0.0;
};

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
