#pragma once
/// @file The CAHV camera model (Yakimovsky & Cunningham 1978; methods.md §5.1), and its exact
/// conversions to and from an undistorted pinhole (methods.md §5.3).
///
/// A CAHV model is given in some frame F (for rig files and PDS labels: the rover frame): C is the
/// camera centre [m], A the unit optical axis, H and V the horizontal and vertical vectors [px]:
///
///   rho = (P - C).A > 0,   x = (P - C).H / rho,   y = (P - C).V / rho
///
/// Frames. The model works natively in F (project_point(), ray_in_frame()). It also implements the
/// CameraModel interface, whose points and rays live in the camera's own optical frame; for a CAHV
/// model that frame is derived from the model itself (T_frame_camera()):
///   origin C;  z = A / |A|;  x = H' orthogonalised against z and normalised;  y = z x x
/// (x right, y down, z forward as design.md's camera optical frame). So p_frame = T_frame_camera()
/// * p_camera, project(p_camera) == project_point(T_frame_camera() * p_camera), and
/// T_frame_camera().linear() * ray(px) == ray_in_frame(px).direction. A rig camera with a CAHV
/// model therefore has T_rover_camera = model.T_frame_camera(), and code written against
/// CameraModel + T_rover_camera (renderer, stereo) works unchanged.
///
/// Numbers are kept exactly as given (a rig or label round trip is bit-identical). project and ray
/// are invariant to scaling A, H and V together (the gauge), so they are exact whatever |A| is;
/// the intrinsics hc, vc, hs, vs, H', V' are methods.md §5.1's formulas on the stored A, as JPL's
/// cmod computes them, and are exact when |A| = 1 (normalized() rescales to that, same
/// projection). Published labels round A to 6 digits (| |A|^2 - 1 | up to 2e-5).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "roverkit/camera/camera_model.hpp"
#include "roverkit/camera/pinhole_model.hpp"

namespace roverkit::camera {

/// A ray in a model's frame: origin and unit direction.
struct FrameRay {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

/// The camera-centred optical frame of a CAHV-family model, as T_frame_camera: origin C,
/// z = unit(A), x = unit(H' - (H'.z) z) with H' = (H - (A.H) A) / |A x H|, y = z x x.
/// Throws InputError when A is zero or H is parallel to A.
Eigen::Isometry3d cahv_optical_frame(const Eigen::Vector3d& C, const Eigen::Vector3d& A,
                                     const Eigen::Vector3d& H);

class CahvModel final : public CameraModel {
 public:
  /// | |A| - 1 | allowed: labels publish A rounded to 6 digits; a larger error is a wrong file.
  static constexpr double kUnitTolerance = 1e-3;

  /// Throws InputError unless width, height > 0, every number is finite, |A| is 1 within
  /// kUnitTolerance, and H, V are neither parallel to A nor (after removing A) to each other.
  CahvModel(int width, int height, const Eigen::Vector3d& C, const Eigen::Vector3d& A,
            const Eigen::Vector3d& H, const Eigen::Vector3d& V);

  std::string kind() const override { return "cahv"; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  /// Pixel of a point in the model's optical frame (see the file comment); false when
  /// rho <= 0 or a value is not finite.
  bool project(const Eigen::Vector3d& p_camera, Eigen::Vector2d& pixel) const override;
  /// Unit ray (optical frame, z > 0) through any finite pixel; a CAHV model has no field limit.
  /// Throws ComputationError for a non-finite pixel.
  Eigen::Vector3d ray(const Eigen::Vector2d& pixel) const override;
  std::unique_ptr<CameraModel> clone() const override;

  /// Pixel of a point P in the model's frame F (methods.md §5.1); false when rho <= 0 or a value
  /// is not finite. `jacobian` (optional) gets d(x, y)/dP = [(H - xA)/rho; (V - yA)/rho].
  bool project_point(const Eigen::Vector3d& P_frame, Eigen::Vector2d& pixel,
                     Eigen::Matrix<double, 2, 3>* jacobian = nullptr) const;
  /// The same from the offset d = P - C (frame axes), which avoids adding and removing C.
  bool project_offset(const Eigen::Vector3d& d_frame, Eigen::Vector2d& pixel,
                      Eigen::Matrix<double, 2, 3>* jacobian = nullptr) const;
  /// d(x, y)/dP at P (frame F); zero when the point does not project.
  Eigen::Matrix<double, 2, 3> jacobian(const Eigen::Vector3d& P_frame) const;
  /// The ray through a pixel in frame F: origin C, direction unit((V - yA) x (H - xA)) with
  /// A.d > 0. Throws ComputationError for a non-finite pixel.
  FrameRay ray_in_frame(const Eigen::Vector2d& pixel) const;
  /// The optical frame in F (p_frame = T_frame_camera() * p_camera); see cahv_optical_frame.
  const Eigen::Isometry3d& T_frame_camera() const { return T_frame_camera_; }

  const Eigen::Vector3d& C() const { return C_; }  ///< centre [m]
  const Eigen::Vector3d& A() const { return A_; }  ///< unit axis
  const Eigen::Vector3d& H() const { return H_; }  ///< horizontal vector [px]
  const Eigen::Vector3d& V() const { return V_; }  ///< vertical vector [px]
  double hc() const { return hc_; }                ///< A.H, the principal point's x [px]
  double vc() const { return vc_; }                ///< A.V, the principal point's y [px]
  double hs() const { return hs_; }                ///< |A x H|, horizontal scale [px]
  double vs() const { return vs_; }                ///< |A x V|, vertical scale [px]
  const Eigen::Vector3d& H_prime() const { return H_prime_; }  ///< (H - hc A)/hs, image x axis
  const Eigen::Vector3d& V_prime() const { return V_prime_; }  ///< (V - vc A)/vs, image y axis
  /// H'.V' / (|H'| |V'|): the cosine of the angle between the image axes (0 without skew).
  double axes_cosine() const;

  /// The same camera with A, H and V divided by |A| (identical projection, |A| = 1 to rounding).
  CahvModel normalized() const;

 private:
  int width_ = 0;
  int height_ = 0;
  Eigen::Vector3d C_, A_, H_, V_;
  double hc_ = 0, vc_ = 0, hs_ = 0, vs_ = 0;
  Eigen::Vector3d H_prime_, V_prime_;
  Eigen::Isometry3d T_frame_camera_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d A_cam_, H_cam_, V_cam_;  // A, H, V in the optical frame
};

/// An undistorted pinhole and the pose of its optical frame in the CAHV model's frame.
struct PinholeEquivalent {
  PinholeModel pinhole;              ///< K (and for CAHVOR, k1 k2) in the optical frame
  Eigen::Isometry3d T_frame_camera;  ///< its optical frame in the model's frame
  /// V.x in the optical frame (x along H'): the K(1,0) term a model whose V' is not
  /// perpendicular to H' has, and the pinhole drops [px]; 0 for CAHVs made from a pinhole.
  double skew_px = 0.0;
  double max_skew_error_px = 0.0;  ///< largest pixel shift on the image from dropping it
};

/// CAHV of a pinhole without distortion at T_frame_camera (methods.md §5.3, s = 0): with r1, r2, r3
/// the rows of the rotation of T_camera_frame, A = r3, H = fx r1 + cx r3, V = fy r2 + cy r3,
/// C = the translation of T_frame_camera. Throws InputError when the pinhole has any non-zero
/// distortion coefficient (see cahvor_from_pinhole for k1, k2).
CahvModel cahv_from_pinhole(const PinholeModel& pinhole, const Eigen::Isometry3d& T_frame_camera);

/// The pinhole of a CAHV model (methods.md §5.3): fx = hs, fy = vs, cx = hc, cy = vc of the
/// normalised model, in T_frame_camera(). A model whose image axes are not perpendicular has a
/// skew the pinhole cannot hold: throws InputError when dropping it would move a pixel on the
/// image by more than max_skew_error_px (the result reports the skew and that shift).
PinholeEquivalent pinhole_from_cahv(const CahvModel& cahv, double max_skew_error_px = 1e-3);

}  // namespace roverkit::camera
