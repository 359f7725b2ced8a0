#pragma once
/// @file The `sim` drive backend: moves run on the simulated clock with the trapezoidal profile of
/// a distance-bounded move; encoders read the commanded wheel rotation (quantised), while the body
/// moves by the slip model of sim::RoverMotion when the move completes.
///
/// The world ends at its map's edge. A move that would take the rover's footprint (the circle
/// through its wheel contacts) to the edge is stopped where the footprint touches it, and poll()
/// throws a ComputationError: a fault that latches (every later start_move throws; health() is
/// not ok), as a real drive faults on an obstacle or a stall. The moves that stay on the map run
/// exactly as before (the edge is found on a copy of the true motion).

#include <string>

#include "roverkit/core/error.hpp"
#include "roverkit/devices/motor_controller.hpp"
#include "roverkit/devices/sim_session.hpp"

namespace roverkit::devices {

/// The simulated rover reached the edge of its world and stopped there (a drive fault that
/// resuming the same plan would meet again).
class WorldEdgeError : public ComputationError {
 public:
  using ComputationError::ComputationError;
};

class SimMotorController : public MotorController {
 public:
  explicit SimMotorController(SimSession& session) : session_(session) {}

  void open() override { opened_ = true; }
  DeviceHealth health() override;
  void arm() override { armed_ = true; }
  void stop() noexcept override;
  std::string backend() const override { return "sim"; }

  WheelRad read() override;
  void start_move(const WheelMove& move) override;
  MoveState poll() override;

 private:
  /// Share of the move done by now, along its profile (0..1).
  double profile_fraction() const;
  /// Share of `move` after which the rover's footprint touches the map's edge (1: never).
  double edge_fraction(const WheelMove& move) const;
  /// Whether the footprint of `motion` lies inside the map.
  bool on_map(const sim::RoverMotion& motion) const;

  SimSession& session_;
  bool opened_ = false;
  bool armed_ = false;
  bool moving_ = false;
  WheelMove move_;
  WheelRad start_rad_;        // true wheel rotation at the start of the move
  std::int64_t start_ns_ = 0;
  std::int64_t end_ns_ = 0;
  double duration_s_ = 0.0;
  double edge_fraction_ = 1.0;  // of the running move; < 1: it stops at the edge there
  std::string fault_;           // the latched fault, empty when none
};

}  // namespace roverkit::devices
