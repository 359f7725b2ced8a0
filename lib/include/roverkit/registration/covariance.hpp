#pragma once
/// @file Covariance and degeneracy of a point-to-surface registration (methods.md 2.4): the
/// Censi-style sandwich H^-1 (sum w^2 sigma^2 J^T J) H^-1 over the perturbation
/// xi = (dt, omega) about the matched-target centroid, its form over (x y z roll pitch yaw) of
/// T_fixed_moving, and the eigenvalue test that says which directions the surface leaves free.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

#include "roverkit/core/pose.hpp"

namespace roverkit::registration {

/// One matched pair at the final estimate, in the fixed frame.
struct PairTerm {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< Moving point mapped by T_fixed_moving [m].
  Eigen::Vector3d c = Eigen::Vector3d::Zero();  ///< Its closest point on the fixed surface [m].
  /// Surface normal at c, fixed frame. Either orientation (J and e_i both flip, the covariance
  /// does not); normalised here, so only a zero or non-finite normal is rejected.
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  /// Robust weight rho(e_i) (methods.md 2.3 item 2), without the 1/sigma^2 factor; 1 when none.
  /// Finite and >= 0; pairs with rho = 0 (rejected, trimmed) add nothing.
  double rho = 1.0;
  /// e_i * d rho / d e at the pair's residual (robust_weight_slope; 0 for fixed weights): the
  /// estimator's response to the data is sum (rho + e rho') / sigma^2 J^T J, not the IRLS
  /// normal matrix, for a redescending kernel (Huber's sandwich).
  double rho_slope = 0.0;
  /// sigma_e,i^2 = n^T (Sigma_p + Sigma_c) n [m^2], finite and > 0; NaN when the clouds carry no
  /// sigma (then the residual variance with n - 6 degrees of freedom is used for every pair).
  /// All pairs NaN or all finite: a mix is an InputError.
  double sigma2 = std::numeric_limits<double>::quiet_NaN();
};

/// The pairs' targets c: their mean and their RMS distance from it [m], the centre and length
/// that condition the point-to-plane step and the covariance (NaN for no pairs).
struct TargetSpread {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double rms_m = 0.0;
};
TargetSpread target_spread(const std::vector<PairTerm>& pairs);

struct CovarianceOptions {
  /// Multiplies the covariance (methods.md 2.4 "Optimism": calibrated so that the simulated
  /// per-pair planar NEES averages 3). 1 = Censi's estimate as is.
  double covariance_scale = 1.0;
  /// degenerate when lambda_1 / lambda_6 of the normalised Hessian is under this (methods.md
  /// 2.4's 1e-3; data/configs/register-hazcam.yaml tunes it for stereo maps).
  double degeneracy_ratio = 1e-3;
  double max_planar_sigma_m = 0.05;   ///< ... or when the x or y 1-sigma exceeds this [m].
  double max_planar_sigma_deg = 1.0;  ///< ... or when the yaw 1-sigma exceeds this [deg].
  /// Variance given to each weak direction, in the normalised units of H~ (dt [m], L*omega [m]),
  /// so [m^2] along dt and [rad^2] * L^2 along omega. Large enough to read as "unknown" (100 m
  /// 1-sigma), small enough that a covariance with 1e-10 m^2 on its observable directions still
  /// has a positive smallest eigenvalue in double precision (registration.csv's SPD check).
  double weak_direction_variance = 1e4;
  /// Throws InputError naming the key for a bad value.
  void check() const;
};

struct RegistrationCovariance {
  /// Over xi = (dt, omega) about `centroid`: p' = c_bar + exp(omega)(p - c_bar) + dt [m, rad].
  Matrix6d xi = Matrix6d::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< c_bar, the matched-target centroid [m].
  /// G xi G^T over (x, y, z, roll, pitch, yaw) of T_fixed_moving (R = Rz Ry Rx), G by central
  /// differences [m, rad]. This is what the transform YAML and registration.csv carry.
  Matrix6d xyzrpy = Matrix6d::Zero();
  /// Ascending eigenvalues of H~ = D H D / sum w, D = diag(1, 1, 1, 1/L, 1/L, 1/L), L = r_rms.
  Vector6d eigenvalues = Vector6d::Zero();
  /// Unit eigenvectors of H~, column k for eigenvalues[k] (order dt, L*omega).
  Matrix6d eigenvectors = Matrix6d::Identity();
  double eigen_ratio = 0.0;  ///< lambda_1 / lambda_6 (0 when H is singular).
  double r_rms_m = 0.0;      ///< L: RMS distance of the matched targets from the centroid [m].
  /// The eigen-ratio test or the planar sigma limits failed.
  bool degenerate = false;
  /// The weak directions in words, for logs and YAML ("x y yaw", "" when none): every
  /// eigenvector whose eigenvalue is under degeneracy_ratio * lambda_6, named by its dominant
  /// components among x y z roll pitch yaw.
  std::string weak_directions;
  /// Residual variance used when PairTerm::sigma2 was NaN [m^2]; NaN otherwise.
  double residual_variance_m2 = std::numeric_limits<double>::quiet_NaN();
};

/// Censi-style covariance and the degeneracy test of methods.md 2.4 from the final pairs.
/// J_i = [n_i^T, ((p_i - c_bar) x n_i)^T], w_i = rho_i / sigma_i^2, H = sum w J^T J (the
/// degeneracy test), B = sum max(rho + e rho', 0) / sigma^2 J^T J (the bread),
/// Sigma_xi = scale * B^-1 (sum w_i^2 sigma_i^2 J^T J) B^-1; without sigma the meat is the
/// empirical sum rho_i^2 e_i^2 J^T J n / (n - 6) (Huber-White) (a pseudo-inverse along directions
/// the eigen-ratio test calls weak, which then carry options.weak_direction_variance), so both
/// covariances are symmetric positive definite (away from pitch = +-90 deg, where rpy is singular).
/// With sigma2 NaN, sigma^2 = s^2 = sum rho_i e_i^2 / (sum rho_i * (n - 6) / n), e_i = n_i^T (p_i -
/// c_i), n = pairs with rho > 0 (Sigma e^2 / (n - 6) when all rho = 1); an exact fit gives s^2 = 0.
/// @param T_fixed_moving  the final estimate, the pose the pairs' p were mapped with (used for G)
/// @throws InputError for fewer than 7 pairs with rho > 0, non-finite input, a zero normal, mixed
///         NaN / finite sigma2, coincident targets (L = 0), or bad options.
RegistrationCovariance registration_covariance(const std::vector<PairTerm>& pairs,
                                               const Eigen::Isometry3d& T_fixed_moving,
                                               const CovarianceOptions& options = {});

}  // namespace roverkit::registration
