#include "roverkit/cli/fuse_odometry.hpp"

#include <filesystem>

#include "roverkit/cli/options.hpp"
#include "roverkit/cli/tool.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/fusion/ekf.hpp"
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

constexpr const char* kSummary =
    "The rover's trajectory from wheel odometry and range-map registration (methods.md §3); "
    "writes TUM.\nModes: ekf, the default (wheel odometry along exact arcs in the average "
    "wheel rotation alpha,\nfused with registration.csv by stochastic cloning, methods.md "
    "§3.4; also writes the covariance\nsidecar <output>.cov.csv); registration (the "
    "registration-only track: registration.csv chained,\nwheel odometry bridging steps "
    "with no row, not converged or degenerate); dead-reckoning.";

/// Every option of fuse-odometry, bound to the fields of `o` (their in-class values the
/// defaults).
void declare_options(OptionSet& opts, FuseOdometryOptions& o) {
  opts.add("dataset", &o.dataset, "dataset directory: reads odometry.csv, and the rover named in dataset.yaml");
  opts.add("odometry", &o.odometry, "odometry CSV step,time_s,left_rad,right_rad (instead of --dataset)");
  opts.add("rover", &o.rover, "rover YAML: wheel_radius, track_width, effective_track_factor");
  opts.add("registration", &o.registration,
           "--mode registration, ekf: registration CSV (default <dataset>/registration.csv)");
  opts.add("output", &o.output, "trajectory TUM ('-': standard output; default <dataset>/trajectory.tum)");
  opts.inputs({"odometry", "rover", "registration"});
  opts.alias("o", "output");
  opts.add_choice("mode", &o.mode, {"dead-reckoning", "registration", "ekf"}, "estimator");
  // The filter's options (a --config YAML holds them as the filter config, keys with '_').
  fusion::EkfOptions& f = o.ekf;
  opts.add_choice("meas-mode", &o.meas_mode, {"clone", "rpe", "naive"}, "ekf: measurement model (methods.md §3.4)");
  opts.add("q-long", &f.q_long, "ekf: along-track noise density [m^2/rad]");
  opts.add("q-lat", &f.q_lat, "ekf: cross-track noise density [m^2/rad]");
  opts.add("q-phi", &f.q_phi, "ekf: heading noise density [rad^2/rad]");
  opts.add("q-turn", &f.q_turn, "ekf: heading noise per rad of wheel difference [rad^2/rad]");
  opts.add("gate-chi2", &f.gate_chi2, "ekf: Mahalanobis gate on the registration innovation");
  opts.add("registration-sigma-xy", &f.registration_sigma_xy_m, "ekf: dX, dY 1-sigma of rows without covariance [m]");
  opts.add("registration-sigma-yaw", &f.registration_sigma_yaw_rad, "ekf: dphi 1-sigma of rows without covariance [rad]");
  opts.add("use-degenerate-observable", &f.use_degenerate_observable, "ekf: use degenerate rows in their observable directions");
  opts.add("level-registration", &f.level_registration,
           "ekf: take each registration row's x, y, yaw in the level frame of its earlier step "
           "(roll, pitch chained from the rows)");
  opts.add(
      "intersect-shared-rows", &f.intersect_shared_rows,
      "ekf: n rows ending at one step each enter with n times their covariance (correlated maps)");
  opts.add("estimate-slip-track", &f.estimate_slip_track, "ekf: augment with slip and track factors (methods.md §3.5)");
  opts.add(
      "update-iterations", &f.update_iterations,
      "ekf: iterations of the clone update, relinearising the interval's propagation (1: the EKF)");
  opts.add("slip-bias-sigma", &f.slip_bias_sigma,
           "ekf: 1-sigma of a slip constant over each interval, turns included (without "
           "--estimate-slip-track)");
  opts.add("spatial-chain", &o.track.spatial,
           "registration: chain each row's whole rigid motion (false: its planar part, the paper's "
           "flat-world chain)");
  opts.set_example("fuse-odometry --dataset runs/p35 -o runs/p35/ekf.tum");
}

/// The checks of the parsed options before any file is read: their values, one against
/// another, and on a command line (OptionSet::from_command_line) that an input is given. The
/// inputs and outputs a dataset implies are checked once it is open (fuse()).
void check_options(const FuseOdometryOptions& o, const OptionSet& opts) {
  if (!o.dataset.empty() && !o.odometry.empty())
    opts.conflict("give --dataset DIR or --odometry FILE", {"dataset", "odometry"});
  if (opts.from_command_line() && o.dataset.empty() && o.odometry.empty())
    throw UsageError("give --dataset DIR or --odometry FILE");
  const bool by_registration = o.mode == "registration" || o.mode == "ekf";
  if (!by_registration && !o.registration.empty()) {
    opts.conflict("--registration is read only by --mode registration and ekf",
                  {"registration", "mode"});
  }
  if (o.mode == "ekf") opts.validate([&] { o.ekf.check(); });  // the filter's, by its flags
}

int fuse(int argc, char** argv) {
  FuseOdometryOptions o;
  OptionSet opts(kTool, kSummary);
  declare_options(opts, o);
  if (!opts.parse(argc, argv)) return kExitOk;
  check_options(o, opts);
  const bool by_registration = o.mode == "registration" || o.mode == "ekf";

  std::string odometry_path = o.odometry, rover_path = o.rover, output = o.output;
  std::string registration_path = o.registration;
  if (!o.dataset.empty()) {
    const io::Dataset d = io::Dataset::open(o.dataset);
    odometry_path = d.odometry_path().string();
    if (by_registration && registration_path.empty()) {
      registration_path = d.registration_path().string();
      if (!std::filesystem::exists(registration_path)) {
        throw InputError(
            "no registration.csv in the dataset (run register --dataset first, or use "
            "--mode dead-reckoning)",
            registration_path);
      }
    }
    if (rover_path.empty()) rover_path = d.rover_path().string();
    if (output.empty()) output = d.trajectory_path().string();
  }
  if (rover_path.empty()) throw UsageError("--rover is required with --odometry");
  if (output.empty()) throw UsageError("--output is required with --odometry");
  if (by_registration && registration_path.empty()) {
    throw UsageError("--registration is required with --odometry and --mode " + o.mode);
  }
  // What a dataset run reads besides the inputs() options: the output may replace none of it.
  std::vector<io::NamedPath> read;
  if (!o.dataset.empty()) {
    read = io::Dataset::open(o.dataset).recorded_files();
    if (by_registration) read.push_back({registration_path, "the registration CSV"});
  }
  opts.check_output(output, read);
  if (o.mode == "ekf" && !io::is_special_output(output)) {
    const std::string cov = io::covariance_sidecar_path(output).string();
    io::check_output_path(cov);
    opts.check_not_an_input(cov, read);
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
  if (o.mode == "ekf") {
    o.ekf.meas_mode = fusion::parse_measurement_mode(o.meas_mode);
    // Every odometry step is an image step (design.md): those after the first that no row
    // ends at are propagated through, which is not an error but is said.
    std::vector<long long> image_steps;
    for (const io::OdometryRow& row : rows) image_steps.push_back(row.step);
    const fusion::EkfResult r = fusion::run_ekf(rows, regs, geometry, o.ekf, io::display_name(odometry_path),
                                                io::display_name(registration_path), image_steps);
    Trajectory t;
    std::vector<io::PlanarCovarianceRow> cov;
    for (const fusion::EkfStep& s : r.steps) {
      t.push_back(s.time_s, fusion::planar_to_pose(s.state));
      io::PlanarCovarianceRow c;
      c.step = s.step;
      c.alpha_rad = s.alpha_rad;
      c.covariance = s.covariance;
      cov.push_back(c);
    }
    for (const fusion::EkfEvent& e : r.events) {
      const char* what = e.kind == fusion::EkfEvent::Kind::kGated         ? "gated as an outlier"
                         : e.kind == fusion::EkfEvent::Kind::kDegenerate  ? "degenerate, not used"
                         : e.kind == fusion::EkfEvent::Kind::kNotConverged ? "not converged, not used"
                                                                           : "no registration row ends here: propagated on wheel odometry";
      log_info("step ", e.step, e.line ? " (registration line " + std::to_string(e.line) + ")" : std::string(), ": ",
               what, e.kind == fusion::EkfEvent::Kind::kGated ? " (chi2 " + std::to_string(e.chi2) + ")" : std::string());
    }
    // The sidecar first (it goes only beside a file), then the trajectory: both or an error.
    if (!io::is_special_output(output)) {
      io::write_text_atomically(io::covariance_sidecar_path(output),
                                [&](std::ostream& out) { io::write_planar_covariance(cov, out); });
    }
    io::write_tum(t, output);
    opts.write_resolved_config(output);
    log_info("ekf (", o.meas_mode, ") over ", rows.size(), " steps: ", r.used, " registrations used (", r.partial,
             " in part), ", r.gated, " gated, ", r.degenerate, " degenerate, ", r.not_converged,
             " not converged, ", r.missing, " steps without a row; written to ", output);
    return kExitOk;
  }
  const fusion::RegistrationTrack track = fusion::registration_track(
      rows, regs, geometry, io::display_name(registration_path), o.track);
  io::write_tum(track.trajectory, output);
  opts.write_resolved_config(output);
  log_info("registration track over ", rows.size(), " steps: ", track.registered,
           " intervals registered, ", track.bridged,
           " bridged with wheel odometry (no row, not converged or degenerate)",
           track.graph_rows
               ? ", " + std::to_string(track.graph_rows) + " rows fused in a pose graph"
               : "",
           "; written to ", output);
  return kExitOk;
}

}  // namespace

int run_fuse_odometry(int argc, char** argv) {
  return run_guarded(kTool, [&] { return fuse(argc, argv); });
}

void check_fuse_odometry_config(const std::string& text, const std::string& file) {
  FuseOdometryOptions o;
  OptionSet opts(kTool, kSummary);
  declare_options(opts, o);
  opts.check_config(text, file, [&] { check_options(o, opts); });
}

}  // namespace roverkit::cli
