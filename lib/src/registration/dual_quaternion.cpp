// Walker, Shao & Volz (1991) and weighted Horn/Kabsch (methods.md 2.2).
#include "roverkit/registration/dual_quaternion.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

#include "roverkit/core/error.hpp"

namespace roverkit::registration {
namespace {

using Matrix4d = Eigen::Matrix4d;
using Vector4d = Eigen::Vector4d;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d K;
  K << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return K;
}

// Q(a) = [a_w I + K(a_v), a_v; -a_v^T, a_w]; a = (a_v, a_w), scalar last. Q(a) b = a o b.
Matrix4d Q(const Vector4d& a) {
  Matrix4d m;
  m.topLeftCorner<3, 3>() = a.w() * Eigen::Matrix3d::Identity() + skew(a.head<3>());
  m.topRightCorner<3, 1>() = a.head<3>();
  m.bottomLeftCorner<1, 3>() = -a.head<3>().transpose();
  m(3, 3) = a.w();
  return m;
}

// W(a) = [a_w I - K(a_v), a_v; -a_v^T, a_w]. W(a) b = b o a.
Matrix4d W(const Vector4d& a) {
  Matrix4d m;
  m.topLeftCorner<3, 3>() = a.w() * Eigen::Matrix3d::Identity() - skew(a.head<3>());
  m.topRightCorner<3, 1>() = a.head<3>();
  m.bottomLeftCorner<1, 3>() = -a.head<3>().transpose();
  m(3, 3) = a.w();
  return m;
}

// Shared checks; returns the weight vector (unit weights when w is empty).
Eigen::VectorXd checked_weights(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                                const Eigen::VectorXd& w) {
  if (x.cols() != y.cols())
    throw InputError("rigid solution: x and y have different point counts");
  if (w.size() != 0 && w.size() != x.cols())
    throw InputError("rigid solution: weight count differs from the pair count");
  return w.size() == 0 ? Eigen::VectorXd::Ones(x.cols()) : w;
}

}  // namespace

RigidSolution walker_dual_quaternion(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                                     const Eigen::VectorXd& w_in, double min_relative_gap) {
  const Eigen::VectorXd w = checked_weights(x, y, w_in);
  RigidSolution out;
  const Eigen::Index n = x.cols();
  const double wsum = w.sum();
  if (n < 3 || !(wsum > 0.0) || !std::isfinite(wsum)) return out;

  // C1 = -2 sum w Q(q_i)^T W(p_i), C3 = 2 sum w (W(p_i) - Q(q_i)), p = (x/2, 0), q = (y/2, 0).
  Matrix4d C1 = Matrix4d::Zero();
  Matrix4d C3 = Matrix4d::Zero();
  double sq_sum = 0.0;  // sum w (|x|^2 + |y|^2)
  Eigen::Vector3d xbar = Eigen::Vector3d::Zero(), ybar = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    Vector4d p, q;
    p << 0.5 * x.col(i), 0.0;
    q << 0.5 * y.col(i), 0.0;
    const Matrix4d Wp = W(p);
    const Matrix4d Qq = Q(q);
    C1.noalias() -= 2.0 * w(i) * Qq.transpose() * Wp;
    C3 += 2.0 * w(i) * (Wp - Qq);
    sq_sum += w(i) * (x.col(i).squaredNorm() + y.col(i).squaredNorm());
    xbar += w(i) * x.col(i);
    ybar += w(i) * y.col(i);
  }
  xbar /= wsum;
  ybar /= wsum;

  const Matrix4d A = 0.5 * (C3.transpose() * C3 / (2.0 * wsum) - C1 - C1.transpose());
  const Eigen::SelfAdjointEigenSolver<Matrix4d> eig(A);
  if (eig.info() != Eigen::Success) return out;
  const double lambda_max = eig.eigenvalues()(3);
  Vector4d r = eig.eigenvectors().col(3);
  r.normalize();
  if (r.w() < 0.0) r = -r;  // r and -r are the same pose
  const Vector4d s = -C3 * r / (2.0 * wsum);
  const Vector4d t4 = 2.0 * W(r).transpose() * s;

  // R = (r_w^2 - r_v^T r_v) I + 2 r_v r_v^T + 2 r_w K(r_v).
  const Eigen::Vector3d rv = r.head<3>();
  const Eigen::Matrix3d R = (r.w() * r.w() - rv.squaredNorm()) * Eigen::Matrix3d::Identity() +
                            2.0 * rv * rv.transpose() + 2.0 * r.w() * skew(rv);
  out.T.linear() = R;
  out.T.translation() = t4.head<3>();
  out.residual = sq_sum - 4.0 * lambda_max;
  out.eigen_gap = lambda_max - eig.eigenvalues()(2);

  // Degeneracy: the gap against the centred scatter, and against the rounding level of A.
  double centred = 0.0;
  for (Eigen::Index i = 0; i < n; ++i)
    centred += w(i) * ((x.col(i) - xbar).squaredNorm() + (y.col(i) - ybar).squaredNorm());
  const double rounding = 64.0 * std::numeric_limits<double>::epsilon() * sq_sum;
  const double threshold = std::max(min_relative_gap * 0.25 * centred, rounding);
  out.ok = std::isfinite(out.eigen_gap) && out.eigen_gap > threshold && out.T.matrix().allFinite();
  return out;
}

RigidSolution horn_kabsch(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                          const Eigen::VectorXd& w_in) {
  const Eigen::VectorXd w = checked_weights(x, y, w_in);
  RigidSolution out;
  out.eigen_gap = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Index n = x.cols();
  const double wsum = w.sum();
  if (n < 3 || !(wsum > 0.0) || !std::isfinite(wsum)) return out;
  const Eigen::Vector3d xbar = (x * w) / wsum;
  const Eigen::Vector3d ybar = (y * w) / wsum;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i)
    H.noalias() += w(i) * (x.col(i) - xbar) * (y.col(i) - ybar).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  Eigen::Vector3d d(1.0, 1.0, (V * U.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
  const Eigen::Matrix3d R = V * d.asDiagonal() * U.transpose();
  out.T.linear() = R;
  out.T.translation() = ybar - R * xbar;
  double e = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) e += w(i) * (out.T * x.col(i) - y.col(i)).squaredNorm();
  out.residual = e;
  const Eigen::Vector3d sv = svd.singularValues();
  out.ok = out.T.matrix().allFinite() && sv(0) > 0.0 &&
           sv(1) > 1e-12 * sv(0);
  return out;
}

}  // namespace roverkit::registration
