#pragma once
/// @file fuse-odometry: the rover's trajectory from wheel odometry (and, with the EKF of issue 6,
/// registration). This build has the dead-reckoning mode: exact arcs in alpha from the encoders.

#include <string>

namespace roverkit::cli {

struct FuseOdometryOptions {
  std::string dataset;                 ///< dataset directory (odometry.csv; the rover from dataset.yaml)
  std::string odometry;                ///< odometry CSV (instead of --dataset)
  std::string rover;                   ///< rover YAML: wheel radius, track, effective track factor
  std::string output;                  ///< trajectory TUM; default <dataset>/trajectory.tum
  std::string mode = "dead-reckoning"; ///< dead-reckoning (the EKF modes come with issue 6)
};

int run_fuse_odometry(int argc, char** argv);

}  // namespace roverkit::cli
