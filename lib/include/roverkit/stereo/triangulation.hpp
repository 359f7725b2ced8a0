#pragma once
/// @file From a disparity map to a range map (methods.md §1.5): triangulation in the rectified
/// left camera frame, z = f b / (d + offset), then into the rover frame with T_rover_rect; the
/// per-point 1-sigma range uncertainty sigma_z = z^2 sigma_d / (f b); filters by disparity,
/// range, height above the ground and sigma; optional voxel downsampling.

#include <opencv2/core.hpp>
#include <string>

#include "roverkit/core/error.hpp"
#include "roverkit/core/range_map.hpp"
#include "roverkit/stereo/rectification.hpp"

namespace roverkit::stereo {

/// The one source of the defaults of triangulation and filtering.
struct RangeOptions {
  /// 1-sigma disparity precision sigma_d [px] (methods.md §1.5: "set by test"). 0.4 puts 91.7 %
  /// of simulated hazcam points within 2 sigma of the true range (bench_stereo_sim); 0.3 gave 87 %.
  double sigma_disparity_px = 0.4;
  double min_disparity_px = 1.0;    ///< smaller disparities are dropped [px]
  double max_range_m = 5.0;         ///< depth z beyond this is dropped [m] (hazcams: 5 m)
  double max_sigma_m = 1e9;         ///< points with a larger sigma_z are dropped [m]
  /// Height window in the rover frame (z up, origin on the ground) [m]; frame rover only.
  double min_height_m = -1e9;
  double max_height_m = 1e9;
  /// > 0: one point per voxel (the centroid) [m]; too small for the map's extent is a
  /// VoxelSizeError (voxel_downsample).
  double voxel_size_m = 0.0;
  std::string frame = "rover";      ///< output frame: rover, or camera (the rectified left camera)

  /// Throws InputError whose message starts with the field's name ("voxel_size_m must be >= 0").
  void check() const;
};

/// The pose of the sensor the maps of `rig` are seen from, in their frame (RangeMap::
/// T_map_sensor): the rectified left camera, T_rover_rect in the rover frame, the frame's own
/// origin in the camera frame.
Eigen::Isometry3d map_sensor_pose(const RectifiedRig& rig, const RangeOptions& options);

/// Triangulates every finite disparity whose left pixel and matched right pixel are inside the
/// valid masks. `intensity` (the rectified left image, 8-bit grey or colour) gives the points'
/// intensity. A point whose depth or sigma a float cannot hold as a normal number (an absurd
/// f b: underflow to 0, the camera centre with sigma 0; or overflow) is dropped, as is one with
/// a coordinate that is not finite as a float. The result may be empty; callers decide whether
/// that is an error.
RangeMap triangulate_disparity(const cv::Mat& disparity, const cv::Mat& intensity,
                               const RectifiedRig& rig, const RangeOptions& options);

/// Largest |voxel index| (coordinate / voxel size) voxel_downsample accepts: 2^62, inside its
/// 64-bit keys.
constexpr double kMaxVoxelIndex = 4611686018427387904.0;

/// A voxel too small for a map's extent (voxel_downsample): an InputError that keeps the two
/// lengths, so that a tool can name the option that set the voxel.
class VoxelSizeError : public InputError {
 public:
  /// @param voxel_size_m  the voxel [m]; @param reach_m  the map's largest |coordinate| [m].
  VoxelSizeError(double voxel_size_m, double reach_m, const std::string& file = {});
  double voxel_size_m() const noexcept { return voxel_size_m_; }
  double reach_m() const noexcept { return reach_m_; }

 private:
  double voxel_size_m_;
  double reach_m_;
};

/// One point per voxel: the mean position, intensity and sigma of the points in it, in a fixed
/// order (sorted voxel keys), so the output is deterministic. Throws VoxelSizeError when the voxel
/// is too small for the map's extent (some |coordinate| / voxel_size_m reaches kMaxVoxelIndex);
/// down to that, every distinct point keeps a voxel of its own.
RangeMap voxel_downsample(const RangeMap& map, double voxel_size_m);

}  // namespace roverkit::stereo
