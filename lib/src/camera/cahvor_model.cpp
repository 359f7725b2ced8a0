#include "roverkit/camera/cahvor_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "roverkit/camera/cahv_fit.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::camera {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string vec_text(const Eigen::Vector3d& v) {
  return "(" + io::format_double(v.x()) + ", " + io::format_double(v.y()) + ", " +
         io::format_double(v.z()) + ")";
}

// Smallest positive root s = t^2 of f'(t) = (1 + r0) + 3 r1 s + 5 r2 s^2, or +inf.
double first_turning_point(double r0, double r1, double r2) {
  const double c = 1.0 + r0;
  const double b = 3.0 * r1;
  const double a = 5.0 * r2;
  double best = std::numeric_limits<double>::infinity();
  const auto consider = [&best](double s) {
    if (s > 0.0 && std::isfinite(s)) best = std::min(best, s);
  };
  if (a == 0.0) {
    if (b != 0.0) consider(-c / b);
    return best;
  }
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return best;
  // Stable quadratic roots: q = -(b + sign(b) sqrt(disc)) / 2, roots q/a and c/q.
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  consider(q / a);
  if (q != 0.0) consider(c / q);
  return best;
}

}  // namespace

CahvorModel::CahvorModel(int width, int height, const Eigen::Vector3d& C, const Eigen::Vector3d& A,
                         const Eigen::Vector3d& H, const Eigen::Vector3d& V,
                         const Eigen::Vector3d& O, const Eigen::Vector3d& R)
    : cahv_(width, height, C, A, H, V), O_(O), R_(R) {
  if (!O_.allFinite()) throw InputError("cahvor model: O " + vec_text(O_) + " is not finite");
  if (!R_.allFinite()) throw InputError("cahvor model: R " + vec_text(R_) + " is not finite");
  const double o_norm = O_.norm();
  if (!(o_norm > 0.0)) throw InputError("cahvor model: O " + vec_text(O_) + " has zero length");
  if (!(std::abs(o_norm - 1.0) <= CahvModel::kUnitTolerance)) {
    throw InputError("cahvor model: O " + vec_text(O_) +
                     " must be a unit vector, |O| = " + io::format_double(o_norm));
  }
  if (!(1.0 + R_.x() > 0.0)) {
    throw InputError("cahvor model: R " + vec_text(R_) + " must have 1 + r0 > 0");
  }
  o_frame_ = O_ / o_norm;
  if (!(o_frame_.dot(cahv_.A()) > 0.0)) {
    throw InputError("cahvor model: O " + vec_text(O_) + " points away from A " +
                     vec_text(cahv_.A()));
  }
  o_camera_ = cahv_.T_frame_camera().linear().transpose() * o_frame_;
  t_max_ = std::min(kTMaxCap, std::sqrt(first_turning_point(R_.x(), R_.y(), R_.z())));
  const double s = t_max_ * t_max_;
  u_max_ = t_max_ * (1.0 + R_.x() + R_.y() * s + R_.z() * s * s);
}

std::unique_ptr<CameraModel> CahvorModel::clone() const {
  return std::make_unique<CahvorModel>(*this);
}

// ---------------------------------------------------------------------- distort / undistort

bool CahvorModel::distort(const Eigen::Vector3d& d, const Eigen::Vector3d& o,
                          Eigen::Vector3d& d_out, Eigen::Matrix3d* jacobian) const {
  if (!d.allFinite()) return false;
  const double zeta = d.dot(o);
  if (!(zeta > 0.0)) return false;
  const Eigen::Vector3d lambda = d - zeta * o;
  const double tau = lambda.squaredNorm() / (zeta * zeta);
  if (!(tau <= t_max_ * t_max_)) return false;
  const double r0 = R_.x(), r1 = R_.y(), r2 = R_.z();
  const double mu = r0 + r1 * tau + r2 * tau * tau;
  d_out = d + mu * lambda;
  if (jacobian != nullptr) {
    // methods.md §5.2: I + mu (I - O O') + lambda (r1 + 2 r2 tau)(2 lambda'/zeta^2 - 2 tau O'/zeta)
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    const Eigen::RowVector3d dtau =
        2.0 * lambda.transpose() / (zeta * zeta) - 2.0 * tau * o.transpose() / zeta;
    *jacobian = I + mu * (I - o * o.transpose()) + (r1 + 2.0 * r2 * tau) * lambda * dtau;
  }
  return true;
}

bool CahvorModel::undistort(const Eigen::Vector3d& w, const Eigen::Vector3d& o,
                            Eigen::Vector3d& d) const {
  // methods.md §5.2: w = omega O + lambda_w, u' = |lambda_w| / omega; t (1 + mu(t)) = u'.
  const double omega = w.dot(o);
  if (!(omega > 0.0)) return false;
  const Eigen::Vector3d lambda_w = w - omega * o;
  const double lw = lambda_w.norm();
  const double u = lw / omega;
  if (!std::isfinite(u) || u > u_max_) return false;
  if (lw == 0.0) {
    d = w.normalized();
    return true;
  }
  const double r0 = R_.x(), r1 = R_.y(), r2 = R_.z();
  const auto f = [&](double t) {
    const double s = t * t;
    return t * (1.0 + r0 + r1 * s + r2 * s * s) - u;
  };
  const auto df = [&](double t) {
    const double s = t * t;
    return 1.0 + r0 + 3.0 * r1 * s + 5.0 * r2 * s * s;
  };
  // Newton inside a shrinking bracket [lo, hi] of [0, t_max], where f is increasing.
  double lo = 0.0;
  double hi = t_max_;
  double t = std::min(u / (1.0 + r0), t_max_);
  for (int it = 0; it < 100; ++it) {
    const double ft = f(t);
    if (ft == 0.0) break;
    (ft < 0.0 ? lo : hi) = t;
    double next = t - ft / df(t);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const bool done = std::abs(next - t) <= 2.0 * kEps * t || hi - lo <= 2.0 * kEps * hi;
    t = next;
    if (done) break;
  }
  d = (o + (t / lw) * lambda_w).normalized();
  return d.allFinite();
}

// ---------------------------------------------------------------------------- projection

bool CahvorModel::project(const Eigen::Vector3d& p_camera, Eigen::Vector2d& pixel) const {
  Eigen::Vector3d p;
  return distort(p_camera, o_camera_, p, nullptr) && cahv_.project(p, pixel);
}

bool CahvorModel::project_point(const Eigen::Vector3d& P_frame, Eigen::Vector2d& pixel,
                                Eigen::Matrix<double, 2, 3>* jacobian) const {
  Eigen::Vector3d d;
  Eigen::Matrix3d Jd;
  if (!distort(P_frame - cahv_.C(), o_frame_, d, jacobian != nullptr ? &Jd : nullptr)) {
    return false;
  }
  Eigen::Matrix<double, 2, 3> Jc;
  if (!cahv_.project_offset(d, pixel, jacobian != nullptr ? &Jc : nullptr)) return false;
  if (jacobian != nullptr) *jacobian = Jc * Jd;
  return true;
}

Eigen::Matrix<double, 2, 3> CahvorModel::jacobian(const Eigen::Vector3d& P_frame) const {
  Eigen::Matrix<double, 2, 3> J;
  Eigen::Vector2d px;
  if (!project_point(P_frame, px, &J)) J.setZero();
  return J;
}

bool CahvorModel::unproject(const Eigen::Vector2d& pixel, Eigen::Vector3d& ray_camera) const {
  if (!pixel.allFinite()) return false;
  Eigen::Vector3d d;
  if (!undistort(cahv_.ray(pixel), o_camera_, d)) return false;
  ray_camera = d;
  return true;
}

namespace {
[[noreturn]] void outside_field(const Eigen::Vector2d& pixel, double t_max) {
  std::ostringstream msg;
  msg.imbue(std::locale::classic());
  msg << "cahvor model: pixel (" << io::format_double(pixel.x()) << ", "
      << io::format_double(pixel.y())
      << ") is outside the valid field (tan of the angle from O <= t_max = "
      << io::format_double(t_max) << ")";
  throw ComputationError(msg.str());
}
}  // namespace

Eigen::Vector3d CahvorModel::ray(const Eigen::Vector2d& pixel) const {
  Eigen::Vector3d r;
  if (!unproject(pixel, r)) outside_field(pixel, t_max_);
  return r;
}

bool CahvorModel::ray_in_frame(const Eigen::Vector2d& pixel, FrameRay& ray_out) const {
  if (!pixel.allFinite()) return false;
  Eigen::Vector3d d;
  if (!undistort(cahv_.ray_in_frame(pixel).direction, o_frame_, d)) return false;
  ray_out = {cahv_.C(), d};
  return true;
}

FrameRay CahvorModel::ray_in_frame(const Eigen::Vector2d& pixel) const {
  FrameRay r;
  if (!ray_in_frame(pixel, r)) outside_field(pixel, t_max_);
  return r;
}

// ------------------------------------------------------------------------- linearisation

CahvLinearization linearize_cahvor(const CahvorModel& model, const LinearizeOptions& options) {
  if (options.grid < 3) throw InputError("linearize_cahvor: grid must be >= 3");
  if (!(options.near_m > 0.0) || !(options.far_m > options.near_m) ||
      !std::isfinite(options.far_m)) {
    throw InputError("linearize_cahvor: need 0 < near_m < far_m (finite)");
  }
  const int w = model.width();
  const int h = model.height();
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  for (int j = 0; j < options.grid; ++j) {
    for (int i = 0; i < options.grid; ++i) {
      const Eigen::Vector2d px((w - 1.0) * i / (options.grid - 1.0),
                               (h - 1.0) * j / (options.grid - 1.0));
      FrameRay r;
      if (!model.ray_in_frame(px, r)) continue;
      for (const double depth : {options.near_m, options.far_m}) {
        points.push_back(r.origin + depth * r.direction);
        pixels.push_back(px);
      }
    }
  }
  if (points.size() < 12) {
    throw ComputationError("linearize_cahvor: fewer than 6 grid pixels back-project");
  }
  if (options.method == LinearizeMethod::fit) {
    CahvFitOptions fo;
    fo.max_iterations = options.max_iterations;
    if (options.keep_centre) fo.fixed_centre = model.C();
    const CahvFitResult fit = fit_cahv(points, pixels, w, h, fo);
    return CahvLinearization{fit.model,
                             fit.rms_px,
                             fit.max_px,
                             fit.samples,
                             fit.iterations,
                             fit.converged,
                             (fit.model.C() - model.C()).norm()};
  }
  const CahvModel m = model.cahv().normalized();
  const double k = 1.0 + model.R().x();
  const Eigen::Vector3d& a = m.A();
  const CahvModel scaled(w, h, m.C(), a, k * (m.H() - m.hc() * a) + m.hc() * a,
                         k * (m.V() - m.vc() * a) + m.vc() * a);
  CahvLinearization out{scaled, 0.0, 0.0, static_cast<int>(points.size()), 0, true, 0.0};
  cahv_residuals(scaled, points, pixels, {}, out.rms_px, out.max_px);
  return out;
}

// ---------------------------------------------------------------------- OpenCV equivalent

PinholeEquivalent pinhole_from_cahvor(const CahvorModel& model, double max_skew_error_px,
                                      double max_axis_angle_rad) {
  const Eigen::Vector3d a = model.A().normalized();
  const Eigen::Vector3d o = model.O().normalized();
  const double angle = std::atan2(a.cross(o).norm(), a.dot(o));
  if (!(angle <= max_axis_angle_rad)) {
    throw InputError("pinhole_from_cahvor: O is " + io::format_double(angle) +
                     " rad from A (more than " + io::format_double(max_axis_angle_rad) +
                     "): such a CAHVOR has no exact OpenCV equivalent; rectify from the CAHVOR");
  }
  const double k = 1.0 + model.R().x();
  PinholeEquivalent base = pinhole_from_cahv(model.cahv(), max_skew_error_px / k);
  const PinholeModel& p = base.pinhole;
  return PinholeEquivalent{PinholeModel(p.width(), p.height(), p.fx() * k, p.fy() * k, p.cx(),
                                        p.cy(), {model.R().y() / k, model.R().z() / k, 0.0, 0.0}),
                           base.T_frame_camera, base.skew_px * k, base.max_skew_error_px * k};
}

CahvorModel cahvor_from_pinhole(const PinholeModel& pinhole,
                                const Eigen::Isometry3d& T_frame_camera) {
  const auto& c = pinhole.coefficients();  // k1 k2 p1 p2 k3 k4 k5 k6
  for (std::size_t i = 2; i < c.size(); ++i) {
    if (c[i] != 0.0) {
      throw InputError(
          "cahvor_from_pinhole: only k1 and k2 have a CAHVOR equivalent; the pinhole has a "
          "non-zero p1, p2, k3, k4, k5 or k6");
    }
  }
  const CahvModel cahv =
      cahv_from_pinhole(PinholeModel(pinhole.width(), pinhole.height(), pinhole.fx(), pinhole.fy(),
                                     pinhole.cx(), pinhole.cy()),
                        T_frame_camera);
  return CahvorModel(cahv.width(), cahv.height(), cahv.C(), cahv.A(), cahv.H(), cahv.V(), cahv.A(),
                     Eigen::Vector3d(0.0, c[0], c[1]));
}

}  // namespace roverkit::camera
