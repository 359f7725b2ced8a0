#include "roverkit/devices/motor_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace roverkit::devices {

// Trapezoid: accelerate at a to v, cruise, decelerate; a triangle when d < v^2 / a.
double trapezoid_duration_s(double distance_rad, double rate_rad_s, double accel_rad_s2) {
  const double d = std::abs(distance_rad);
  if (d == 0.0) return 0.0;
  const double v = rate_rad_s, a = accel_rad_s2;
  if (d >= v * v / a) return d / v + v / a;
  return 2.0 * std::sqrt(d / a);
}

double trapezoid_position(double distance_rad, double rate_rad_s, double accel_rad_s2, double t_s) {
  const double d = std::abs(distance_rad);
  const double sign = distance_rad < 0.0 ? -1.0 : 1.0;
  const double total = trapezoid_duration_s(d, rate_rad_s, accel_rad_s2);
  if (t_s <= 0.0 || d == 0.0) return 0.0;
  if (t_s >= total) return distance_rad;
  const double a = accel_rad_s2;
  const double v_peak = std::min(rate_rad_s, std::sqrt(d * a));
  const double t_ramp = v_peak / a;
  double s = 0.0;
  if (t_s < t_ramp) {
    s = 0.5 * a * t_s * t_s;
  } else if (t_s < total - t_ramp) {
    s = 0.5 * a * t_ramp * t_ramp + v_peak * (t_s - t_ramp);
  } else {
    const double r = total - t_s;
    s = d - 0.5 * a * r * r;
  }
  return sign * std::clamp(s, 0.0, d);
}

double DriveLimits::counts_per_rad() const {
  return counts_per_rev / (2.0 * 3.14159265358979323846);
}

double DriveLimits::rad_per_count() const { return 1.0 / counts_per_rad(); }

namespace {
// Three significant digits: messages, not data.
std::string g3(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
}  // namespace

std::string move_problem(const WheelMove& move, const DriveLimits& limits) {
  const auto format_double = [](double v) { return g3(v); };
  const double k = limits.counts_per_rad();
  for (const auto& [side, rad] :
       {std::pair{"left", move.delta.left_rad}, std::pair{"right", move.delta.right_rad}}) {
    if (!std::isfinite(rad)) return std::string("the ") + side + " wheel's increment is not finite";
    const double counts = std::abs(rad) * k;
    if (!(counts <= limits.max_counts)) {
      return std::string("the ") + side + " wheel's " + format_double(rad) + " rad is " +
             format_double(counts) + " encoder counts, beyond the drive's " +
             format_double(limits.max_counts) + " a move";
    }
  }
  const double peak = std::max(std::abs(move.delta.left_rad), std::abs(move.delta.right_rad)) * k;
  if (!(peak >= limits.min_counts)) {
    return "the wheels turn by " + format_double(peak) + " encoder counts, below the " +
           format_double(limits.min_counts) + " counts (" + format_double(limits.min_counts / k) +
           " rad) that the encoders resolve (" +
           std::to_string(std::llround(limits.counts_per_rev)) +
           " counts per wheel revolution; a shorter move cannot be told from a stall)";
  }
  const double rate = move.rate_rad_s * k;
  if (!(std::isfinite(rate) && rate > 0.0 && rate <= limits.max_rate_counts_s)) {
    return "the wheel rate " + format_double(move.rate_rad_s) + " rad/s (" + format_double(rate) +
           " counts/s) is not in (0, " + format_double(limits.max_rate_counts_s) + "] counts/s";
  }
  const double accel = move.accel_rad_s2 * k;
  if (!(std::isfinite(accel) && accel > 0.0 && accel <= limits.max_accel_counts_s2)) {
    return "the wheel acceleration " + format_double(move.accel_rad_s2) + " rad/s^2 (" +
           format_double(accel) + " counts/s^2) is not in (0, " +
           format_double(limits.max_accel_counts_s2) + "] counts/s^2";
  }
  return {};
}

StallDetector::StallDetector(const WheelMove& move, const DriveLimits& limits, double stall_s,
                             const WheelRad& start)
    : move_(move),
      peak_rad_(std::max(std::abs(move.delta.left_rad), std::abs(move.delta.right_rad))),
      counts_per_rad_(limits.counts_per_rad()),
      stall_s_(stall_s),
      last_(start) {}

double StallDetector::expected_counts(double from_s, double to_s) const {
  return counts_per_rad_ *
         (trapezoid_position(peak_rad_, move_.rate_rad_s, move_.accel_rad_s2, to_s) -
          trapezoid_position(peak_rad_, move_.rate_rad_s, move_.accel_rad_s2, from_s));
}

bool StallDetector::update(double t_s, const WheelRad& reading) {
  if (reading.left_rad != last_.left_rad || reading.right_rad != last_.right_rad) {
    last_ = reading;
    last_change_s_ = t_s;
    still_s_ = 0.0;
    return false;
  }
  still_s_ = t_s - last_change_s_;
  // Past the profile's end nothing more is expected: a move that never ends is the deadline's.
  return still_s_ > stall_s_ && expected_counts(last_change_s_, t_s) >= kStallCounts;
}

}  // namespace roverkit::devices
