#pragma once
/// @file evaluate-trajectory: ATE / RPE / final and maximum error (and the KITTI metric) of an
/// estimated trajectory against a reference, computed as the TUM tools, evo and the KITTI
/// devkit do.

#include <string>

namespace roverkit::cli {

/// Command-line options; the in-class values are the defaults shown by --help.
struct EvaluateTrajectoryOptions {
  std::string estimate;              ///< estimated trajectory file (required)
  std::string reference;             ///< reference trajectory file (required)
  std::string output = "-";          ///< report YAML, `-` for standard output
  std::string format = "tum";        ///< tum | kitti (both files)
  std::string estimate_times;        ///< KITTI: times file of the estimate (else row index)
  std::string reference_times;       ///< KITTI: times file of the reference (else row index)
  double max_difference = 0.02;      ///< association bound [s]
  double offset = 0.0;               ///< added to estimate stamps [s]
  std::string align = "se3";         ///< none | first | se3 | sim3
  double delta = 1.0;                ///< RPE delta
  std::string delta_unit = "frames"; ///< frames | m | s
  std::string rpe_pairs = "all";     ///< all (TUM fixed delta) | consecutive (evo)
  bool kitti = false;                ///< add the KITTI odometry metric
  std::string kitti_lengths = "100,200,300,400,500,600,700,800";  ///< segment lengths [m]
  std::string plot;                  ///< PNG: paths from above and error over time
  std::string plot_plane = "xy";     ///< xy | xz | yz
  /// Planar covariance sidecar of the estimate (step,alpha,cov00..cov22) for the NEES: empty
  /// takes `<estimate>.cov.csv` where it exists (fuse-odometry writes it); `none` skips it.
  std::string covariance;
};

/// The tool: parses argv, evaluates, writes the report; returns the exit code (design.md).
int run_evaluate_trajectory(int argc, char** argv);
/// Reads a resolved configuration (`text`, named `file` in messages) as `evaluate-trajectory
/// --config` does, and makes the checks of the option values that evaluate-trajectory makes before
/// reading any file; those that need an option given (the inputs a command line adds) or the output
/// paths are left out (OptionSet::check_config). Throws the tool's error. For cli/config_check.hpp.
void check_evaluate_trajectory_config(const std::string& text, const std::string& file);

}  // namespace roverkit::cli
