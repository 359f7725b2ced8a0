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
  std::string dataset;      ///< dataset directory
  std::string rover;        ///< --dataset: rover YAML (default: dataset.yaml's rover)
  registration::RegistrationOptions registration;
};

int run_register(int argc, char** argv);

}  // namespace roverkit::cli
