#pragma once
/// @file The pinhole camera with OpenCV's lens distortion (the model of cv::projectPoints, so the
/// same K and coefficients can go to cv::stereoRectify and cv::initUndistortRectifyMap).
///
/// With (x, y) = (X/Z, Y/Z) the undistorted normalized coordinates and s = x^2 + y^2:
///   radial = (1 + k1 s + k2 s^2 + k3 s^3) / (1 + k4 s + k5 s^2 + k6 s^3)
///   x_d = x radial + 2 p1 x y + p2 (s + 2 x^2)
///   y_d = y radial + p1 (s + 2 y^2) + 2 p2 x y
///   u = fx x_d + cx,  v = fy y_d + cy
/// Coefficients come in OpenCV's order k1 k2 p1 p2 [k3 [k4 k5 k6]]: 0, 4, 5 or 8 numbers (8 is
/// OpenCV's rational model); missing ones are 0 (k4..k6 = 0 makes the denominator 1).
///
/// Valid field: r = sqrt(s) <= r_max(), the largest undistorted radius up to which the radial map
/// r -> r radial(r) is monotonic (and its denominator positive); beyond it two different rays
/// would land on the same pixel. The tangential terms are not part of this bound.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "roverkit/camera/camera_model.hpp"

namespace roverkit::camera {

class PinholeModel final : public CameraModel {
 public:
  /// r_max when the radial map stays monotonic: about 87 degrees off axis.
  static constexpr double kRMaxCap = 20.0;

  /// Throws InputError unless width, height > 0, fx, fy finite and > 0, cx, cy finite, and the
  /// distortion has 0, 4, 5 or 8 finite coefficients.
  PinholeModel(int width, int height, double fx, double fy, double cx, double cy,
               std::vector<double> distortion = {});
  /// Same from a 3x3 K = [fx 0 cx; 0 fy cy; 0 0 1]; any other skew or bottom row is an InputError.
  PinholeModel(int width, int height, const Eigen::Matrix3d& K,
               std::vector<double> distortion = {});

  std::string kind() const override { return "pinhole"; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  /// False when p_camera.z() <= 0, a value is not finite, or the normalized radius is > r_max().
  bool project(const Eigen::Vector3d& p_camera, Eigen::Vector2d& pixel) const override;
  /// The unit ray of a pixel (z > 0). Throws ComputationError when the pixel lies outside the
  /// distorted image of the valid field (unproject() is the non-throwing form): no clamping, so
  /// a ray is never silently wrong.
  Eigen::Vector3d ray(const Eigen::Vector2d& pixel) const override;
  std::unique_ptr<CameraModel> clone() const override;

  /// The ray through a pixel; false (ray untouched) outside the valid field.
  bool unproject(const Eigen::Vector2d& pixel, Eigen::Vector3d& ray) const;

  double fx() const { return fx_; }  ///< [px]
  double fy() const { return fy_; }  ///< [px]
  double cx() const { return cx_; }  ///< [px]
  double cy() const { return cy_; }  ///< [px]
  /// [fx 0 cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d K() const;
  /// The coefficients as given (0, 4, 5 or 8, OpenCV order), ready for cv::Mat(distortion()).
  const std::vector<double>& distortion() const { return distortion_; }
  /// All eight as k1 k2 p1 p2 k3 k4 k5 k6 (zeros where not given).
  const std::array<double, 8>& coefficients() const { return k_; }

  /// Largest undistorted normalized radius of the valid field (kRMaxCap when never
  /// non-monotonic).
  double r_max() const { return r_max_; }
  /// The distorted normalized radius of r_max() with the radial terms alone: r_max * radial(r_max).
  double distorted_r_max() const { return distorted_r_max_; }

  /// Undistorted -> distorted normalized coordinates; `jacobian` (optional) gets d(x_d)/d(x).
  Eigen::Vector2d distort(const Eigen::Vector2d& x, Eigen::Matrix2d* jacobian = nullptr) const;
  /// Distorted -> undistorted normalized coordinates: a bracketed 1-D solve of the radial part,
  /// then Newton on the full 2x2 Jacobian until the step is at rounding level. False (x
  /// untouched) when the solution is outside the valid field or Newton does not converge.
  bool undistort(const Eigen::Vector2d& x_d, Eigen::Vector2d& x) const;

 private:
  double radial(double s) const;        // radial factor at s = r^2
  double radial_slope(double s) const;  // sign of d(r radial(r))/dr at s, scaled by D(s)^2
  double denominator(double s) const;
  void compute_r_max();

  int width_ = 0;
  int height_ = 0;
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  std::vector<double> distortion_;
  std::array<double, 8> k_{};  // k1 k2 p1 p2 k3 k4 k5 k6
  double r_max_ = kRMaxCap;
  double distorted_r_max_ = kRMaxCap;
};

}  // namespace roverkit::camera
