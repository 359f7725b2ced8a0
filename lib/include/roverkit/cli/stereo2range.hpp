#pragma once
/// @file stereo2range: range maps from stereo pairs (design.md "Tools", methods.md §1): one pair
/// with a rig, an already rectified pair, or every pair of a dataset.

#include <string>

#include "roverkit/stereo/stereo_pipeline.hpp"

namespace roverkit::cli {

/// Every option of stereo2range besides the stereo parameters (stereo::StereoOptions); the
/// in-class values are the defaults --help shows.
struct Stereo2RangeOptions {
  std::string rig;             ///< stereo rig YAML (a dataset's rig.yaml by default)
  std::string left;            ///< left image
  std::string right;           ///< right image
  std::string output;          ///< range map (.pcd or .ply; '-' standard output)
  std::string dataset;         ///< dataset directory: every pair to maps/NNNNNN.pcd
  std::string disparity;       ///< also write the disparity (PFM, rectified left image; one pair)
  /// auto (by -o's extension: .ply PLY, anything else binary PCD), pcd (binary), pcd-ascii or
  /// ply; one that contradicts -o's .pcd/.ply extension is refused
  std::string format = "auto";
  bool rectified = false;      ///< the pair is already rectified: --focal and --baseline, no rig
  double focal = 0.0;          ///< --rectified: focal length [px]
  double baseline = 0.0;       ///< --rectified: baseline [m]
  double doffs = 0.0;          ///< --rectified: disparity offset added before triangulation [px]
  bool force = false;          ///< --dataset: redo maps that are up to date
  /// --dataset: pairs matched at once, each on its own thread (0: every core). The maps, the log
  /// and the exit code do not depend on it.
  int jobs = 0;
  stereo::StereoOptions stereo;
};

int run_stereo2range(int argc, char** argv);
/// Reads a resolved configuration (`text`, named `file` in messages) as `stereo2range --config`
/// does, and makes the checks of the option values that stereo2range makes before reading any
/// file; those that need an option given (the inputs a command line adds) or the output paths
/// are left out (OptionSet::check_config). Throws the tool's error. For cli/config_check.hpp.
void check_stereo2range_config(const std::string& text, const std::string& file);

}  // namespace roverkit::cli
