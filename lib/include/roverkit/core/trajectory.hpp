#pragma once
/// @file A trajectory: timestamped poses T_world_body, in time order.

#include <Eigen/Geometry>
#include <vector>

namespace roverkit {

struct Trajectory {
  std::vector<double> stamps;  ///< [s], or the step index where no clock exists; increasing.
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> poses;  ///< T_world_body

  std::size_t size() const { return stamps.size(); }
  bool empty() const { return stamps.empty(); }
  void push_back(double stamp, const Eigen::Isometry3d& T_world_body) {
    stamps.push_back(stamp);
    poses.push_back(T_world_body);
  }
};

}  // namespace roverkit
