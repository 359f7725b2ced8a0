#pragma once
/// @file fuse-odometry: the rover's trajectory from wheel odometry and registration. This build
/// has dead reckoning (exact arcs in alpha from the encoders) and the registration-only track
/// (registration.csv chained, odometry bridging the steps it did not measure); the EKF comes
/// with issue 6.

#include <string>

namespace roverkit::cli {

struct FuseOdometryOptions {
  std::string dataset;                 ///< dataset directory (odometry.csv; the rover from dataset.yaml)
  std::string odometry;                ///< odometry CSV (instead of --dataset)
  std::string rover;                   ///< rover YAML: wheel radius, track, effective track factor
  std::string registration;            ///< registration CSV; default <dataset>/registration.csv
  std::string output;                  ///< trajectory TUM; default <dataset>/trajectory.tum
  std::string mode = "dead-reckoning"; ///< dead-reckoning or registration (EKF modes: issue 6)
};

int run_fuse_odometry(int argc, char** argv);

}  // namespace roverkit::cli
