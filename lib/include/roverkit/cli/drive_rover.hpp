#pragma once
/// @file drive-rover: runs a plan step by step on the rover's devices (design.md "Tools",
/// hardware.md) and records a dataset; `--check DIR` validates one.

#include <cstdint>
#include <string>

namespace roverkit::cli {

/// Every option of drive-rover; the in-class values are the defaults --help shows.
struct DriveRoverOptions {
  std::string rover;               ///< rover config YAML (design.md), chooses the device backends
  std::string plan;                ///< plan YAML
  std::string out;                 ///< dataset directory to write
  std::uint64_t seed = 1;          ///< simulation seed (noise, slip, dig-in)
  std::string start = "origin";    ///< simulation: named start pose of the world (or x,y,yaw_deg)
  std::string world;               ///< simulation: world YAML (default: the rover's sim.world)
  bool resume = false;             ///< continue an interrupted run of the same plan in --out
  bool force = false;              ///< replace an existing dataset in --out
  bool arm = false;                ///< allow hardware motion (sim needs none)
  bool preflight_only = false;     ///< check devices and plan, write nothing, move nothing
  int max_steps = -1;              ///< run at most this many plan steps now (-1: all); --resume goes on
  std::string check;               ///< validate this dataset directory and exit (0 ok, 2 problems)
};

int run_drive_rover(int argc, char** argv);
/// Reads a resolved configuration (`text`, named `file` in messages) as `drive-rover --config`
/// does, and makes the checks of the option values that drive-rover makes before reading any
/// file; those that need an option given (the inputs a command line adds) or the output paths
/// are left out (OptionSet::check_config). Throws the tool's error. For cli/config_check.hpp.
void check_drive_rover_config(const std::string& text, const std::string& file);

}  // namespace roverkit::cli
