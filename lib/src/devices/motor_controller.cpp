#include "roverkit/devices/motor_controller.hpp"

#include <algorithm>
#include <cmath>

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

}  // namespace roverkit::devices
