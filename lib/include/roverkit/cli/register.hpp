#pragma once
/// @file register: range-map registration (design.md "Tools", methods.md §2). This build has the
/// paper's mode (§2.1); the default mode's pyramid, robust weights, covariance and degeneracy
/// test come with the rest of issue 5.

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
