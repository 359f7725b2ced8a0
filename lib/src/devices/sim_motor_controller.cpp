#include "roverkit/devices/sim_motor_controller.hpp"

#include <algorithm>
#include <cmath>

#include "roverkit/core/error.hpp"

namespace roverkit::devices {
namespace {
double quantise(double rad, int counts_per_rev) {
  const double k = counts_per_rev / (2.0 * 3.14159265358979323846);
  return std::floor(rad * k) / k;
}
}  // namespace

DeviceHealth SimMotorController::health() {
  DeviceHealth h;
  h.ok = opened_;
  h.detail = opened_ ? "sim drive: ok" : "sim drive: not open";
  h.battery_v = 0.0;  // no battery model: pre-flight skips the check
  return h;
}

void SimMotorController::stop() noexcept {
  // A stop mid-move leaves the body where the profile had taken it: apply the part done so far.
  if (!moving_) return;
  const double f = profile_fraction();
  moving_ = false;
  try {
    session_.motion().apply({move_.delta.left_rad * f, move_.delta.right_rad * f});
  } catch (...) {
  }
}

double SimMotorController::profile_fraction() const {
  const double t = static_cast<double>(session_.clock().now_mono_ns() - start_ns_) * 1e-9;
  const double peak = std::max(std::abs(move_.delta.left_rad), std::abs(move_.delta.right_rad));
  return peak > 0.0 ? trapezoid_position(peak, move_.rate_rad_s, move_.accel_rad_s2, t) / peak : 1.0;
}

WheelRad SimMotorController::read() {
  const int cpr = session_.motion().params().encoder_counts_per_rev;
  if (!moving_) {
    const sim::WheelRad w = session_.motion().encoder_rad();
    return {w.left_rad, w.right_rad};
  }
  // During a move the wheels follow the profile; both sides share its time base.
  const double s = profile_fraction();
  return {quantise(start_rad_.left_rad + s * move_.delta.left_rad, cpr),
          quantise(start_rad_.right_rad + s * move_.delta.right_rad, cpr)};
}

void SimMotorController::start_move(const WheelMove& move) {
  if (!opened_) throw InternalError("sim drive: start_move before open()");
  if (!armed_) throw ComputationError("sim drive: motion refused, not armed");
  if (moving_) throw InternalError("sim drive: start_move while a move runs");
  if (!(move.rate_rad_s > 0.0) || !(move.accel_rad_s2 > 0.0) || !std::isfinite(move.delta.left_rad) ||
      !std::isfinite(move.delta.right_rad)) {
    throw InternalError("sim drive: bad move (rate and acceleration must be > 0, deltas finite)");
  }
  // The command ranges of a real drive (RoboClaw cmd 46), which the sim keeps too.
  DriveLimits limits;
  limits.counts_per_rev = session_.motion().params().encoder_counts_per_rev;
  limits.min_counts = 0.0;  // short moves are the caller's policy (drive-rover refuses them)
  if (const std::string problem = move_problem(move, limits); !problem.empty()) {
    throw InternalError("sim drive: move refused: " + problem);
  }
  move_ = move;
  const sim::WheelRad w = session_.motion().wheel_rad();
  start_rad_ = {w.left_rad, w.right_rad};
  const double peak = std::max(std::abs(move.delta.left_rad), std::abs(move.delta.right_rad));
  duration_s_ = trapezoid_duration_s(peak, move.rate_rad_s, move.accel_rad_s2);
  if (!(duration_s_ <= Clock::kMaxWaitS)) {
    throw InternalError("sim drive: move refused: it would take " + std::to_string(duration_s_) +
                        " s");
  }
  start_ns_ = session_.clock().now_mono_ns();
  end_ns_ = start_ns_ + static_cast<std::int64_t>(std::llround(duration_s_ * 1e9));
  moving_ = true;
}

MoveState SimMotorController::poll() {
  if (!moving_) return MoveState::kDone;
  if (session_.clock().now_mono_ns() < end_ns_) return MoveState::kRunning;
  moving_ = false;
  session_.motion().apply({move_.delta.left_rad, move_.delta.right_rad});
  return MoveState::kDone;
}

}  // namespace roverkit::devices
