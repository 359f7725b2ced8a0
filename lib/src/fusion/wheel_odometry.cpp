#include "roverkit/fusion/wheel_odometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/sim/rover_config.hpp"

namespace roverkit::fusion {
namespace {
double sinc(double x) { return std::abs(x) < 1e-6 ? 1.0 - x * x / 6.0 : std::sin(x) / x; }
}  // namespace

WheelGeometry WheelGeometry::from_rover(const sim::RoverConfig& rover) {
  return WheelGeometry{rover.wheel_radius, rover.track_width, rover.effective_track_factor};
}

PlanarState propagate_arc(const PlanarState& state, double dtheta_l, double dtheta_r,
                          const WheelGeometry& g, double max_substep_rad, Eigen::Matrix3d* Phi) {
  ROVERKIT_ASSERT(g.wheel_radius_m > 0.0 && g.effective_track_m() > 0.0 && max_substep_rad > 0.0,
                  "wheel geometry and sub-step must be positive");
  const double d_alpha = 0.5 * (dtheta_l + dtheta_r);
  const double d_diff = dtheta_r - dtheta_l;
  const double extent = std::max(std::abs(d_alpha), 0.5 * std::abs(d_diff));
  const int n = std::max(1, static_cast<int>(std::ceil(extent / max_substep_rad)));
  const double a = d_alpha / n, dd = d_diff / n;
  const double ds = g.wheel_radius_m * a;                       // signed arc length (m)
  const double dphi = g.wheel_radius_m * dd / g.effective_track_m();  // heading change (rad)
  const double c = ds * sinc(0.5 * dphi);                         // chord length (m)
  PlanarState s = state;
  if (Phi) Phi->setIdentity();
  for (int k = 0; k < n; ++k) {
    const double heading = s.phi_rad + 0.5 * dphi;
    const double dx = c * std::cos(heading), dy = c * std::sin(heading);
    if (Phi) {
      Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
      F(0, 2) = -dy;
      F(1, 2) = dx;
      *Phi = F * *Phi;
    }
    s.x_m += dx;
    s.y_m += dy;
    s.phi_rad = wrap_to_pi(s.phi_rad + dphi);
  }
  return s;
}

Eigen::Isometry3d planar_to_pose(const PlanarState& s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(s.phi_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(s.x_m, s.y_m, 0.0);
  return T;
}

Trajectory dead_reckoning(const std::vector<io::OdometryRow>& rows, const WheelGeometry& g) {
  Trajectory t;
  if (rows.empty()) return t;
  PlanarState s;
  t.push_back(rows.front().time_s, planar_to_pose(s));
  for (std::size_t i = 1; i < rows.size(); ++i) {
    s = propagate_arc(s, rows[i].left_rad - rows[i - 1].left_rad,
                      rows[i].right_rad - rows[i - 1].right_rad, g);
    t.push_back(rows[i].time_s, planar_to_pose(s));
  }
  return t;
}

}  // namespace roverkit::fusion
