#include "roverkit/devices/sim_motor_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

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
  h.ok = opened_ && fault_.empty();
  h.detail = !opened_ ? "sim drive: not open" : fault_.empty() ? "sim drive: ok" : fault_;
  h.battery_v = 0.0;  // no battery model: pre-flight skips the check
  return h;
}

void SimMotorController::stop() noexcept {
  // A stop mid-move leaves the body where the profile had taken it: apply the part done so far.
  if (!moving_) return;
  const double f = std::min(profile_fraction(), edge_fraction_);
  moving_ = false;
  try {
    session_.motion().apply({move_.delta.left_rad * f, move_.delta.right_rad * f});
  } catch (...) {
  }
}

double SimMotorController::profile_fraction() const {
  const double t = static_cast<double>(session_.clock().now_mono_ns() - start_ns_) * 1e-9;
  const double peak = std::max(std::abs(move_.delta.left_rad), std::abs(move_.delta.right_rad));
  return peak > 0.0 ? trapezoid_position(peak, move_.rate_rad_s, move_.accel_rad_s2, t) / peak
                    : 1.0;
}

bool SimMotorController::on_map(const sim::RoverMotion& motion) const {
  const sim::RoverConfig& c = motion.config();
  const double reach_m = std::hypot(0.5 * c.wheelbase, 0.5 * c.track_width);
  const double half_m = 0.5 * session_.world().config().terrain.size_m;
  const sim::PlanarPose p = motion.planar_pose();
  return std::abs(p.x_m) + reach_m < half_m && std::abs(p.y_m) + reach_m < half_m;  // NaN: off
}

double SimMotorController::edge_fraction(const WheelMove& move) const {
  // On copies of the true motion (same slip state and noise stream), so that the real one runs
  // the whole command, exactly as it would without an edge, whenever the rover stays on the map.
  const auto stays_on_map = [&](double f) {
    sim::RoverMotion trial = session_.motion();
    trial.apply({move.delta.left_rad * f, move.delta.right_rad * f});
    return on_map(trial);
  };
  if (stays_on_map(1.0)) return 1.0;
  if (!on_map(session_.motion())) return 0.0;
  double lo = 0.0;  // on the map
  double hi = 1.0;  // off it
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (stays_on_map(mid) ? lo : hi) = mid;
  }
  return lo;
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
  if (!fault_.empty())
    throw ComputationError("sim drive: motion refused after a fault (" + fault_ + ")");
  if (moving_) throw InternalError("sim drive: start_move while a move runs");
  if (!(move.rate_rad_s > 0.0) || !(move.accel_rad_s2 > 0.0) ||
      !std::isfinite(move.delta.left_rad) || !std::isfinite(move.delta.right_rad)) {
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
  edge_fraction_ = edge_fraction(move);
  start_ns_ = session_.clock().now_mono_ns();
  end_ns_ = start_ns_ + static_cast<std::int64_t>(std::llround(duration_s_ * 1e9));
  moving_ = true;
}

MoveState SimMotorController::poll() {
  if (!moving_) return MoveState::kDone;
  if (edge_fraction_ < 1.0 && profile_fraction() >= edge_fraction_) {
    // The footprint touches the edge: the drive stops there, and the fault latches.
    moving_ = false;
    session_.motion().apply(
        {move_.delta.left_rad * edge_fraction_, move_.delta.right_rad * edge_fraction_});
    const sim::PlanarPose p = session_.motion().planar_pose();
    char text[200];
    std::snprintf(text, sizeof text,
                  "sim drive: the rover reached the edge of the world at (%.2f, %.2f) m in the map "
                  "(its %g m map ends at |x|, |y| = %g m) and stopped there",
                  p.x_m, p.y_m, session_.world().config().terrain.size_m,
                  0.5 * session_.world().config().terrain.size_m);
    fault_ = text;
    throw WorldEdgeError(fault_);
  }
  if (session_.clock().now_mono_ns() < end_ns_) return MoveState::kRunning;
  moving_ = false;
  session_.motion().apply({move_.delta.left_rad, move_.delta.right_rad});
  return MoveState::kDone;
}

}  // namespace roverkit::devices
