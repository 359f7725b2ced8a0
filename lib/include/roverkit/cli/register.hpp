#pragma once
/// @file register: range-map registration (design.md "Tools", methods.md §2): the default mode
/// (§2.3-2.4) and the paper's (§2.1), one pair or a whole dataset.

#include <string>

#include "roverkit/registration/icp.hpp"

namespace roverkit::cli {

struct RegisterOptions {
  std::string fixed;        ///< fixed range map
  std::string moving;       ///< moving range map
  std::string init;         ///< initial T_fixed_moving, transform YAML
  std::string init_xyzrpy;  ///< initial T_fixed_moving as x,y,z,roll,pitch,yaw (m, rad)
  std::string output;       ///< transform YAML, or registration.csv with --dataset
  /// The moving map moved into the fixed frame by the result (RangeMap::transformed, its
  /// sensor pose too), for a look at the fit: binary PCD, PLY for a .ply name; "" for none.
  /// Written with the transform YAML, also when the registration does not converge.
  std::string aligned;
  std::string dataset;      ///< dataset directory
  std::string rover;        ///< --dataset: rover YAML (default: dataset.yaml's rover)
  /// --dataset: pairs whose odometry turns more than this are also registered from 0.75x and
  /// 1.25x the odometry's heading change, keeping the best (register_best_of) [deg]; 0: off.
  /// Off by default: on lsr-6m (soft soil) it saved a 15 deg turn (EKF final 6.9-10.2 cm over
  /// seeds 1-3, against 7.9-36.7 cm), but on paper-35 the lowest-rmse rule picked wrong basins
  /// (registration-only heading 0.08 -> 1.93 deg on seed 1). docs/decisions.md.
  double turn_guesses_above_deg = 0.0;
  /// --dataset: each map is registered onto the maps this many steps back and nearer: 1, the
  /// previous map only (the paper); 2 also the one before it, a second measurement of each
  /// motion whose error is only partly shared with the two consecutive rows (paper-35: their yaw
  /// errors correlate by 0.43), which the registration-only pose graph and the EKF fuse.
  int pairs_back = 1;
  /// --dataset: pairs registered at once, each on its own thread (0: every core). The rows, the
  /// log and the exit code do not depend on it; memory holds about pairs_back + jobs maps.
  int jobs = 0;
  registration::RegistrationOptions registration;
};

int run_register(int argc, char** argv);
/// Reads a resolved configuration (`text`, named `file` in messages) as `register --config`
/// does, and makes the checks of the option values that register makes before reading any
/// file; those that need an option given (the inputs a command line adds) or the output paths
/// are left out (OptionSet::check_config). Throws the tool's error. For cli/config_check.hpp.
void check_register_config(const std::string& text, const std::string& file);

}  // namespace roverkit::cli
