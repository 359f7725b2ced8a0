// Censi-style covariance and degeneracy test of a point-to-surface registration (methods.md 2.4).
#include "roverkit/registration/covariance.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "roverkit/core/error.hpp"

namespace roverkit::registration {
namespace {

// 6 parameters + 1 degree of freedom for the residual variance.
constexpr std::size_t kMinPairs = 7;

// An axis of xyzrpy is named as weak when at least this fraction of its squared length lies in
// the weak subspace (normalised units): for one weak direction, a component carrying >= 20 % of
// its squared norm.
constexpr double kNamedFraction = 0.2;

// Central-difference steps for G: translation [m] (exactly linear, any step works) and rotation
// [rad] (truncation ~ h^2 / 6 = 2e-11 relative, round-off ~ eps |t| / h).
constexpr double kStepT = 1e-5;
constexpr double kStepR = 1e-5;

Eigen::Matrix3d rotation_exp(const Eigen::Vector3d& omega) {
  const double angle = omega.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
}

// xyzrpy of T(xi) = Tr(c_bar + dt) Rot(exp omega) Tr(-c_bar) T_fixed_moving (methods.md 2.4).
Vector6d perturbed_xyzrpy(const Vector6d& xi, const Eigen::Vector3d& c_bar,
                          const Eigen::Isometry3d& T_fixed_moving) {
  Eigen::Isometry3d T_delta = Eigen::Isometry3d::Identity();
  T_delta.linear() = rotation_exp(xi.tail<3>());
  T_delta.translation() = c_bar + xi.head<3>() - T_delta.linear() * c_bar;
  return xyzrpy_from_pose(T_delta * T_fixed_moving);
}

// G = d xyzrpy(T(xi)) / d xi at xi = 0, by central differences; angle differences wrapped so a
// yaw (or roll) at +-pi does not give a 2 pi / h column.
Matrix6d xyzrpy_jacobian(const Eigen::Vector3d& c_bar, const Eigen::Isometry3d& T_fixed_moving) {
  Matrix6d G;
  for (int k = 0; k < 6; ++k) {
    const double h = k < 3 ? kStepT : kStepR;
    Vector6d step = Vector6d::Zero();
    step[k] = h;
    const Vector6d plus = perturbed_xyzrpy(step, c_bar, T_fixed_moving);
    const Vector6d minus = perturbed_xyzrpy(-step, c_bar, T_fixed_moving);
    Vector6d diff = plus - minus;
    for (int a = 3; a < 6; ++a) diff[a] = wrap_to_pi(diff[a]);
    G.col(k) = diff / (2.0 * h);
  }
  return G;
}

Matrix6d symmetric(const Matrix6d& A) { return 0.5 * (A + A.transpose()); }

// "x y yaw": the axes among x y z roll pitch yaw that lie mostly in the weak subspace. u spans
// it over xyzrpy in normalised units (angles times L), one direction per column; axis k is named
// when |P e_k|^2 >= kNamedFraction, P the orthogonal projector onto span(u). Basis-independent:
// inside a 3-D weak subspace the eigen-solver's basis is arbitrary (and on a translated frame
// yaw about c_bar carries x, y too), but the subspace of a plane is exactly span(x, y, yaw).
std::string name_weak_directions(const Eigen::Matrix<double, 6, Eigen::Dynamic>& u) {
  static const std::array<const char*, 6> kNames = {"x", "y", "z", "roll", "pitch", "yaw"};
  std::string out;
  if (u.cols() == 0) return out;
  // P = u (u^T u)^-1 u^T; u has full column rank (G, D invertible, eigenvectors orthonormal).
  const Eigen::MatrixXd gram = u.transpose() * u;
  const Matrix6d P = u * gram.ldlt().solve(u.transpose());
  for (int k = 0; k < 6; ++k) {
    if (!(P(k, k) >= kNamedFraction)) continue;  // P_kk = |P e_k|^2
    if (!out.empty()) out += ' ';
    out += kNames[static_cast<std::size_t>(k)];
  }
  return out;
}

}  // namespace

void CovarianceOptions::check() const {
  // Each comparison is written so that NaN fails it.
  if (!(covariance_scale > 0.0) || !std::isfinite(covariance_scale))
    throw InputError("covariance_scale must be > 0 and finite");
  if (!(degeneracy_ratio > 0.0 && degeneracy_ratio < 1.0))
    throw InputError("degeneracy_ratio must be in (0, 1)");
  if (!(max_planar_sigma_m > 0.0)) throw InputError("max_planar_sigma_m must be > 0");
  if (!(max_planar_sigma_deg > 0.0)) throw InputError("max_planar_sigma_deg must be > 0");
  if (!(weak_direction_variance > 0.0) || !std::isfinite(weak_direction_variance))
    throw InputError("weak_direction_variance must be > 0 and finite");
}

TargetSpread target_spread(const std::vector<PairTerm>& pairs) {
  TargetSpread out;
  for (const PairTerm& pt : pairs) out.centre += pt.c;
  out.centre /= static_cast<double>(pairs.size());
  double sum_r2 = 0.0;
  for (const PairTerm& pt : pairs) sum_r2 += (pt.c - out.centre).squaredNorm();
  out.rms_m = std::sqrt(sum_r2 / static_cast<double>(pairs.size()));
  return out;
}

RegistrationCovariance registration_covariance(const std::vector<PairTerm>& pairs,
                                               const Eigen::Isometry3d& T_fixed_moving,
                                               const CovarianceOptions& options) {
  options.check();
  if (!T_fixed_moving.matrix().allFinite())
    throw InputError("registration covariance: non-finite T_fixed_moving");

  // 1. Validate the pairs; sigma2 all NaN (residual variance) or all finite.
  std::size_t active = 0, with_sigma = 0;
  for (const PairTerm& pt : pairs) {
    if (!pt.p.allFinite() || !pt.c.allFinite() || !pt.n.allFinite() || !std::isfinite(pt.rho))
      throw InputError("registration covariance: non-finite point, normal or rho in a pair");
    if (!(pt.n.norm() > 0.0)) throw InputError("registration covariance: zero normal in a pair");
    if (!(pt.rho >= 0.0)) throw InputError("registration covariance: rho must be >= 0");
    if (!std::isnan(pt.sigma2)) {
      if (!(pt.sigma2 > 0.0) || !std::isfinite(pt.sigma2))
        throw InputError("registration covariance: sigma2 must be > 0 and finite, or NaN");
      ++with_sigma;
    }
    if (pt.rho > 0.0) ++active;
  }
  if (active < kMinPairs)
    throw InputError("registration covariance: fewer than 7 pairs with rho > 0 (got " +
                     std::to_string(active) + ")");
  const bool known_sigma = with_sigma == pairs.size();
  if (!known_sigma && with_sigma != 0)
    throw InputError("registration covariance: sigma2 is NaN for some pairs and not for others");

  RegistrationCovariance out;

  // 2. c_bar: mean of the matched targets; L = their RMS distance from it [m].
  const TargetSpread spread = target_spread(pairs);
  const Eigen::Vector3d c_bar = spread.centre;
  const double L = spread.rms_m;
  // Coincident up to the round-off of the mean (relative to |c_bar|, so the test scales).
  if (!(L > 0.0) || !(L > 1e-12 * c_bar.norm()))
    throw InputError("registration covariance: all matched targets coincide");
  out.centroid = c_bar;
  out.r_rms_m = L;

  // 3. Residual variance with n - 6 degrees of freedom, rho-weighted: s^2 = sum rho e^2 /
  //    (sum rho (n - 6) / n), reported (the covariance below uses the empirical meat instead).
  //    The weighted mean square residual, deflated by the fraction of degrees of freedom the
  //    fit leaves; Sigma e^2 / (n - 6) exactly when every rho is 1.
  if (!known_sigma) {
    double sum_rho = 0.0, sum_rho_e2 = 0.0;
    for (const PairTerm& pt : pairs) {
      const double e = pt.n.normalized().dot(pt.p - pt.c);  // point-to-plane residual [m]
      sum_rho += pt.rho;
      sum_rho_e2 += pt.rho * e * e;
    }
    const double n = static_cast<double>(active);
    out.residual_variance_m2 = sum_rho_e2 / (sum_rho * (n - 6.0) / n);
  }

  // 4. H = sum w J^T J and M = sum w^2 sigma^2 J^T J, J_i = [n^T, ((p - c_bar) x n)^T],
  //    w_i = rho_i / sigma_i^2 (methods.md 2.4).
  //    The sandwich's bread B = sum max(rho + e rho', 0) / sigma^2 J^T J: a redescending kernel
  //    responds to the data less than its IRLS normal matrix H says (Huber's M-estimator
  //    covariance). Without sigma, the meat is the empirical sum rho^2 e^2 J^T J n / (n - 6).
  Matrix6d H = Matrix6d::Zero(), M = Matrix6d::Zero(), B = Matrix6d::Zero();
  double sum_w = 0.0;
  const double dof = static_cast<double>(active) / (static_cast<double>(active) - 6.0);
  for (const PairTerm& pt : pairs) {
    if (pt.rho == 0.0) continue;
    const Eigen::Vector3d n = pt.n.normalized();
    Vector6d J;
    J.head<3>() = n;
    J.tail<3>() = (pt.p - c_bar).cross(n);
    const double sigma2 = known_sigma ? pt.sigma2 : 1.0;  // unknown: the meat carries e^2
    const double w = pt.rho / sigma2;
    H.noalias() += w * J * J.transpose();
    B.noalias() += (std::max(pt.rho + pt.rho_slope, 0.0) / sigma2) * J * J.transpose();
    if (known_sigma) {
      M.noalias() += (w * w * sigma2) * J * J.transpose();
    } else {
      const double e = n.dot(pt.p - pt.c);
      M.noalias() += (dof * pt.rho * pt.rho * e * e) * J * J.transpose();
    }
    sum_w += w;
  }

  // 5. Degeneracy: eigen-decomposition of H~ = D H D / sum w, D = diag(1, 1, 1, 1/L, 1/L, 1/L).
  Vector6d d;
  d << 1.0, 1.0, 1.0, 1.0 / L, 1.0 / L, 1.0 / L;
  const Matrix6d D = d.asDiagonal();
  const Matrix6d H_norm = symmetric(D * H * D);  // over (dt, L omega)
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(H_norm / sum_w);
  if (eig.info() != Eigen::Success)
    throw ComputationError("registration covariance: eigen-decomposition of H failed");
  out.eigenvalues = eig.eigenvalues();
  out.eigenvectors = eig.eigenvectors();
  const double lambda_max = out.eigenvalues[5];  // > 0: J has a unit normal, so trace(H~) >= 1
  out.eigen_ratio = std::max(out.eigenvalues[0], 0.0) / lambda_max;
  const double weak_below = options.degeneracy_ratio * lambda_max;

  // 6. Sandwich in normalised units, with the pseudo-inverse of H over the strong eigenvectors
  //    and weak_direction_variance along the weak ones (so it stays positive definite).
  //    The bread is inverted on the strong subspace of H (the same directions; B differs from
  //    H only through the kernel's slope).
  Matrix6d weak_part = Matrix6d::Zero(), P_strong = Matrix6d::Zero();
  int weak_count = 0;
  for (int k = 0; k < 6; ++k) {
    const Vector6d v = out.eigenvectors.col(k);
    if (out.eigenvalues[k] < weak_below) {
      weak_part += options.weak_direction_variance * v * v.transpose();
      ++weak_count;
    } else {
      P_strong += v * v.transpose();
    }
  }
  const Matrix6d B_norm = symmetric(P_strong * (D * B * D) * P_strong);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig_b(B_norm);
  Matrix6d B_pinv = Matrix6d::Zero();
  const double b_max = eig_b.eigenvalues()[5];
  for (int k = 0; k < 6; ++k) {
    // The weak subspace shows as (near) zero eigenvalues of the projected bread.
    if (eig_b.eigenvalues()[k] > 1e-12 * b_max)
      B_pinv += eig_b.eigenvectors().col(k) * eig_b.eigenvectors().col(k).transpose() / eig_b.eigenvalues()[k];
  }
  const Matrix6d M_norm = D * M * D;
  Matrix6d sigma_norm = B_pinv * M_norm * B_pinv;
  sigma_norm += weak_part;
  out.xi = symmetric(options.covariance_scale * (D * sigma_norm * D));  // back to (dt, omega)

  // 7. Over xyzrpy of T_fixed_moving: G Sigma_xi G^T.
  const Matrix6d G = xyzrpy_jacobian(c_bar, T_fixed_moving);
  out.xyzrpy = symmetric(G * out.xi * G.transpose());

  // 8. Name the weak directions over xyzrpy in normalised units: u = D^-1 G D v.
  Eigen::Matrix<double, 6, Eigen::Dynamic> weak_u(6, weak_count);
  const Matrix6d D_inv = d.cwiseInverse().asDiagonal();
  for (int k = 0, j = 0; k < 6; ++k)
    if (out.eigenvalues[k] < weak_below) weak_u.col(j++) = D_inv * G * D * out.eigenvectors.col(k);
  out.weak_directions = name_weak_directions(weak_u);

  // 9. Flag: the eigen-ratio test, or the planar 1-sigma limits (NaN-safe comparisons).
  const double sigma_x = std::sqrt(out.xyzrpy(0, 0)), sigma_y = std::sqrt(out.xyzrpy(1, 1));
  const double sigma_yaw = std::sqrt(out.xyzrpy(5, 5));
  out.degenerate = !(out.eigen_ratio >= options.degeneracy_ratio) ||
                   !(sigma_x <= options.max_planar_sigma_m) ||
                   !(sigma_y <= options.max_planar_sigma_m) ||
                   !(sigma_yaw <= deg_to_rad(options.max_planar_sigma_deg));
  return out;
}

}  // namespace roverkit::registration
