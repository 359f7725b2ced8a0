#pragma once
/// @file The CAHVOR camera model (Gennery; methods.md §5.2): CAHV plus radial distortion about the
/// optical axis O with coefficients R = (r0, r1, r2); its linearisation to CAHV and its exact
/// OpenCV equivalent when O = A (methods.md §5.3).
///
///   zeta = (P - C).O,  lambda = (P - C) - zeta O,  tau = lambda.lambda / zeta^2,
///   mu = r0 + r1 tau + r2 tau^2,  P' = P + mu lambda,  then CAHV on P'.
///
/// O is used as a unit vector (O / |O|; labels round it to 6 digits, as they do A); O() returns it
/// as given. Frames as CahvModel: the model lives in its frame F (project_point(), ray_in_frame());
/// the CameraModel interface works in the optical frame of the CAHV part, T_frame_camera().
///
/// Valid field: t = |lambda| / zeta (the tangent of the angle from O) in (0, t_max], where the
/// radial map t -> t (1 + mu(t)) is increasing (t_max = kTMaxCap when it always is); beyond it
/// two rays would share a pixel. Points with zeta <= 0 do not project.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "roverkit/camera/cahv_model.hpp"
#include "roverkit/camera/camera_model.hpp"
#include "roverkit/camera/pinhole_model.hpp"

namespace roverkit::camera {

class CahvorModel final : public CameraModel {
 public:
  /// t_max when the radial map is increasing everywhere (about 89.9 degrees off O).
  static constexpr double kTMaxCap = 1e3;

  /// Throws InputError for what CahvModel rejects, a non-finite O or R, | |O| - 1 | >
  /// CahvModel::kUnitTolerance, or 1 + r0 <= 0.
  CahvorModel(int width, int height, const Eigen::Vector3d& C, const Eigen::Vector3d& A,
              const Eigen::Vector3d& H, const Eigen::Vector3d& V, const Eigen::Vector3d& O,
              const Eigen::Vector3d& R);

  std::string kind() const override { return "cahvor"; }
  int width() const override { return cahv_.width(); }
  int height() const override { return cahv_.height(); }
  /// Pixel of a point in the optical frame of the CAHV part; false when zeta <= 0, the point is
  /// beyond t_max, rho' <= 0 or a value is not finite.
  bool project(const Eigen::Vector3d& p_camera, Eigen::Vector2d& pixel) const override;
  /// Unit ray (optical frame) of a pixel: the Newton back-projection of methods.md §5.2, to
  /// rounding level. Throws ComputationError outside the valid field (unproject() does not).
  Eigen::Vector3d ray(const Eigen::Vector2d& pixel) const override;
  std::unique_ptr<CameraModel> clone() const override;
  /// The ray of a pixel in the optical frame; false (ray untouched) outside the valid field.
  bool unproject(const Eigen::Vector2d& pixel, Eigen::Vector3d& ray_camera) const;

  /// Pixel of a point P in frame F; `jacobian` (optional) gets d(x, y)/dP (methods.md §5.2).
  bool project_point(const Eigen::Vector3d& P_frame, Eigen::Vector2d& pixel,
                     Eigen::Matrix<double, 2, 3>* jacobian = nullptr) const;
  /// d(x, y)/dP at P (frame F); zero when the point does not project.
  Eigen::Matrix<double, 2, 3> jacobian(const Eigen::Vector3d& P_frame) const;
  /// The ray of a pixel in frame F (origin C); false outside the valid field.
  bool ray_in_frame(const Eigen::Vector2d& pixel, FrameRay& ray) const;
  /// The same, throwing ComputationError outside the valid field.
  FrameRay ray_in_frame(const Eigen::Vector2d& pixel) const;
  /// The optical frame of the CAHV part in F.
  const Eigen::Isometry3d& T_frame_camera() const { return cahv_.T_frame_camera(); }

  /// The model's own C, A, H, V (no distortion): not its linearisation (see linearize_cahvor).
  const CahvModel& cahv() const { return cahv_; }
  const Eigen::Vector3d& C() const { return cahv_.C(); }
  const Eigen::Vector3d& A() const { return cahv_.A(); }
  const Eigen::Vector3d& H() const { return cahv_.H(); }
  const Eigen::Vector3d& V() const { return cahv_.V(); }
  const Eigen::Vector3d& O() const { return O_; }  ///< as given
  const Eigen::Vector3d& R() const { return R_; }  ///< (r0, r1, r2)
  double hc() const { return cahv_.hc(); }
  double vc() const { return cahv_.vc(); }
  double hs() const { return cahv_.hs(); }
  double vs() const { return cahv_.vs(); }
  /// Largest t = tan(angle from O) of the valid field.
  double t_max() const { return t_max_; }

 private:
  // The distortion of the offset d = P - C, with any one frame's unit O: d' = d + mu lambda.
  bool distort(const Eigen::Vector3d& d, const Eigen::Vector3d& o, Eigen::Vector3d& d_out,
               Eigen::Matrix3d* jacobian) const;
  // The inverse: a CAHV direction w -> the undistorted direction; false outside the field.
  bool undistort(const Eigen::Vector3d& w, const Eigen::Vector3d& o, Eigen::Vector3d& d) const;

  CahvModel cahv_;
  Eigen::Vector3d O_, R_;
  Eigen::Vector3d o_frame_, o_camera_;  // unit O in F and in the optical frame
  double t_max_ = kTMaxCap;
  double u_max_ = 0.0;  // t_max (1 + mu(t_max))
};

// ------------------------------------------------------------------------- linearisation

enum class LinearizeMethod {
  fit,          ///< fit a CAHV to a pixel grid back-projected to two depths (methods.md §5.4)
  scale_focal,  ///< the model's own C, A, H, V with hs and vs scaled by 1 + r0
};

struct LinearizeOptions {
  LinearizeMethod method = LinearizeMethod::fit;
  int grid = 20;        ///< grid x grid pixels, corner pixel centres included
  double near_m = 1.0;  ///< the two depths along each ray [m]
  double far_m = 10.0;
  int max_iterations = 20;  ///< LM iterations of the fit
  /// Fit only: hold C at the CAHVOR's C (LM over A, H, V). Off by default, as methods.md §5.3
  /// fits all of C, A, H, V; then C absorbs some distortion (centre_shift_m reports how much).
  bool keep_centre = false;
};

struct CahvLinearization {
  CahvModel cahv;         ///< in the CAHVOR model's frame, same image size
  double rms_px = 0.0;    ///< per-sample distance RMS between the CAHVOR pixels and the CAHV's
  double max_px = 0.0;    ///< on the grid (both depths)
  int samples = 0;        ///< grid points that back-projected (2 per pixel)
  int iterations = 0;     ///< LM iterations (fit only)
  bool converged = true;  ///< the LM converged (fit only)
  double centre_shift_m = 0.0;  ///< |C_cahv - C_cahvor| [m]
};

/// CAHVOR -> CAHV (methods.md §5.3), with the RMS over the grid for either method. Resampling
/// must still use the full CAHVOR. Throws InputError for bad options, ComputationError when
/// fewer than 6 grid pixels back-project.
CahvLinearization linearize_cahvor(const CahvorModel& model, const LinearizeOptions& options = {});

// ---------------------------------------------------------------------- OpenCV equivalent

/// The exact OpenCV model of a CAHVOR whose O equals A (to max_axis_angle_rad) and whose image
/// axes are perpendicular (methods.md §5.3): fx, fy = (hs, vs)(1 + r0), (cx, cy) = (hc, vc),
/// distortion {k1 = r1/(1 + r0), k2 = r2/(1 + r0), 0, 0}, in T_frame_camera(). Throws InputError
/// when O is farther from A (there is no exact equivalent: rectify from the CAHVOR) or the skew
/// would move a pixel by more than max_skew_error_px.
PinholeEquivalent pinhole_from_cahvor(const CahvorModel& model, double max_skew_error_px = 1e-3,
                                      double max_axis_angle_rad = 1e-9);

/// The exact CAHVOR of a pinhole whose only distortion is k1, k2 at T_frame_camera: the CAHV of
/// its K, O = A, R = (0, k1, k2). Throws InputError for any other non-zero coefficient.
CahvorModel cahvor_from_pinhole(const PinholeModel& pinhole,
                                const Eigen::Isometry3d& T_frame_camera);

}  // namespace roverkit::camera
