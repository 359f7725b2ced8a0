#pragma once
// The inside of PreparedMap, shared by prepared_map.cpp and icp.cpp (not installed).

#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "roverkit/registration/prepared_map.hpp"
#include "roverkit/registration/surface_fans.hpp"
#include "roverkit/registration/voxel_pyramid.hpp"

namespace roverkit::registration {

/// Far outliers: points over this many times the map's median radius (the median distance of
/// its points from their coordinate-wise median) from that median. One garbage point at 1e20 m
/// among 40k would move the mean centre the registration works about by 2.5e15 m, where doubles
/// no longer tell the real points apart; no point of a real scan is near this far out (a 100 m
/// lidar scan's median radius is 10-30 m).
constexpr double kFarOutlierFactor = 1000.0;

/// The usable points of a range map in doubles: finite, at least min_range_m from the sensor's
/// origin (RangeMap::T_map_sensor, kept as the cloud's sensor_origin), where max_range_m > 0 at
/// most max_range_m from the map's frame origin, and not far outliers (kFarOutlierFactor; their
/// count goes to `far_points` when given). Sigma is kept when every kept point has a finite,
/// positive one. The kept points keep their order.
SigmaCloud usable_points(const RangeMap& map, double min_range_m, double max_range_m,
                         std::size_t* far_points = nullptr);

/// RMS distance of the points from the origin [m] (0 for none).
double rms_radius(const Eigen::Matrix3Xd& points);

struct PreparedMap::Impl {
  std::shared_ptr<const RangeMap> source;
  // The options the map was prepared with.
  double min_range_m = 0.0, max_range_m = 0.0, voxel_m = 0.0;
  int normal_neighbours = 0;

  std::shared_ptr<const SigmaCloud> all;     ///< Usable points, Morton order, no duplicates.
  std::shared_ptr<const SigmaCloud> finest;  ///< voxel_centroids(all, voxel_m), or `all` at 0.
  Eigen::Vector3d centroid =
      Eigen::Vector3d::Zero();  ///< Of `all`: the frame register_maps works in.
  double r_rms = 0.0;           ///< RMS radius of `all` about the centroid [m].
  std::size_t far_points = 0;   ///< Dropped by usable_points as far outliers.
  std::size_t duplicate_points = 0;  ///< Exact duplicates dropped after the Morton order.

  /// The cloud of the pyramid level reached by the coarse voxels `chain` (each level the voxel
  /// centroids of the one before; empty: the finest).
  std::shared_ptr<const SigmaCloud> cloud(const std::vector<double>& chain) const;
  /// The surface fans of that level's cloud about `centroid` (normal_neighbours at the finest
  /// level, the fans' own 6 above it), for registrations where this map is the fixed one;
  /// built on `threads` threads the first time (the fans do not depend on it).
  std::shared_ptr<const SurfaceFans> fans(const std::vector<double>& chain, int threads = 1) const;

 private:
  struct Level {
    std::shared_ptr<const SigmaCloud> cloud;
    std::shared_ptr<const SurfaceFans> fans;
  };
  mutable std::mutex mutex_;
  mutable std::map<std::vector<double>, Level> levels_;
  std::shared_ptr<const SigmaCloud> cloud_locked(const std::vector<double>& chain) const;
};

}  // namespace roverkit::registration
