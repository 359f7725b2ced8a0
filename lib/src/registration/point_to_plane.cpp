// Gauss-Newton point-to-plane step (methods.md 2.3 item 5, 2.4 "Handling").
#include "roverkit/registration/point_to_plane.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace roverkit::registration {

Eigen::Isometry3d perturbation_about(const Vector6d& xi, const Eigen::Vector3d& centre) {
  const Eigen::Vector3d omega = xi.tail<3>();
  const double angle = omega.norm();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (angle > 0.0) R = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = centre + xi.head<3>() - R * centre;
  return T;
}

PlaneStep point_to_plane_step(const std::vector<PairTerm>& pairs, const std::vector<double>& w,
                              const Eigen::Vector3d& centre, double length_m, double weak_ratio) {
  PlaneStep step;
  if (pairs.size() < 6 || w.size() != pairs.size()) return step;
  // Normal equations in the scaled variables (dt, L omega): J_i = [n^T, ((p - c0) x n)^T / L].
  const double inv_l = length_m > 0.0 ? 1.0 / length_m : 1.0;
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (!(w[i] > 0.0)) continue;
    const PairTerm& q = pairs[i];
    Vector6d J;
    J.head<3>() = q.n;
    J.tail<3>() = (q.p - centre).cross(q.n) * inv_l;
    const double r = q.n.dot(q.p - q.c);
    H.selfadjointView<Eigen::Lower>().rankUpdate(J, w[i]);
    g += w[i] * r * J;
  }
  H = H.selfadjointView<Eigen::Lower>();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(H);
  const Vector6d lambda = eig.eigenvalues();
  const double lmax = lambda[5];
  if (!(lmax > 0.0) || !std::isfinite(lmax)) return step;
  // xi = -H^+ g, the pseudo-inverse over the well-observed directions only.
  Vector6d scaled = Vector6d::Zero();
  const Matrix6d V = eig.eigenvectors();
  for (int k = 0; k < 6; ++k) {
    if (lambda[k] < weak_ratio * lmax) {
      ++step.weak_directions;
      continue;
    }
    scaled -= V.col(k) * (V.col(k).dot(g) / lambda[k]);
  }
  step.xi.head<3>() = scaled.head<3>();
  step.xi.tail<3>() = scaled.tail<3>() * inv_l;
  step.T = perturbation_about(step.xi, centre);
  step.ok = step.xi.allFinite();
  return step;
}

}  // namespace roverkit::registration
