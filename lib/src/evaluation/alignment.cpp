#include "roverkit/evaluation/alignment.hpp"

#include <Eigen/SVD>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"

namespace roverkit::evaluation {

AlignmentMode parse_alignment_mode(const std::string& name) {
  if (name == "none") return AlignmentMode::kNone;
  if (name == "first") return AlignmentMode::kFirst;
  if (name == "first-yaw") return AlignmentMode::kFirstYaw;
  if (name == "se3") return AlignmentMode::kSE3;
  if (name == "sim3") return AlignmentMode::kSim3;
  throw UsageError("unknown alignment '" + name + "' (none, first, first-yaw, se3, sim3)");
}

std::string to_string(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kNone: return "none";
    case AlignmentMode::kFirst: return "first";
    case AlignmentMode::kFirstYaw: return "first-yaw";
    case AlignmentMode::kSE3: return "se3";
    case AlignmentMode::kSim3: return "sim3";
  }
  return "?";
}

Eigen::Isometry3d Alignment::apply(const Eigen::Isometry3d& T_est) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = T_ref_est.linear() * T_est.linear();
  T.translation() = scale * (T_ref_est.linear() * T_est.translation()) + T_ref_est.translation();
  return T;
}

Alignment umeyama(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& ref, bool with_scale) {
  ROVERKIT_ASSERT(est.cols() == ref.cols(), "umeyama: point counts differ");
  const Eigen::Index n = est.cols();
  if (n < 3) throw ComputationError("alignment needs at least 3 matched poses");
  const Eigen::Vector3d mu_est = est.rowwise().mean();
  const Eigen::Vector3d mu_ref = ref.rowwise().mean();
  const Eigen::Matrix3Xd e = est.colwise() - mu_est;
  const Eigen::Matrix3Xd r = ref.colwise() - mu_ref;
  // Umeyama eq. (38)-(42): Sigma = (1/n) r e^T = U D V^T, R = U S V^T.
  const Eigen::Matrix3d Sigma = r * e.transpose() / static_cast<double>(n);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(Sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  if (!(d(1) > 1e-12 * std::max(1.0, d(0)))) {
    throw ComputationError("alignment is degenerate: the matched positions are collinear");
  }
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  Alignment a;
  const Eigen::Matrix3d R = svd.matrixU() * S * svd.matrixV().transpose();
  if (with_scale) {
    const double var_est = e.squaredNorm() / static_cast<double>(n);
    a.scale = (d.asDiagonal() * S).trace() / var_est;
  }
  a.T_ref_est.linear() = R;
  a.T_ref_est.translation() = mu_ref - a.scale * R * mu_est;
  return a;
}

Alignment align_trajectories(const Trajectory& est, const Trajectory& ref, AlignmentMode mode) {
  ROVERKIT_ASSERT(est.size() == ref.size(), "align: sizes differ");
  Alignment a;
  switch (mode) {
    case AlignmentMode::kNone: break;
    case AlignmentMode::kFirst:
      if (est.empty()) throw ComputationError("no matched poses to align");
      a.T_ref_est = ref.poses.front() * est.poses.front().inverse();
      break;
    case AlignmentMode::kFirstYaw: {
      if (est.empty()) throw ComputationError("no matched poses to align");
      const double dyaw =
          planar_from_pose(ref.poses.front()).phi - planar_from_pose(est.poses.front()).phi;
      const Eigen::Matrix3d Rz =
          Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      a.T_ref_est.linear() = Rz;
      a.T_ref_est.translation() =
          ref.poses.front().translation() - Rz * est.poses.front().translation();
      break;
    }
    case AlignmentMode::kSE3:
    case AlignmentMode::kSim3: {
      Eigen::Matrix3Xd pe(3, static_cast<Eigen::Index>(est.size()));
      Eigen::Matrix3Xd pr(3, static_cast<Eigen::Index>(ref.size()));
      for (std::size_t i = 0; i < est.size(); ++i) {
        pe.col(static_cast<Eigen::Index>(i)) = est.poses[i].translation();
        pr.col(static_cast<Eigen::Index>(i)) = ref.poses[i].translation();
      }
      a = umeyama(pe, pr, mode == AlignmentMode::kSim3);
      break;
    }
  }
  return a;
}

}  // namespace roverkit::evaluation
