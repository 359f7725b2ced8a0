#pragma once
/// @file Wheel odometry of a skid-steer rover in the average wheel rotation alpha (methods.md
/// §3.1-3.2): exact arcs from the encoder increments, never dividing by the alpha increment, so
/// point turns and reversing work. Dead reckoning is this propagation alone; the EKF (issue 6)
/// adds noise and registration.

#include <Eigen/Core>
#include <vector>

#include "roverkit/core/trajectory.hpp"
#include "roverkit/io/odometry_csv.hpp"

namespace roverkit::sim {
struct RoverConfig;
}

namespace roverkit::fusion {

/// What odometry believes about the rover (the nominal values of the rover YAML).
struct WheelGeometry {
  double wheel_radius_m = 0.0;   ///< R
  double track_width_m = 0.0;    ///< B_geom, between the wheel contact lines
  double track_factor = 1.0;     ///< chi >= 1: B_eff = chi B_geom (skid-steer ICR expansion)
  double effective_track_m() const { return track_factor * track_width_m; }
  static WheelGeometry from_rover(const sim::RoverConfig& rover);
};

/// Planar state [X, Y, phi] in the world frame (m, m, rad; phi wrapped to (-pi, pi]).
struct PlanarState {
  double x_m = 0.0;
  double y_m = 0.0;
  double phi_rad = 0.0;
};

/// Propagates `state` over wheel increments dtheta_l, dtheta_r (rad) along exact arcs, in equal
/// sub-steps of at most `max_substep_rad` of alpha or of half the wheel difference (methods.md
/// §3.2). When `Phi` is given it receives the Jacobian d(state')/d(state) of the whole increment.
PlanarState propagate_arc(const PlanarState& state, double dtheta_l_rad, double dtheta_r_rad,
                          const WheelGeometry& geometry, double max_substep_rad = 0.5,
                          Eigen::Matrix3d* Phi = nullptr);

/// Dead reckoning from the first odometry row (the world frame is the start pose): one pose per
/// row, stamped with its time_s; planar (z, roll, pitch 0).
Trajectory dead_reckoning(const std::vector<io::OdometryRow>& rows, const WheelGeometry& geometry);

/// The pose T_world_rover of a planar state.
Eigen::Isometry3d planar_to_pose(const PlanarState& state);

}  // namespace roverkit::fusion
