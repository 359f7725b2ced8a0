#pragma once
/// @file The stereo rig: two camera models and where they sit on the rover, and its YAML file
/// (design.md "Files"):
///
///   name: hazcam
///   left:
///     model: pinhole
///     width: 640
///     height: 480
///     K: [fx, 0, cx, 0, fy, cy, 0, 0, 1]       # row-major 3x3, no skew, bottom row 0 0 1
///     distortion: [k1, k2, p1, p2, k3]         # OpenCV order; 0, 4, 5 or 8 numbers
///     T_rover_camera: [16 numbers]             # row-major 4x4, camera optical frame -> rover
///   right: {...the same keys...}
///
/// or, for a CAHV or CAHVOR camera (methods.md §5.1–5.3), the model in the rover frame:
///
///   left:
///     model: cahvor                            # or cahv (without O and R)
///     width: 1024
///     height: 1024
///     C: [x, y, z]                             # centre [m]
///     A: [x, y, z]                             # unit axis
///     H: [x, y, z]                             # [px]
///     V: [x, y, z]                             # [px]
///     O: [x, y, z]                             # unit radial-distortion axis (cahvor)
///     R: [r0, r1, r2]                          # radial coefficients (cahvor)
///     T_rover_camera: [16 numbers]             # optional
///
/// A CAHV(OR) camera's optical frame is the model's own (CahvModel::T_frame_camera(): origin C,
/// z = A, x along H'), and that is the T_rover_camera the rig keeps; a T_rover_camera given in
/// the file must agree with it within 1 mm and 0.1 degree (methods.md §5.3 "Frames"), else
/// InputError. write_stereo_rig writes it (derived) after the model's numbers.
///
/// Every key is required (but a CAHV(OR) T_rover_camera) and unknown keys are errors.
/// T_rover_camera's rotation must be orthonormal within 1e-6 (determinant +1) and its last row 0 0
/// 0 1. A rotation already orthonormal to 1e-12 is kept exactly as written (so a rig written by
/// write_stereo_rig reads back bit for bit); a less exact one is replaced by the nearest rotation.
///
/// Plausibility bounds (RigLimits below; InputError at the line of the value): a calibration
/// outside them is a wrong file, not a scene in which nothing matches. With S = max(width,
/// height) of that camera:
/// - width and height: 1 .. 32767 px (OpenCV's fixed-point remap tables hold 16-bit pixel
///   coordinates);
/// - focal length (pinhole fx, fy; CAHV(OR) hs, vs): 0.05 S .. 1000 S (0.05 S puts the image
///   edge 84 degrees off axis; 1000 S is a 0.06 degree field);
/// - principal point (pinhole cx, cy; CAHV(OR) hc, vc): within one image size of the image centre
///   ((width - 1) / 2 +- width, (height - 1) / 2 +- height), i.e. at most half an image outside;
/// - distortion: pinhole radial k1..k6 in [-1000, 1000] (OpenCV's rational model fits reach tens),
///   tangential p1, p2 in [-1, 1]; CAHVOR r0, r1, r2 in [-1000, 1000] (and 1 + r0 > 0);
/// - baseline (the distance between the two optical centres): 1 mm .. 100 m, reported at the
///   right camera's T_rover_camera (or C) line.

#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "roverkit/camera/camera_model.hpp"

namespace roverkit::camera {

/// One camera of a rig: its model and its pose on the rover (p_rover = T_rover_camera * p_camera).
struct RigCamera {
  std::shared_ptr<const CameraModel> model;
  Eigen::Isometry3d T_rover_camera = Eigen::Isometry3d::Identity();
};

struct StereoRig {
  std::string name;
  RigCamera left;
  RigCamera right;

  /// Distance between the two optical centres, |t_left - t_right| [m].
  double baseline_m() const;
  /// The right camera's frame in the left camera's: T_left_rover * T_rover_right.
  Eigen::Isometry3d T_left_right() const;
};

/// The plausibility bounds of a rig file (see the file comment); read_stereo_rig enforces them.
struct RigLimits {
  static constexpr int kMaxImageSidePx = 32767;       ///< width, height [px]
  static constexpr double kMinFocalPerSide = 0.05;    ///< focal / max(width, height)
  static constexpr double kMaxFocalPerSide = 1000.0;  ///< focal / max(width, height)
  /// |principal point - image centre| / image size, per axis.
  static constexpr double kMaxPrincipalOffset = 1.0;
  static constexpr double kMaxRadial = 1000.0;    ///< |k1..k6| (pinhole), |r0..r2| (CAHVOR)
  static constexpr double kMaxTangential = 1.0;   ///< |p1|, |p2| (pinhole)
  static constexpr double kMinBaselineM = 1e-3;   ///< [m]
  static constexpr double kMaxBaselineM = 100.0;  ///< [m]
};

/// How far a given T_rover_camera may be from a CAHV(OR) model's own frame.
constexpr double kFrameToleranceM = 1e-3;   ///< [m]
constexpr double kFrameToleranceDeg = 0.1;  ///< [deg]

/// The optical frame a CAHV or CAHVOR model defines in its own frame (T_frame_camera()); throws
/// InternalError for a model without one (pinhole).
Eigen::Isometry3d model_frame(const CameraModel& model);
/// True when two poses are within kFrameToleranceM and kFrameToleranceDeg; the distances out.
bool frames_agree(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double& dt_m,
                  double& dr_rad);
/// A rig camera from a CAHV or CAHVOR model in the rover frame: T_rover_camera = model_frame().
RigCamera rig_camera_from_model(std::shared_ptr<const CameraModel> model);

/// Reads a rig file (`-` reads standard input). Throws InputError with the file and line, also
/// for a value outside RigLimits.
StereoRig read_stereo_rig(const std::string& path);
/// Parses rig YAML text; `name` is the file name used in messages.
StereoRig parse_stereo_rig(const std::string& yaml_text, const std::string& name);
/// Writes the rig atomically (or to standard output for `-`) as plain YAML, numbers in their
/// shortest round-trip form, so read_stereo_rig returns bit-identical numbers. Throws
/// OutputError when the file cannot be written, InternalError for a model it cannot write or a
/// CAHV(OR) camera whose T_rover_camera disagrees with its model's frame.
void write_stereo_rig(const StereoRig& rig, const std::string& path);
/// The text write_stereo_rig writes.
std::string format_stereo_rig(const StereoRig& rig);

}  // namespace roverkit::camera
