#pragma once
/// @file One Gauss-Newton step of point-to-plane registration (methods.md 2.3 item 5): minimise
/// sum w_i (n_i^T (p_i' - c_i))^2 over the perturbation xi = (dt, omega) about a centre,
/// p' = centre + exp(omega)(p - centre) + dt, with the weak directions of the normal matrix
/// left alone (Zhang, Kaess & Singh 2016; methods.md 2.4 "Handling").

#include <Eigen/Geometry>
#include <vector>

#include "roverkit/core/pose.hpp"
#include "roverkit/registration/covariance.hpp"

namespace roverkit::registration {

struct PlaneStep {
  /// The increment, to be applied on the left of the current estimate [m].
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Vector6d xi = Vector6d::Zero();  ///< (dt [m], omega [rad]) about the centre.
  int weak_directions = 0;         ///< Eigen-directions zeroed as unobservable.
  bool ok = false;                 ///< False for fewer than 6 pairs or a zero normal matrix.
};

/// The step for pairs with weights `w` (w_i = rho_i / sigma_i^2; same size as pairs). A
/// direction of the normal matrix, normalised by `length_m` for the rotations, whose
/// eigenvalue is under `weak_ratio` times the largest is not moved along.
PlaneStep point_to_plane_step(const std::vector<PairTerm>& pairs, const std::vector<double>& w,
                              const Eigen::Vector3d& centre, double length_m, double weak_ratio);

/// Tr(centre + dt) * Rot(exp(omega)) * Tr(-centre): the rigid motion of a perturbation xi.
Eigen::Isometry3d perturbation_about(const Vector6d& xi, const Eigen::Vector3d& centre);

}  // namespace roverkit::registration
