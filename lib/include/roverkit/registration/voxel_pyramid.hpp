#pragma once
/// @file Voxel-centroid downsampling of a cloud with its per-point sigma, the levels of the
/// coarse-to-fine pyramid of the default registration mode (methods.md 2.3 item 1).

#include <Eigen/Core>
#include <vector>

namespace roverkit::registration {

/// Points with an optional per-point 1-sigma range uncertainty (empty: none), in doubles.
struct SigmaCloud {
  Eigen::Matrix3Xd points;   ///< One point per column [m].
  std::vector<double> sigma; ///< Per-point range sigma [m]; empty when the input had none.
  /// Where the viewing rays start, along which sigma lies: the sensor's origin in the points'
  /// frame (RangeMap::T_map_sensor) [m].
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();
  Eigen::Index size() const { return points.cols(); }
};

/// Centroid of the points in each cubic voxel of edge `voxel_m` (> 0), in a deterministic,
/// spatially coherent order (the voxels' Morton codes). Sigma is the voxel's mean sigma, not sigma / sqrt(n): neighbouring
/// stereo errors are correlated (docs/decisions.md).
SigmaCloud voxel_centroids(const SigmaCloud& cloud, double voxel_m);

/// The same points in Morton order over a 1024^3 grid of the cloud's extent: neighbours in
/// space become neighbours in memory, which keeps k-D tree queries in cache on large clouds.
SigmaCloud spatially_ordered(const SigmaCloud& cloud);

}  // namespace roverkit::registration
