#include "roverkit/camera/stereo_triangulation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

#include "roverkit/core/error.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::camera {

void TriangulationOptions::check() const {
  if (!(pixel_sigma_px > 0.0) || !std::isfinite(pixel_sigma_px)) {
    throw InputError("pixel_sigma_px must be finite and > 0, got " +
                     io::format_double(pixel_sigma_px));
  }
  if (gauss_newton_steps < 0) throw InputError("gauss_newton_steps must be >= 0");
  if (!(reject_sigmas > 0.0)) {
    throw InputError("reject_sigmas must be > 0, got " + io::format_double(reject_sigmas));
  }
}

namespace {

struct Posed {
  const CameraModel& model;
  const Eigen::Isometry3d& T_frame_camera;
  Eigen::Isometry3d T_camera_frame;
};

// Pixel of a frame point and, optionally, d pixel / d P (central differences).
bool predict(const Posed& cam, const Eigen::Vector3d& P, Eigen::Vector2d& px,
             Eigen::Matrix<double, 2, 3>* J) {
  const Eigen::Vector3d p = cam.T_camera_frame * P;
  if (!cam.model.project(p, px)) return false;
  if (J == nullptr) return true;
  const double h = 1e-6 * std::max(p.norm(), 1e-3);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d e = cam.T_camera_frame.linear().col(i) * h;  // frame axis i in camera
    Eigen::Vector2d plus, minus;
    if (!cam.model.project(p + e, plus) || !cam.model.project(p - e, minus)) return false;
    J->col(i) = (plus - minus) / (2.0 * h);
  }
  return true;
}

}  // namespace

Triangulation triangulate(const CameraModel& left, const Eigen::Isometry3d& T_frame_left,
                          const Eigen::Vector2d& pixel_left, const CameraModel& right,
                          const Eigen::Isometry3d& T_frame_right,
                          const Eigen::Vector2d& pixel_right, const TriangulationOptions& options) {
  options.check();
  Triangulation out;
  const Posed cams[2] = {{left, T_frame_left, T_frame_left.inverse(Eigen::Isometry)},
                         {right, T_frame_right, T_frame_right.inverse(Eigen::Isometry)}};
  const Eigen::Vector2d observed[2] = {pixel_left, pixel_right};

  // The observed rays in the common frame.
  Eigen::Vector3d origin[2], dir[2];
  for (int c = 0; c < 2; ++c) {
    Eigen::Vector3d d;
    try {
      d = cams[c].model.ray(observed[c]);
    } catch (const ComputationError&) {
      return out;  // outside the model's valid field
    }
    origin[c] = cams[c].T_frame_camera.translation();
    dir[c] = (cams[c].T_frame_camera.linear() * d).normalized();
    if (!dir[c].allFinite()) return out;
  }
  const Eigen::Vector3d n = dir[0].cross(dir[1]);
  if (!(n.norm() > 1e-12)) return out;  // parallel rays
  const double miss = std::abs((origin[1] - origin[0]).dot(n)) / n.norm();

  // 1. Linear least squares: the point closest to both rays, sum (I - d d')(P - o) = 0.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int c = 0; c < 2; ++c) {
    const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity() - dir[c] * dir[c].transpose();
    M += Q;
    b += Q * origin[c];
  }
  Eigen::Vector3d P = M.fullPivLu().solve(b);
  for (int c = 0; c < 2; ++c) {
    if (!((P - origin[c]).dot(dir[c]) > 0.0)) return out;  // the rays meet behind a camera
  }

  // 2. Gauss–Newton on the reprojection error.
  Eigen::Matrix<double, 4, 3> J;
  Eigen::Vector4d r;
  const auto linearise = [&](const Eigen::Vector3d& X) {
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d px;
      Eigen::Matrix<double, 2, 3> Jc;
      if (!predict(cams[c], X, px, &Jc)) return false;
      J.block<2, 3>(2 * c, 0) = Jc;
      r.segment<2>(2 * c) = observed[c] - px;
    }
    return J.allFinite() && r.allFinite();
  };
  if (!linearise(P)) return out;
  for (int it = 0; it < options.gauss_newton_steps; ++it) {
    const Eigen::Vector3d step = (J.transpose() * J).ldlt().solve(J.transpose() * r);
    if (!step.allFinite()) return out;
    P += step;
    ++out.iterations;
    if (!linearise(P)) return out;
    if (step.norm() <= 1e-12 * (P - origin[0]).norm()) break;
  }

  // 3. Miss distance, residuals, covariance.
  const double var = options.pixel_sigma_px * options.pixel_sigma_px;
  const Eigen::Matrix3d info = J.transpose() * J / var;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(info);
  if (!lu.isInvertible()) return out;
  out.point = P;
  out.covariance = lu.inverse();
  out.miss_distance_m = miss;
  out.residual_left_px = r.segment<2>(0);
  out.residual_right_px = r.segment<2>(2);
  out.range_left_m = (P - origin[0]).norm();
  out.range_right_m = (P - origin[1]).norm();
  out.valid = true;
  out.consistent = r.cwiseAbs().maxCoeff() <= options.reject_sigmas * options.pixel_sigma_px;
  return out;
}

Triangulation triangulate(const RigCamera& left, const Eigen::Vector2d& pixel_left,
                          const RigCamera& right, const Eigen::Vector2d& pixel_right,
                          const TriangulationOptions& options) {
  if (!left.model || !right.model) throw InputError("triangulate: a rig camera has no model");
  return triangulate(*left.model, left.T_rover_camera, pixel_left, *right.model,
                     right.T_rover_camera, pixel_right, options);
}

}  // namespace roverkit::camera
