#include "roverkit/camera/cahv_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::camera {

namespace {

std::string vec_text(const Eigen::Vector3d& v) {
  return "(" + io::format_double(v.x()) + ", " + io::format_double(v.y()) + ", " +
         io::format_double(v.z()) + ")";
}

// Relative size below which a cross product counts as zero (parallel vectors).
constexpr double kParallel = 1e-9;

}  // namespace

Eigen::Isometry3d cahv_optical_frame(const Eigen::Vector3d& C, const Eigen::Vector3d& A,
                                     const Eigen::Vector3d& H) {
  const double a_norm = A.norm();
  if (!(a_norm > 0.0) || !std::isfinite(a_norm)) {
    throw InputError("cahv model: A " + vec_text(A) + " has zero length");
  }
  const Eigen::Vector3d z = A / a_norm;
  // H' - (H'.z) z is parallel to H - (H.z) z: both remove the component along the axis.
  const Eigen::Vector3d h_perp = H - H.dot(z) * z;
  const double h_norm = h_perp.norm();
  if (!(h_norm > kParallel * H.norm())) {
    throw InputError("cahv model: H " + vec_text(H) + " is parallel to A " + vec_text(A));
  }
  const Eigen::Vector3d x = h_perp / h_norm;
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = C;
  return T;
}

CahvModel::CahvModel(int width, int height, const Eigen::Vector3d& C, const Eigen::Vector3d& A,
                     const Eigen::Vector3d& H, const Eigen::Vector3d& V)
    : width_(width), height_(height), C_(C), A_(A), H_(H), V_(V) {
  if (width_ <= 0 || height_ <= 0) {
    throw InputError("cahv model: image size must be > 0, got " + std::to_string(width_) + "x" +
                     std::to_string(height_));
  }
  const char* names[] = {"C", "A", "H", "V"};
  const Eigen::Vector3d* vectors[] = {&C_, &A_, &H_, &V_};
  for (int i = 0; i < 4; ++i) {
    if (!vectors[i]->allFinite()) {
      throw InputError(std::string("cahv model: ") + names[i] + " " + vec_text(*vectors[i]) +
                       " is not finite");
    }
  }
  const double a_norm = A_.norm();
  if (!(a_norm > 0.0)) throw InputError("cahv model: A " + vec_text(A_) + " has zero length");
  if (!(std::abs(a_norm - 1.0) <= kUnitTolerance)) {
    throw InputError("cahv model: A " + vec_text(A_) +
                     " must be a unit vector, |A| = " + io::format_double(a_norm));
  }
  // methods.md §5.1, on the stored vectors (JPL's cmod_cahv_internal).
  hc_ = A_.dot(H_);
  vc_ = A_.dot(V_);
  hs_ = A_.cross(H_).norm();
  vs_ = A_.cross(V_).norm();
  if (!(hs_ > kParallel * H_.norm())) {
    throw InputError("cahv model: H " + vec_text(H_) + " is parallel to A " + vec_text(A_));
  }
  if (!(vs_ > kParallel * V_.norm())) {
    throw InputError("cahv model: V " + vec_text(V_) + " is parallel to A " + vec_text(A_));
  }
  H_prime_ = (H_ - hc_ * A_) / hs_;
  V_prime_ = (V_ - vc_ * A_) / vs_;
  if (!(H_prime_.cross(V_prime_).norm() > 1e-6)) {
    throw InputError("cahv model: the image axes H' and V' are parallel (H " + vec_text(H_) +
                     ", V " + vec_text(V_) + ")");
  }
  T_frame_camera_ = cahv_optical_frame(C_, A_, H_);
  const Eigen::Matrix3d Rt = T_frame_camera_.linear().transpose();
  A_cam_ = Rt * A_;
  H_cam_ = Rt * H_;
  V_cam_ = Rt * V_;
}

std::unique_ptr<CameraModel> CahvModel::clone() const { return std::make_unique<CahvModel>(*this); }

double CahvModel::axes_cosine() const {
  return H_prime_.dot(V_prime_) / (H_prime_.norm() * V_prime_.norm());
}

CahvModel CahvModel::normalized() const {
  const double n = A_.norm();
  return CahvModel(width_, height_, C_, A_ / n, H_ / n, V_ / n);
}

// ---------------------------------------------------------------------------- projection

namespace {

// x = d.H / rho, y = d.V / rho with rho = d.A, for any one frame's A, H, V.
bool project_cahv(const Eigen::Vector3d& d, const Eigen::Vector3d& A, const Eigen::Vector3d& H,
                  const Eigen::Vector3d& V, Eigen::Vector2d& pixel,
                  Eigen::Matrix<double, 2, 3>* jacobian) {
  if (!d.allFinite()) return false;
  const double rho = d.dot(A);
  if (!(rho > 0.0)) return false;
  const double x = d.dot(H) / rho;
  const double y = d.dot(V) / rho;
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  pixel = Eigen::Vector2d(x, y);
  if (jacobian != nullptr) {
    jacobian->row(0) = ((H - x * A) / rho).transpose();
    jacobian->row(1) = ((V - y * A) / rho).transpose();
  }
  return true;
}

Eigen::Vector3d ray_cahv(const Eigen::Vector2d& pixel, const Eigen::Vector3d& A,
                         const Eigen::Vector3d& H, const Eigen::Vector3d& V) {
  if (!pixel.allFinite()) {
    throw ComputationError("cahv model: pixel (" + io::format_double(pixel.x()) + ", " +
                           io::format_double(pixel.y()) + ") is not finite");
  }
  Eigen::Vector3d d = (V - pixel.y() * A).cross(H - pixel.x() * A);
  d.normalize();
  if (A.dot(d) < 0.0) d = -d;
  return d;
}

}  // namespace

bool CahvModel::project_offset(const Eigen::Vector3d& d_frame, Eigen::Vector2d& pixel,
                               Eigen::Matrix<double, 2, 3>* jacobian) const {
  return project_cahv(d_frame, A_, H_, V_, pixel, jacobian);
}

bool CahvModel::project_point(const Eigen::Vector3d& P_frame, Eigen::Vector2d& pixel,
                              Eigen::Matrix<double, 2, 3>* jacobian) const {
  return project_offset(P_frame - C_, pixel, jacobian);
}

Eigen::Matrix<double, 2, 3> CahvModel::jacobian(const Eigen::Vector3d& P_frame) const {
  Eigen::Matrix<double, 2, 3> J = Eigen::Matrix<double, 2, 3>::Zero();
  Eigen::Vector2d px;
  if (!project_point(P_frame, px, &J)) J.setZero();
  return J;
}

FrameRay CahvModel::ray_in_frame(const Eigen::Vector2d& pixel) const {
  return {C_, ray_cahv(pixel, A_, H_, V_)};
}

bool CahvModel::project(const Eigen::Vector3d& p_camera, Eigen::Vector2d& pixel) const {
  // The optical frame's A, H, V: the same mapping as project_point(T_frame_camera * p_camera).
  return project_cahv(p_camera, A_cam_, H_cam_, V_cam_, pixel, nullptr);
}

Eigen::Vector3d CahvModel::ray(const Eigen::Vector2d& pixel) const {
  return ray_cahv(pixel, A_cam_, H_cam_, V_cam_);
}

// --------------------------------------------------------------------------- conversions

CahvModel cahv_from_pinhole(const PinholeModel& pinhole, const Eigen::Isometry3d& T_frame_camera) {
  for (const double k : pinhole.coefficients()) {
    if (k != 0.0) {
      throw InputError(
          "cahv_from_pinhole: the pinhole has lens distortion, which CAHV cannot represent "
          "(use cahvor_from_pinhole for k1, k2 alone)");
    }
  }
  const Eigen::Matrix3d R = T_frame_camera.linear();  // columns: the rows of R_camera_frame
  const Eigen::Vector3d r1 = R.col(0);
  const Eigen::Vector3d r2 = R.col(1);
  const Eigen::Vector3d r3 = R.col(2);
  return CahvModel(pinhole.width(), pinhole.height(), T_frame_camera.translation(), r3,
                   pinhole.fx() * r1 + pinhole.cx() * r3, pinhole.fy() * r2 + pinhole.cy() * r3);
}

PinholeEquivalent pinhole_from_cahv(const CahvModel& cahv, double max_skew_error_px) {
  const CahvModel m = cahv.normalized();
  const Eigen::Isometry3d& T = m.T_frame_camera();
  const Eigen::Matrix3d Rt = T.linear().transpose();
  const Eigen::Vector3d Vc = Rt * m.V();  // (skew, fy, vc); H is (hs, 0, hc) in this frame
  const double fx = m.hs();
  const double cx = m.hc();
  const double fy = Vc.y();
  const double cy = m.vc();
  if (!(fy > 0.0)) {
    throw InputError(
        "pinhole_from_cahv: the model's image y axis points up (V'.(A x H') < 0), which a "
        "pinhole with fy > 0 cannot hold");
  }
  const double skew = Vc.x();
  // Dropping the K(1,0) term moves v by skew * X/Z = skew * (u - cx)/fx: worst at a side edge.
  const double du = std::max(std::abs(-0.5 - cx), std::abs(m.width() - 0.5 - cx));
  const double error = std::abs(skew) * du / fx;
  if (!(error <= max_skew_error_px)) {
    std::ostringstream msg;
    msg.imbue(std::locale::classic());
    msg << "pinhole_from_cahv: the image axes H' and V' are not perpendicular (skew "
        << io::format_double(skew) << " px, angle "
        << io::format_double(rad_to_deg(std::acos(m.axes_cosine())))
        << " deg): a pinhole would move pixels by up to " << io::format_double(error)
        << " px, more than the " << io::format_double(max_skew_error_px) << " px allowed";
    throw InputError(msg.str());
  }
  return PinholeEquivalent{PinholeModel(m.width(), m.height(), fx, fy, cx, cy), T, skew, error};
}

}  // namespace roverkit::camera
