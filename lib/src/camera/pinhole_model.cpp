#include "roverkit/camera/pinhole_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::camera {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Scan resolution for r_max: the radial map is checked every kRMaxCap / kScanSteps in r, then
// the first failing interval is bisected to rounding level.
constexpr int kScanSteps = 20000;

void require_positive(double v, const char* what) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw InputError(std::string("pinhole model: ") + what + " must be a finite number > 0, got " +
                     io::format_double(v));
  }
}

void require_finite(double v, const char* what) {
  if (!std::isfinite(v)) {
    throw InputError(std::string("pinhole model: ") + what + " must be finite, got " +
                     io::format_double(v));
  }
}

}  // namespace

PinholeModel::PinholeModel(int width, int height, double fx, double fy, double cx, double cy,
                           std::vector<double> distortion)
    : width_(width),
      height_(height),
      fx_(fx),
      fy_(fy),
      cx_(cx),
      cy_(cy),
      distortion_(std::move(distortion)) {
  if (width_ <= 0 || height_ <= 0) {
    throw InputError("pinhole model: image size must be > 0, got " + std::to_string(width_) + "x" +
                     std::to_string(height_));
  }
  require_positive(fx_, "fx");
  require_positive(fy_, "fy");
  require_finite(cx_, "cx");
  require_finite(cy_, "cy");
  const std::size_t n = distortion_.size();
  if (n != 0 && n != 4 && n != 5 && n != 8) {
    throw InputError(
        "pinhole model: distortion must have 0, 4, 5 or 8 coefficients "
        "(k1 k2 p1 p2 [k3 [k4 k5 k6]]), got " +
        std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    require_finite(distortion_[i], "distortion coefficient");
    k_[i] = distortion_[i];
  }
  compute_r_max();
}

namespace {
Eigen::Matrix3d checked_k(const Eigen::Matrix3d& K) {
  if (K(0, 1) != 0.0 || K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0) {
    throw InputError("pinhole model: K must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  }
  return K;
}
}  // namespace

PinholeModel::PinholeModel(int width, int height, const Eigen::Matrix3d& K,
                           std::vector<double> distortion)
    : PinholeModel(width, height, checked_k(K)(0, 0), K(1, 1), K(0, 2), K(1, 2),
                   std::move(distortion)) {}

std::unique_ptr<CameraModel> PinholeModel::clone() const {
  return std::make_unique<PinholeModel>(*this);
}

Eigen::Matrix3d PinholeModel::K() const {
  Eigen::Matrix3d K;
  K << fx_, 0.0, cx_, 0.0, fy_, cy_, 0.0, 0.0, 1.0;
  return K;
}

// ------------------------------------------------------------------------------- radial map

double PinholeModel::denominator(double s) const {
  return 1.0 + k_[5] * s + k_[6] * s * s + k_[7] * s * s * s;
}

double PinholeModel::radial(double s) const {
  const double num = 1.0 + k_[0] * s + k_[1] * s * s + k_[4] * s * s * s;
  return num / denominator(s);
}

// f(r) = r N(s) / D(s) with s = r^2, so f'(r) = [N D + 2 s (N' D - N D')] / D^2: the bracket has
// the sign of f'(r) wherever D > 0.
double PinholeModel::radial_slope(double s) const {
  const double num = 1.0 + k_[0] * s + k_[1] * s * s + k_[4] * s * s * s;
  const double dnum = k_[0] + 2.0 * k_[1] * s + 3.0 * k_[4] * s * s;
  const double den = denominator(s);
  const double dden = k_[5] + 2.0 * k_[6] * s + 3.0 * k_[7] * s * s;
  return num * den + 2.0 * s * (dnum * den - num * dden);
}

void PinholeModel::compute_r_max() {
  const auto monotonic_at = [this](double r) {
    const double s = r * r;
    return denominator(s) > 0.0 && radial(s) > 0.0 && radial_slope(s) > 0.0;
  };
  r_max_ = kRMaxCap;
  double good = 0.0;  // f' > 0 on [0, good] (at the scan's resolution)
  for (int i = 1; i <= kScanSteps; ++i) {
    const double r = kRMaxCap * i / kScanSteps;
    if (monotonic_at(r)) {
      good = r;
      continue;
    }
    double bad = r;
    for (int j = 0; j < 200 && bad - good > 2.0 * kEps * bad; ++j) {
      const double mid = 0.5 * (good + bad);
      (monotonic_at(mid) ? good : bad) = mid;
    }
    r_max_ = good;
    break;
  }
  distorted_r_max_ = r_max_ * radial(r_max_ * r_max_);
}

// ------------------------------------------------------------------------ distort / undistort

Eigen::Vector2d PinholeModel::distort(const Eigen::Vector2d& xn, Eigen::Matrix2d* jacobian) const {
  // cv::projectPoints' expressions, in its order of operations.
  const double x = xn.x();
  const double y = xn.y();
  const double r2 = x * x + y * y;
  const double r4 = r2 * r2;
  const double r6 = r4 * r2;
  const double a1 = 2.0 * x * y;
  const double a2 = r2 + 2.0 * x * x;
  const double a3 = r2 + 2.0 * y * y;
  const double num = 1.0 + k_[0] * r2 + k_[1] * r4 + k_[4] * r6;
  const double den = 1.0 + k_[5] * r2 + k_[6] * r4 + k_[7] * r6;
  const double inv_den = 1.0 / den;
  const double p1 = k_[2];
  const double p2 = k_[3];
  const Eigen::Vector2d xd(x * num * inv_den + p1 * a1 + p2 * a2,
                           y * num * inv_den + p1 * a3 + p2 * a1);
  if (jacobian != nullptr) {
    const double rad = num * inv_den;
    const double dnum = k_[0] + 2.0 * k_[1] * r2 + 3.0 * k_[4] * r4;
    const double dden = k_[5] + 2.0 * k_[6] * r2 + 3.0 * k_[7] * r4;
    const double drad = (dnum * den - num * dden) * inv_den * inv_den;  // d radial / d(r^2)
    Eigen::Matrix2d& J = *jacobian;
    J(0, 0) = rad + 2.0 * x * x * drad + 2.0 * p1 * y + 6.0 * p2 * x;
    J(0, 1) = 2.0 * x * y * drad + 2.0 * p1 * x + 2.0 * p2 * y;
    J(1, 0) = J(0, 1);
    J(1, 1) = rad + 2.0 * y * y * drad + 6.0 * p1 * y + 2.0 * p2 * x;
  }
  return xd;
}

bool PinholeModel::undistort(const Eigen::Vector2d& x_d, Eigen::Vector2d& x_out) const {
  if (!x_d.allFinite()) return false;
  const double rd = x_d.norm();

  // 1. The radial part alone: r radial(r) = rd on [0, r_max], where it is monotonic. Newton,
  //    kept inside a shrinking bracket (bisection when a step would leave it).
  double r = 0.0;
  if (rd >= distorted_r_max_) {
    r = r_max_;  // outside (or on the edge of) the field: Newton below decides
  } else if (rd > 0.0) {
    double lo = 0.0;
    double hi = r_max_;
    r = std::min(rd, r_max_);
    for (int it = 0; it < 200; ++it) {
      const double s = r * r;
      const double f = r * radial(s) - rd;
      if (f == 0.0) break;
      (f < 0.0 ? lo : hi) = r;
      const double den = denominator(s);
      const double slope = radial_slope(s) / (den * den);
      double next = r - f / slope;
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool done = std::abs(next - r) <= kEps * r || hi - lo <= 2.0 * kEps * hi;
      r = next;
      if (done) break;
    }
  }
  Eigen::Vector2d x = rd > 0.0 ? Eigen::Vector2d(x_d * (r / rd)) : Eigen::Vector2d::Zero();

  // 2. The full model (tangential terms too): Newton on the 2x2 Jacobian to rounding level.
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d F = distort(x, &J) - x_d;
    if (F.isZero(0.0)) break;
    const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return false;
    const Eigen::Vector2d step((J(1, 1) * F.x() - J(0, 1) * F.y()) / det,
                               (J(0, 0) * F.y() - J(1, 0) * F.x()) / det);
    x -= step;
    if (!x.allFinite()) return false;
    if (step.lpNorm<Eigen::Infinity>() <= 2.0 * kEps * x.lpNorm<Eigen::Infinity>()) break;
  }
  if (!(x.squaredNorm() <= r_max_ * r_max_)) return false;
  const double residual = (distort(x) - x_d).norm();
  if (!(residual <= 1e-12 * std::max(1.0, rd))) return false;
  x_out = x;
  return true;
}

// ---------------------------------------------------------------------------- project / ray

bool PinholeModel::project(const Eigen::Vector3d& p_camera, Eigen::Vector2d& pixel) const {
  if (!(p_camera.z() > 0.0) || !p_camera.allFinite()) return false;
  const Eigen::Vector2d xn(p_camera.x() / p_camera.z(), p_camera.y() / p_camera.z());
  if (!(xn.squaredNorm() <= r_max_ * r_max_)) return false;
  const Eigen::Vector2d xd = distort(xn);
  pixel = Eigen::Vector2d(fx_ * xd.x() + cx_, fy_ * xd.y() + cy_);
  return true;
}

bool PinholeModel::unproject(const Eigen::Vector2d& pixel, Eigen::Vector3d& ray_out) const {
  const Eigen::Vector2d xd((pixel.x() - cx_) / fx_, (pixel.y() - cy_) / fy_);
  Eigen::Vector2d xn;
  if (!undistort(xd, xn)) return false;
  ray_out = Eigen::Vector3d(xn.x(), xn.y(), 1.0).normalized();
  return true;
}

Eigen::Vector3d PinholeModel::ray(const Eigen::Vector2d& pixel) const {
  Eigen::Vector3d r;
  if (!unproject(pixel, r)) {
    std::ostringstream msg;
    msg.imbue(std::locale::classic());
    msg << "pinhole model: pixel (" << io::format_double(pixel.x()) << ", "
        << io::format_double(pixel.y())
        << ") is outside the valid field (undistorted normalized radius <= r_max = "
        << io::format_double(r_max_) << ")";
    throw ComputationError(msg.str());
  }
  return r;
}

}  // namespace roverkit::camera
