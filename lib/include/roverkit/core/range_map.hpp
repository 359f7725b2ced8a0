#pragma once
/// @file A range map: an unorganised point cloud with optional per-point intensity and range
/// sigma. Eigen-backed so that no PCL header reaches roverkit's public headers.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace roverkit {

struct RangeMap {
  /// Points, one per column [m]; in the rover frame unless `frame` says otherwise.
  Eigen::Matrix3Xf points;
  /// Per-point intensity (grey value 0..255 from stereo), empty when absent.
  std::vector<float> intensity;
  /// Per-point 1-sigma range uncertainty [m], empty when absent.
  std::vector<float> sigma;
  /// Frame the points are expressed in ("rover", "camera", ...); informative only.
  std::string frame = "rover";
  /// The sensor's pose in the points' frame (PCD VIEWPOINT, PCL's meaning): where the viewing
  /// rays start, along which `sigma` lies. Identity when the file has none; stereo2range's
  /// rover-frame maps carry the rectified left camera's pose (T_rover_rect).
  Eigen::Isometry3d T_map_sensor = Eigen::Isometry3d::Identity();

  std::size_t size() const { return static_cast<std::size_t>(points.cols()); }
  bool empty() const { return points.cols() == 0; }
  bool has_intensity() const { return !intensity.empty(); }
  bool has_sigma() const { return !sigma.empty(); }
  /// Throws InternalError when the optional fields' sizes disagree with the point count.
  void check_consistent() const;
  /// True when point i and its intensity and sigma (where present) are all finite.
  bool is_finite(std::size_t i) const;
  /// Removes points for which is_finite() is false; returns how many went.
  std::size_t remove_non_finite();
  /// The same map in another frame: every point mapped by T_new_map (in doubles, stored back
  /// as floats) and the sensor pose with it (T_new_map * T_map_sensor); intensity and sigma as
  /// they are. register --aligned writes the moving map so, by T_fixed_moving.
  RangeMap transformed(const Eigen::Isometry3d& T_new_map) const;
};

}  // namespace roverkit
