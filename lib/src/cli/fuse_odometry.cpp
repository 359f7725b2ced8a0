#include "roverkit/cli/fuse_odometry.hpp"

#include <filesystem>

#include "roverkit/cli/options.hpp"
#include "roverkit/cli/tool.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/fusion/registration_track.hpp"
#include "roverkit/fusion/wheel_odometry.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/registration_csv.hpp"
#include "roverkit/io/trajectory_io.hpp"
#include "roverkit/sim/rover_config.hpp"

namespace roverkit::cli {
namespace {

constexpr const char* kTool = "fuse-odometry";

int fuse(int argc, char** argv) {
  FuseOdometryOptions o;
  OptionSet opts(kTool,
                 "The rover's trajectory from wheel odometry along exact arcs in the average wheel "
                 "rotation alpha\n(methods.md §3); writes TUM. Modes: dead-reckoning; registration "
                 "(the registration-only track:\nregistration.csv chained, wheel odometry bridging "
                 "steps with no row, not converged or degenerate).\nThe EKF comes with issue 6.");
  opts.add("dataset", &o.dataset, "dataset directory: reads odometry.csv, and the rover named in dataset.yaml");
  opts.add("odometry", &o.odometry, "odometry CSV step,time_s,left_rad,right_rad (instead of --dataset)");
  opts.add("rover", &o.rover, "rover YAML: wheel_radius, track_width, effective_track_factor");
  opts.add("registration", &o.registration,
           "--mode registration: registration CSV (default <dataset>/registration.csv)");
  opts.add("output", &o.output, "trajectory TUM ('-': standard output; default <dataset>/trajectory.tum)");
  opts.alias("o", "output");
  opts.add_choice("mode", &o.mode, {"dead-reckoning", "registration"}, "estimator");
  opts.set_example("fuse-odometry --dataset runs/p35 --mode dead-reckoning -o runs/p35/deadreckoning.tum");
  if (!opts.parse(argc, argv)) return kExitOk;
  if (o.dataset.empty() == o.odometry.empty()) throw UsageError("give --dataset DIR or --odometry FILE");

  const bool by_registration = o.mode == "registration";
  if (!by_registration && !o.registration.empty()) {
    throw UsageError("--registration is read only by --mode registration");
  }

  std::string odometry_path = o.odometry, rover_path = o.rover, output = o.output;
  std::string registration_path = o.registration;
  if (!o.dataset.empty()) {
    const io::Dataset d = io::Dataset::open(o.dataset);
    odometry_path = d.odometry_path().string();
    if (by_registration && registration_path.empty()) registration_path = d.registration_path().string();
    if (rover_path.empty()) rover_path = d.info().rover;
    if (output.empty()) output = d.trajectory_path().string();
  }
  if (rover_path.empty()) throw UsageError("--rover is required with --odometry");
  if (output.empty()) throw UsageError("--output is required with --odometry");
  if (by_registration && registration_path.empty()) {
    throw UsageError("--registration is required with --odometry and --mode registration");
  }

  const sim::RoverConfig rover = sim::read_rover_config(rover_path);
  const std::vector<io::OdometryRow> rows = io::read_odometry_csv(odometry_path);
  if (rows.empty()) throw InputError("no odometry rows", odometry_path);
  const fusion::WheelGeometry geometry = fusion::WheelGeometry::from_rover(rover);
  if (!by_registration) {
    const Trajectory t = fusion::dead_reckoning(rows, geometry);
    io::write_tum(t, output);
    opts.write_resolved_config(output);
    log_info("dead reckoning over ", rows.size(), " steps written to ", output);
    return kExitOk;
  }

  const std::vector<io::RegistrationRow> regs = io::read_registration_csv(registration_path);
  const fusion::RegistrationTrack track = fusion::registration_track(
      rows, regs, geometry, io::display_name(registration_path));
  io::write_tum(track.trajectory, output);
  opts.write_resolved_config(output);
  log_info("registration track over ", rows.size(), " steps: ", track.registered,
           " intervals registered, ", track.bridged,
           " bridged with wheel odometry (no row, not converged or degenerate)",
           track.unused_rows ? ", " + std::to_string(track.unused_rows) + " rows not on the chain" : "",
           "; written to ", output);
  return kExitOk;
}

}  // namespace

int run_fuse_odometry(int argc, char** argv) {
  return run_guarded(kTool, [&] { return fuse(argc, argv); });
}

}  // namespace roverkit::cli
