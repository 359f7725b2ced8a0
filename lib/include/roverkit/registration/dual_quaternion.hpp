#pragma once
/// @file Closed-form weighted rigid motion from point pairs: Walker, Shao & Volz (1991), the
/// dual-number-quaternion solution (methods.md 2.2), and weighted Horn/Kabsch (SVD) as the
/// reference it is tested against.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roverkit::registration {

/// A rigid motion estimated from weighted pairs (x_i, y_i, w_i).
struct RigidSolution {
  /// Maps x onto y: y_i ~ T * x_i [m].
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  /// E_min = sum w_i |R x_i + t - y_i|^2 at the solution [w m^2] (Walker: from the eigenvalue).
  double residual = 0.0;
  /// lambda_max - lambda_2 of Walker's 4x4 matrix A [w m^2]; small means degenerate
  /// (collinear points, too few pairs). NaN for horn_kabsch.
  double eigen_gap = 0.0;
  /// False for fewer than 3 pairs, a non-positive or non-finite weight sum, or a tiny gap.
  bool ok = false;
};

/// Walker, Shao & Volz (1991) weighted solution, exactly as methods.md 2.2: C1, C2 = w I,
/// C3, A = (C3^T C3 / (2w) - C1 - C1^T) / 2, r = eigenvector of A's largest eigenvalue,
/// s = -C3 r / (2w), t = vec(2 W(r)^T s), E_min = sum w (|x|^2 + |y|^2) - 4 lambda_max.
/// @param x, y  paired points, one per column [m]; same column count
/// @param w     weights, one per pair (> 0); empty means unit weights
/// @param min_relative_gap  ok is false when eigen_gap <= min_relative_gap times the centred
///              scatter sum w (|x - x_bar|^2 + |y - y_bar|^2) / 4 (or the rounding level)
/// @note Points far from the origin lose digits (A holds uncentred sums); callers centre them.
RigidSolution walker_dual_quaternion(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                                     const Eigen::VectorXd& w = Eigen::VectorXd(),
                                     double min_relative_gap = 1e-9);

/// Weighted Horn/Kabsch: H = sum w (x - x_bar)(y - y_bar)^T = U S V^T,
/// R = V diag(1, 1, det(V U^T)) U^T, t = y_bar - R x_bar (methods.md 2.2, Test).
/// residual is computed directly; eigen_gap is NaN; ok is false for fewer than 3 pairs or
/// rank(H) < 2.
RigidSolution horn_kabsch(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                          const Eigen::VectorXd& w = Eigen::VectorXd());

}  // namespace roverkit::registration
