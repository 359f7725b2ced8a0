#include "roverkit/cli/fuse_odometry.hpp"

#include <filesystem>

#include "roverkit/cli/options.hpp"
#include "roverkit/cli/tool.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/fusion/wheel_odometry.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/trajectory_io.hpp"
#include "roverkit/sim/rover_config.hpp"

namespace roverkit::cli {
namespace {

constexpr const char* kTool = "fuse-odometry";

int fuse(int argc, char** argv) {
  FuseOdometryOptions o;
  OptionSet opts(kTool,
                 "The rover's trajectory from wheel odometry along exact arcs in the average wheel "
                 "rotation alpha\n(methods.md §3); writes TUM. Modes: dead-reckoning (the EKF "
                 "with registration comes with issue 6).");
  opts.add("dataset", &o.dataset, "dataset directory: reads odometry.csv, and the rover named in dataset.yaml");
  opts.add("odometry", &o.odometry, "odometry CSV step,time_s,left_rad,right_rad (instead of --dataset)");
  opts.add("rover", &o.rover, "rover YAML: wheel_radius, track_width, effective_track_factor");
  opts.add("output", &o.output, "trajectory TUM ('-': standard output; default <dataset>/trajectory.tum)");
  opts.alias("o", "output");
  opts.add_choice("mode", &o.mode, {"dead-reckoning"}, "estimator");
  opts.set_example("fuse-odometry --dataset runs/p35 --mode dead-reckoning -o runs/p35/deadreckoning.tum");
  if (!opts.parse(argc, argv)) return kExitOk;
  if (o.dataset.empty() == o.odometry.empty()) throw UsageError("give --dataset DIR or --odometry FILE");

  std::string odometry_path = o.odometry, rover_path = o.rover, output = o.output;
  if (!o.dataset.empty()) {
    const io::Dataset d = io::Dataset::open(o.dataset);
    odometry_path = d.odometry_path().string();
    if (rover_path.empty()) rover_path = d.info().rover;
    if (output.empty()) output = d.trajectory_path().string();
  }
  if (rover_path.empty()) throw UsageError("--rover is required with --odometry");
  if (output.empty()) throw UsageError("--output is required with --odometry");

  const sim::RoverConfig rover = sim::read_rover_config(rover_path);
  const std::vector<io::OdometryRow> rows = io::read_odometry_csv(odometry_path);
  if (rows.empty()) throw InputError("no odometry rows", odometry_path);
  const Trajectory t = fusion::dead_reckoning(rows, fusion::WheelGeometry::from_rover(rover));
  io::write_tum(t, output);
  opts.write_resolved_config(output);
  log_info("dead reckoning over ", rows.size(), " steps written to ", output);
  return kExitOk;
}

}  // namespace

int run_fuse_odometry(int argc, char** argv) {
  return run_guarded(kTool, [&] { return fuse(argc, argv); });
}

}  // namespace roverkit::cli
