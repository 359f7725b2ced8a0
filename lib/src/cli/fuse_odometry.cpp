#include "roverkit/cli/fuse_odometry.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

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
    "with no row, not converged or degenerate); dead-reckoning. These two remove an "
    "<output>.cov.csv\nthat an earlier run left (it would describe another trajectory).";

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

/// Writes a trajectory that has no covariance (dead reckoning, the registration track): an
/// `<output>.cov.csv` left beside it by an earlier ekf run is removed once it is written, since
/// evaluate-trajectory would take it for this trajectory's.
void write_without_covariance(const Trajectory& t, const std::string& output) {
  if (io::write_tum_with_sidecar(t, nullptr, output) == io::SidecarOutcome::kRemoved) {
    log_info("removed ", io::covariance_sidecar_path(output).string(),
             ", the covariance sidecar of an earlier trajectory (this one has none)");
  }
}

/// A converged registration row measures one rover motion between two odometry steps: its
/// translation cannot be far beyond what the wheels turned between them (its angles the reader
/// bounds, io::kMaxStepAngleRad). Refuses (InputError at the row's line) a row the mode would
/// use whose translation exceeds kMotionFloorM + kMotionFactor times the wheel travel between its
/// steps (the larger of the two wheel sets' rotation times the wheel radius, summed over the
/// odometry intervals): chained or fused, such a row makes the whole trajectory meaningless. Rows whose steps are not
/// odometry steps are left to the estimator's own error; rows it does not use (not converged;
/// degenerate, unless ekf --use-degenerate-observable) are not checked.
constexpr double kMotionFloorM = 10.0;
constexpr double kMotionFactor = 10.0;
void check_row_motions(const std::vector<io::RegistrationRow>& regs,
                       const std::vector<io::OdometryRow>& odometry,
                       const fusion::WheelGeometry& geometry, const FuseOdometryOptions& o,
                       const std::string& registration_file) {
  // Wheel travel from the first step to each step [m] (rows' steps strictly increase).
  std::map<long long, double> travel;
  double sum = 0.0;
  for (std::size_t i = 0; i < odometry.size(); ++i) {
    if (i > 0) {
      const double dl = std::abs(odometry[i].left_rad - odometry[i - 1].left_rad);
      const double dr = std::abs(odometry[i].right_rad - odometry[i - 1].right_rad);
      sum += std::max(dl, dr) * std::abs(geometry.wheel_radius_m);
    }
    travel.emplace(odometry[i].step, sum);
  }
  const bool degenerate_used = o.mode == "ekf" && o.ekf.use_degenerate_observable;
  for (const io::RegistrationRow& r : regs) {
    if (!r.converged || (r.degenerate && !degenerate_used)) continue;
    const auto from = travel.find(r.from), to = travel.find(r.to);
    if (from == travel.end() || to == travel.end()) continue;
    const std::string row =
        "registration row " + std::to_string(r.from) + " -> " + std::to_string(r.to);
    const double moved = r.delta.head<3>().stableNorm();  // no overflow for 1e308
    const double wheels = std::abs(to->second - from->second);
    const double limit = kMotionFloorM + kMotionFactor * wheels;
    if (!(moved <= limit)) {
      throw InputError(row + ": its translation, " + detail::concat(moved) +
                           " m, is far beyond the wheels' travel between the steps, " +
                           detail::concat(wheels) + " m (limit " + detail::concat(limit) +
                           " m: " + detail::concat(kMotionFloorM) + " m + " +
                           detail::concat(kMotionFactor) + " times the travel)",
                       registration_file, r.line);
    }
  }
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
  // What a dataset run reads besides the inputs() options: the output may replace none of it.
  std::vector<io::NamedPath> read;
  if (!o.dataset.empty()) {
    const io::Dataset d = io::Dataset::open(o.dataset);
    read = d.recorded_files();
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
    if (by_registration) read.push_back({registration_path, "the registration CSV"});
  }
  if (rover_path.empty()) throw UsageError("--rover is required with --odometry");
  if (output.empty()) throw UsageError("--output is required with --odometry");
  if (by_registration && registration_path.empty()) {
    throw UsageError("--registration is required with --odometry and --mode " + o.mode);
  }
  opts.check_output(output, read);
  if (!io::is_special_output(output)) {
    // ekf writes the covariance sidecar; the other modes remove one left by an earlier run
    // (io::write_tum_with_sidecar): in either case it may not be an input.
    const std::string cov = io::covariance_sidecar_path(output).string();
    if (o.mode == "ekf") io::check_output_path(cov);
    opts.check_not_an_input(cov, read);
  }

  const sim::RoverConfig rover = sim::read_rover_config(rover_path);
  const std::vector<io::OdometryRow> rows = io::read_odometry_csv(odometry_path);
  if (rows.empty()) throw InputError("no odometry rows", odometry_path);
  const fusion::WheelGeometry geometry = fusion::WheelGeometry::from_rover(rover);
  if (!by_registration) {
    const Trajectory t = fusion::dead_reckoning(rows, geometry);
    write_without_covariance(t, output);
    opts.write_resolved_config(output);
    log_info("dead reckoning over ", rows.size(), " steps written to ", output);
    return kExitOk;
  }

  const std::vector<io::RegistrationRow> regs = io::read_registration_csv(registration_path);
  check_row_motions(regs, rows, geometry, o, io::display_name(registration_path));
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
    // Both files, or an error; never a sidecar of another trajectory (io::write_tum_with_sidecar).
    if (io::write_tum_with_sidecar(t, &cov, output) == io::SidecarOutcome::kDropped) {
      log_warning("the ekf covariance is not written: ",
                  io::is_stdio(output)
                      ? std::string("standard output (-o -) carries no covariance sidecar")
                      : "the output " + output +
                            " is not a regular file, and nothing is written beside it");
    }
    opts.write_resolved_config(output);
    log_info("ekf (", o.meas_mode, ") over ", rows.size(), " steps: ", r.used, " registrations used (", r.partial,
             " in part), ", r.gated, " gated, ", r.degenerate, " degenerate, ", r.not_converged,
             " not converged, ", r.missing, " steps without a row; written to ", output);
    return kExitOk;
  }
  const fusion::RegistrationTrack track = fusion::registration_track(
      rows, regs, geometry, io::display_name(registration_path), o.track);
  write_without_covariance(track.trajectory, output);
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
