#pragma once
/// @file inspect-file: reads any roverkit file (range map, trajectory, odometry, registration
/// deltas, transform, image, disparity, dataset directory) through the library's strict
/// readers and prints a YAML summary. A field engineer's first check of a recorded dataset;
/// exit 2 names the file, line and problem when it is corrupt.

#include <string>

namespace roverkit::cli {

struct InspectFileOptions {
  std::string input;           ///< the file or dataset directory (required; `-` for stdin)
  std::string kind = "auto";   ///< auto | pcd | tum | kitti | odometry | registration | covariance | transform | png | pfm | dataset
  std::string output = "-";    ///< summary YAML
};

int run_inspect_file(int argc, char** argv);

}  // namespace roverkit::cli
