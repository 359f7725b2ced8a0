#pragma once
/// @file Rectification of a stereo rig (methods.md §1.1, §1.2): maps built once per rig, then
/// applied to every pair. Two constructions give the same result type:
///   - `opencv` (pinhole rigs): cv::stereoRectify + cv::initUndistortRectifyMap (§1.1);
///   - `generic` (any central camera model: pinhole, CAHV, CAHVOR): a shared rectified frame
///     with x along the baseline and z the mean optical axis, and a virtual pinhole of focal
///     rectify_scale · (smallest central focal length); each map samples the source camera
///     through its own model (§1.2), so the full lens model is used when resampling.
/// The rectified left camera frame (x right, y down, z forward) is T_rover_rect; a point at
/// depth z there has disparity d = x_left - x_right = f b / z.

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

#include "roverkit/camera/stereo_rig.hpp"

namespace roverkit::stereo {

/// How to rectify; the one source of the defaults.
struct RectificationOptions {
  /// `auto` (opencv for pinhole rigs, generic otherwise), `opencv` or `generic`.
  std::string method = "auto";
  /// OpenCV's free scaling (opencv method): 0 keeps only valid pixels (crops much of a wide
  /// field, OpenCV #7240), 1 keeps every source pixel; -1 lets OpenCV choose. In [-1, 1].
  double alpha = 0.0;
  /// Generic method: rectified focal = rectify_scale x the smallest central focal length of the
  /// two cameras (1 keeps the centre's resolution; smaller widens the field). In (0, 2].
  double rectify_scale = 1.0;

  /// Throws InputError whose message starts with the field's name ("alpha must be in [-1, 1]").
  void check() const;
};

/// Everything rectification builds once per rig.
struct RectifiedRig {
  cv::Size size;                     ///< rectified (and source) image size [px]
  double f_px = 0.0;                 ///< rectified focal length [px]
  double cx_px = 0.0, cy_px = 0.0;   ///< rectified principal point, left image [px]
  double baseline_m = 0.0;           ///< b: the right camera's centre is b along rectified +x
  /// Added to every matched disparity before triangulation (Middlebury's doffs; 0 for a rig).
  double disparity_offset_px = 0.0;
  Eigen::Isometry3d T_rover_rect = Eigen::Isometry3d::Identity();  ///< rectified left camera
  /// Fixed-point remap tables (cv::convertMaps to CV_16SC2 + CV_16UC1); empty for an already
  /// rectified pair (`from_rectified`).
  cv::Mat map_left1, map_left2, map_right1, map_right2;
  /// 255 where the rectified pixel comes from inside the source image, 0 elsewhere.
  cv::Mat valid_left, valid_right;
  std::string method;                ///< "opencv", "generic" or "rectified"

  bool needs_remap() const { return !map_left1.empty(); }
};

/// Builds the maps. Throws InputError (naming `rig_file`) when the right camera does not lie
/// along +x of the left camera's optical frame (methods.md §1.1), the cameras differ in size,
/// or the method cannot handle the models.
RectifiedRig build_rectification(const camera::StereoRig& rig, const RectificationOptions& options,
                                 const std::string& rig_file = {});

/// Throws InputError naming `image_name` unless an image of `size` has the size of the rig's
/// cameras ("image is 640x480 but the rig's cameras are 20000x20000"). Call it before
/// build_rectification, whose maps grow with the rig's image size: a rig of absurd size is
/// then refused at once, not after gigabytes of maps. Nothing for a rig whose two cameras
/// differ in size (build_rectification refuses it, before any map).
void check_image_size(const camera::StereoRig& rig, cv::Size size, const std::string& image_name);

/// For a pair that is already rectified (Middlebury, KITTI): identity maps, the given focal
/// length, baseline and disparity offset, principal point at the image centre unless given.
/// Throws InputError, its message starting with the parameter ("f_px must be finite and > 0
/// px"), for a focal or baseline that is not finite and > 0, or an offset that is not finite
/// or not less than the image width in magnitude (the principal points' difference).
RectifiedRig from_rectified(cv::Size size, double f_px, double baseline_m, double doffs_px = 0.0,
                            double cx_px = -1.0, double cy_px = -1.0);

/// Remaps a pair (bilinear). Inputs must have the rig's size (InputError otherwise, naming the
/// files given in `left_name` / `right_name`).
void rectify_pair(const RectifiedRig& rig, const cv::Mat& left, const cv::Mat& right,
                  cv::Mat& left_rect, cv::Mat& right_rect, const std::string& left_name = "left",
                  const std::string& right_name = "right");

/// Disparity [px] of level ground (rover-frame z = ground_z_m) at every rectified pixel, +inf
/// where the ray does not meet it (above the horizon) or the pixel is invalid. Needs a rig with a
/// rover frame (not from_rectified).
cv::Mat ground_disparity(const RectifiedRig& rig, double ground_z_m = 0.0);

/// The disparity range a rig needs to see level ground down to the bottom of its image:
/// ceil16 of the 99.5th percentile of ground_disparity() over valid pixels (methods.md §1.3:
/// numDisparities = ceil16(f b / z_min)), at least 16, at most the image width / 2.
int ground_num_disparities(const RectifiedRig& rig);

/// Where a rover-frame point lands in the rectified left and right images (for tests and for
/// checking a rig): u_left, v, u_right, with the depth z in the rectified frame.
Eigen::Vector4d project_rectified(const RectifiedRig& rig, const Eigen::Vector3d& p_rover);

}  // namespace roverkit::stereo
