#pragma once
/// @file A pose graph of relative rigid motions (the registration-only track with more than one
/// row per step, e.g. `register --dataset --pairs-back 2`): poses T_world_i, the first held at
/// its start, and edges that each measure T_i_j with a 6x6 covariance over (x y z roll pitch
/// yaw), design.md's order. Gauss-Newton on the weighted sum of squared parameter differences
/// xyzrpy(T_i^-1 T_j) - xyzrpy(Z_ij), angles wrapped, the poses perturbed on the right.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/StdVector>
#include <cstddef>
#include <vector>

namespace roverkit::fusion {

/// One measured motion: T_from_to = `T` with covariance `covariance` (xyzrpy of T).
struct PoseGraphEdge {
  std::size_t from = 0;
  std::size_t to = 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
};

struct PoseGraphOptions {
  int max_iterations = 20;  ///< Gauss-Newton steps at most.
  /// Stop when the largest step component is under this [m or rad].
  double tolerance = 1e-10;
};

struct PoseGraphResult {
  /// T_world_i for every node; node 0 stays at its start.
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> poses;
  int iterations = 0;
  double cost_start = 0.0;  ///< Sum of squared Mahalanobis edge errors at the start ...
  double cost = 0.0;        ///< ... and at the end.
};

/// Optimises the poses from `start` (one per node, e.g. the chained rows). Every node must be
/// connected to node 0 through the edges. Throws InputError for an edge naming a node out of
/// range, from == to, or a covariance that is not symmetric positive definite.
PoseGraphResult optimise_pose_graph(
    const std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>& start,
    const std::vector<PoseGraphEdge, Eigen::aligned_allocator<PoseGraphEdge>>& edges,
    const PoseGraphOptions& options = {});

}  // namespace roverkit::fusion
