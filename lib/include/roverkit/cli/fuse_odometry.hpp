#pragma once
/// @file fuse-odometry: the rover's trajectory from wheel odometry and registration (methods.md
/// §3): dead reckoning (exact arcs in alpha), the registration-only track (registration.csv
/// chained, odometry bridging the steps it did not measure), or the EKF with its covariance
/// sidecar.

#include <string>

#include "roverkit/fusion/ekf.hpp"
#include "roverkit/fusion/registration_track.hpp"

namespace roverkit::cli {

struct FuseOdometryOptions {
  std::string dataset;                 ///< dataset directory (odometry.csv; the rover from dataset.yaml)
  std::string odometry;                ///< odometry CSV (instead of --dataset)
  std::string rover;                   ///< rover YAML: wheel radius, track, effective track factor
  std::string registration;            ///< registration CSV; default <dataset>/registration.csv
  std::string output;                  ///< trajectory TUM; default <dataset>/trajectory.tum
  std::string mode = "ekf";  ///< ekf (the fusion), registration (chained alone) or dead-reckoning
  std::string meas_mode = "clone";     ///< ekf: clone, rpe or naive (fusion::MeasurementMode)
  fusion::EkfOptions ekf;              ///< ekf: the filter's options (their defaults)
  fusion::RegistrationTrackOptions track;  ///< registration: the chain's options
};

int run_fuse_odometry(int argc, char** argv);
/// Reads a resolved configuration (`text`, named `file` in messages) as `fuse-odometry --config`
/// does, and makes the checks of the option values that fuse-odometry makes before reading any
/// file; those that need an option given (the inputs a command line adds) or the output paths
/// are left out (OptionSet::check_config). Throws the tool's error. For cli/config_check.hpp.
void check_fuse_odometry_config(const std::string& text, const std::string& file);

}  // namespace roverkit::cli
