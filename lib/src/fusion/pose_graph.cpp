// Pose-graph Gauss-Newton over relative rigid motions (see the header).
#include "roverkit/fusion/pose_graph.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"

namespace roverkit::fusion {
namespace {

// T exp(delta), delta = (rho, phi): the translation moved by R rho, the rotation by Exp(phi).
Eigen::Isometry3d perturbed(const Eigen::Isometry3d& T, const Vector6d& delta) {
  Eigen::Isometry3d out = T;
  out.translation() += T.linear() * delta.head<3>();
  const double angle = delta.tail<3>().norm();
  if (angle > 0.0)
    out.linear() =
        T.linear() * Eigen::AngleAxisd(angle, delta.tail<3>() / angle).toRotationMatrix();
  return out;
}

// xyzrpy(T_i^-1 T_j) - xyzrpy(Z), the angles wrapped.
Vector6d edge_error(const Eigen::Isometry3d& Ti, const Eigen::Isometry3d& Tj, const Vector6d& z) {
  Vector6d e = xyzrpy_from_pose(Ti.inverse() * Tj) - z;
  for (int k = 3; k < 6; ++k) e[k] = wrap_to_pi(e[k]);
  return e;
}

}  // namespace

PoseGraphResult optimise_pose_graph(
    const std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>& start,
    const std::vector<PoseGraphEdge, Eigen::aligned_allocator<PoseGraphEdge>>& edges,
    const PoseGraphOptions& options) {
  const std::size_t n = start.size();
  struct Prepared {
    std::size_t i, j;
    Vector6d z;
    Matrix6d info;
  };
  std::vector<Prepared> prepared;
  prepared.reserve(edges.size());
  for (const PoseGraphEdge& e : edges) {
    if (e.from >= n || e.to >= n || e.from == e.to)
      throw InputError("pose graph: edge " + std::to_string(e.from) + " -> " +
                       std::to_string(e.to) + " does not join two of the " + std::to_string(n) +
                       " nodes");
    const Eigen::LLT<Matrix6d> llt(e.covariance);
    if (!e.covariance.allFinite() || llt.info() != Eigen::Success ||
        !((e.covariance - e.covariance.transpose()).cwiseAbs().maxCoeff() <=
          1e-12 * e.covariance.cwiseAbs().maxCoeff()))
      throw InputError("pose graph: the covariance of edge " + std::to_string(e.from) + " -> " +
                       std::to_string(e.to) + " is not symmetric positive definite");
    prepared.push_back(
        Prepared{e.from, e.to, xyzrpy_from_pose(e.T), llt.solve(Matrix6d::Identity())});
  }

  PoseGraphResult out;
  out.poses = start;
  const auto cost_of = [&]() {
    double c = 0.0;
    for (const Prepared& p : prepared) {
      const Vector6d e = edge_error(out.poses[p.i], out.poses[p.j], p.z);
      c += e.dot(p.info * e);
    }
    return c;
  };
  out.cost_start = out.cost = cost_of();
  if (n < 2) return out;
  const Eigen::Index dim = static_cast<Eigen::Index>(6 * (n - 1));  // node 0 held
  constexpr double kStep = 1e-7;  // central differences [m or rad]
  for (int it = 0; it < options.max_iterations; ++it) {
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(dim);
    for (const Prepared& p : prepared) {
      const Vector6d e = edge_error(out.poses[p.i], out.poses[p.j], p.z);
      Matrix6d Ji, Jj;  // d e / d delta of each end
      for (int k = 0; k < 6; ++k) {
        Vector6d d = Vector6d::Zero();
        d[k] = kStep;
        Vector6d dp = edge_error(perturbed(out.poses[p.i], d), out.poses[p.j], p.z);
        Vector6d dm = edge_error(perturbed(out.poses[p.i], -d), out.poses[p.j], p.z);
        Ji.col(k) = (dp - dm) / (2.0 * kStep);
        dp = edge_error(out.poses[p.i], perturbed(out.poses[p.j], d), p.z);
        dm = edge_error(out.poses[p.i], perturbed(out.poses[p.j], -d), p.z);
        Jj.col(k) = (dp - dm) / (2.0 * kStep);
      }
      const std::size_t ends[2] = {p.i, p.j};
      const Matrix6d* J[2] = {&Ji, &Jj};
      for (int a = 0; a < 2; ++a) {
        if (ends[a] == 0) continue;
        const Eigen::Index ra = static_cast<Eigen::Index>(6 * (ends[a] - 1));
        b.segment<6>(ra) += J[a]->transpose() * p.info * e;
        for (int c = 0; c < 2; ++c) {
          if (ends[c] == 0) continue;
          const Eigen::Index rc = static_cast<Eigen::Index>(6 * (ends[c] - 1));
          const Matrix6d block = J[a]->transpose() * p.info * *J[c];
          for (int r = 0; r < 6; ++r)
            for (int q = 0; q < 6; ++q) triplets.emplace_back(ra + r, rc + q, block(r, q));
        }
      }
    }
    Eigen::SparseMatrix<double> H(dim, dim);
    H.setFromTriplets(triplets.begin(), triplets.end());
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
    if (ldlt.info() != Eigen::Success)
      throw InputError("pose graph: the poses are not all tied to the first by the edges");
    const Eigen::VectorXd delta = ldlt.solve(-b);
    for (std::size_t k = 1; k < n; ++k)
      out.poses[k] =
          perturbed(out.poses[k], delta.segment<6>(static_cast<Eigen::Index>(6 * (k - 1))));
    ++out.iterations;
    if (delta.cwiseAbs().maxCoeff() < options.tolerance) break;
  }
  out.cost = cost_of();
  return out;
}

}  // namespace roverkit::fusion
