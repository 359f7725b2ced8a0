#include "roverkit/cli/register.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <utility>
#include <vector>

#include "roverkit/cli/options.hpp"
#include "roverkit/cli/tool.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/core/ordered_parallel.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/core/progress.hpp"
#include "roverkit/fusion/wheel_odometry.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/io/registration_csv.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/transform_yaml.hpp"
#include "roverkit/registration/icp.hpp"
#include "roverkit/registration/prepared_map.hpp"
#include "roverkit/registration/robust_kernel.hpp"
#include "roverkit/sim/rover_config.hpp"

namespace roverkit::cli {
namespace {

constexpr const char* kTool = "register";

Eigen::Isometry3d parse_xyzrpy(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      v.push_back(io::parse_double(item, "--init-xyzrpy", "", 0));
    } catch (const InputError& e) {
      throw UsageError(e.message());
    }
  }
  if (v.size() != 6) throw UsageError("--init-xyzrpy takes x,y,z,roll,pitch,yaw (m, rad)");
  Vector6d x;
  for (int i = 0; i < 6; ++i) x[i] = v[static_cast<std::size_t>(i)];
  return pose_from_xyzrpy(x);
}

io::TransformRecord to_record(const registration::RegistrationResult& r, const std::string& mode) {
  io::TransformRecord rec;
  rec.to_frame = "fixed";
  rec.from_frame = "moving";
  rec.T = r.T_fixed_moving;
  if (r.has_covariance) rec.covariance = r.covariance.xyzrpy;
  rec.diagnostics = {{"mode", mode},
                     {"rmse_m", io::format_double(r.rmse_m)},
                     {"inliers", std::to_string(r.inliers)},
                     {"iterations", std::to_string(r.iterations)},
                     {"total_iterations", std::to_string(r.total_iterations)},
                     {"levels", std::to_string(r.levels)},
                     {"converged", r.converged ? "true" : "false"}};
  if (!r.failure.empty()) rec.diagnostics.emplace_back("failure", r.failure);
  if (r.has_covariance) {
    rec.diagnostics.emplace_back("degenerate", r.degenerate ? "true" : "false");
    rec.diagnostics.emplace_back("eigen_ratio", io::format_double(r.covariance.eigen_ratio));
    rec.diagnostics.emplace_back(
        "weak_directions", r.covariance.weak_directions.empty() ? "none" : r.covariance.weak_directions);
  }
  rec.diagnostics.emplace_back("fixed_points", std::to_string(r.fixed_points));
  rec.diagnostics.emplace_back("moving_points", std::to_string(r.moving_points));
  rec.diagnostics.emplace_back("time_s", io::format_double(r.seconds));
  return rec;
}

/// Map-level input errors name the map's file (the library knows only "fixed" or "moving").
template <typename Fn>
auto naming_maps(const std::string& fixed_file, const std::string& moving_file, Fn&& fn) {
  try {
    return fn();
  } catch (const registration::MapInputError& e) {
    throw InputError(e.message(), e.map() == registration::MapInputError::Map::kFixed
                                      ? fixed_file
                                      : moving_file);
  }
}

/// Says what the registration left out of a map beyond NaNs and the range limits.
void log_dropped(const std::string& file, std::size_t far, std::size_t duplicates) {
  if (far > 0)
    log_warning(file, ": ", far,
                " far outlier point(s) dropped (over 1000x the map's median radius)");
  if (duplicates > 0) log_info(file, ": ", duplicates, " exact duplicate point(s) dropped");
}

/// The --init file's T_fixed_moving (design.md: `T_a_b` maps frame b into frame a). A file of
/// T_moving_fixed (another registration's, the other way round) is inverted; any other pair of
/// frames is not a guess of this registration.
/// One --verbose line per pyramid level, coarsest first: what each did (for tuning the pyramid,
/// the gates and the stops).
void log_levels(const registration::RegistrationResult& r) {
  const std::size_t n = r.level_reports.size();
  for (std::size_t k = 0; k < n; ++k) {
    const registration::LevelReport& l = r.level_reports[k];
    log_info("level ", n - 1 - k, l.widened ? " (widened)" : "", ": voxel ", l.voxel_m * 1e3,
             " mm, gate ", l.gate_m * 1e3, " mm, ", l.fixed_points, " / ", l.moving_points,
             " points, ", l.steps, l.steps == 1 ? " step" : " steps",
             l.plane_steps > 0 && l.plane_steps < l.steps
                 ? " (" + std::to_string(l.plane_steps) + " point-to-plane)"
                 : std::string(),
             l.settled ? "" : " (not settled)", ", ", l.pairs, " pairs, moved ", l.moved_m * 1e3,
             " mm, ", l.seconds * 1e3, " ms");
  }
}

Eigen::Isometry3d initial_guess(const std::string& path) {
  const io::TransformRecord r = io::read_transform_yaml(path);  // rigid, or InputError
  if (r.to_frame == "fixed" && r.from_frame == "moving") return r.T;
  if (r.to_frame == "moving" && r.from_frame == "fixed") {
    log_info(path, ": T_moving_fixed, inverted to T_fixed_moving");
    return r.T.inverse();
  }
  throw InputError(
      "the initial guess must be T_fixed_moving (or T_moving_fixed, inverted), not T_" +
          r.to_frame + "_" + r.from_frame,
      path);
}

/// Each map onto the previous one, and with pairs_back > 1 onto the ones before it too (from = j
/// fixed, to = k moving: T_j_k directly, methods.md §2.1), the initial guess from the wheel
/// odometry between the two steps (§2.3 item 7).
int run_dataset(const RegisterOptions& o, const registration::RegistrationOptions& ro,
                const OptionSet& opts) {
  const io::Dataset d = io::Dataset::open(o.dataset);
  opts.check_output(o.output.empty() ? d.registration_path().string() : o.output,
                    d.recorded_files());  // before work
  std::vector<long long> steps = d.map_steps();
  const std::string rover_path = o.rover.empty() ? d.rover_path().string() : o.rover;
  const fusion::WheelGeometry geometry = fusion::WheelGeometry::from_rover(sim::read_rover_config(rover_path));
  const std::vector<io::OdometryRow> odo = io::read_odometry_csv(d.odometry_path().string());
  // A map of a step the odometry does not have (a stray file) has no guess and no place in the
  // track: said and left out, as stereo2range leaves out frames of no step.
  steps.erase(std::remove_if(steps.begin(), steps.end(),
                             [&](long long step) {
                               const bool known = std::any_of(
                                   odo.begin(), odo.end(),
                                   [&](const io::OdometryRow& r) { return r.step == step; });
                               if (!known)
                                 log_warning(d.map_path(step).string(),
                                             ": no odometry row for step ", step, ": left out");
                               return !known;
                             }),
              steps.end());
  if (steps.size() < 2)
    throw InputError("the dataset needs at least two range maps (run stereo2range --dataset)",
                     o.dataset);
  // A step without a map of its own (stereo2range failed or was not run there) is said: between
  // the first and the last map its neighbours are registered to each other.
  for (const io::OdometryRow& r : odo) {
    if (std::binary_search(steps.begin(), steps.end(), r.step)) continue;
    if (r.step > steps.front() && r.step < steps.back()) {
      log_warning("step ", r.step, " has no range map (", d.map_path(r.step).string(),
                  "): the maps around it are registered to each other");
    } else {
      log_warning("step ", r.step, " has no range map (", d.map_path(r.step).string(),
                  "): it is before the first map or after the last, and has no row");
    }
  }
  const auto odometry_of = [&](long long step) -> const io::OdometryRow& {
    for (const io::OdometryRow& r : odo)
      if (r.step == step) return r;
    throw InputError("no odometry row for step " + std::to_string(step), d.odometry_path().string());
  };
  // One pair from the odometry guess between its two steps; what it logs is returned, so that
  // the log keeps the rows' order whatever the number of jobs.
  struct PairOutcome {
    io::RegistrationRow row;
    std::size_t chosen = 0;  // the guess kept (register_best_of)
    std::string failure;     // why it did not converge
    std::size_t fixed_far = 0, fixed_duplicates = 0, moving_far = 0, moving_duplicates = 0;
  };
  const auto register_pair = [&](const registration::PreparedMap& fixed, long long from,
                                 const registration::PreparedMap& moving, long long to) {
    const io::OdometryRow& a = odometry_of(from);
    const io::OdometryRow& b = odometry_of(to);
    const fusion::PlanarState delta =
        fusion::propagate_arc({}, b.left_rad - a.left_rad, b.right_rad - a.right_rad, geometry);
    // A turn's odometry is off by the track factor and the slip (soft soil: by a quarter), so
    // turns are also tried from 0.75x and 1.25x the odometry's heading change.
    std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> guesses = {
        fusion::planar_to_pose(delta)};
    if (o.turn_guesses_above_deg > 0.0 && std::abs(delta.phi_rad) > deg_to_rad(o.turn_guesses_above_deg)) {
      for (const double f : {0.75, 1.25}) {
        fusion::PlanarState guess = delta;
        guess.phi_rad = delta.phi_rad * f;
        guesses.push_back(fusion::planar_to_pose(guess));
      }
    }
    PairOutcome out;
    const registration::RegistrationResult r =
        naming_maps(d.map_path(from).string(), d.map_path(to).string(), [&] {
          try {
            return registration::register_best_of(fixed, moving, guesses, ro, &out.chosen);
          } catch (const registration::OverlapError& e) {
            // The odometry's guess left the maps without overlap: a pair that failed (its row
            // written, converged 0, the guess as its delta), not bad input of the dataset.
            registration::RegistrationResult failed;
            failed.T_fixed_moving = guesses.front();
            failed.failure = e.message();
            return failed;
          }
        });
    out.fixed_far = r.fixed_far_points;
    out.fixed_duplicates = r.fixed_duplicate_points;
    out.moving_far = r.moving_far_points;
    out.moving_duplicates = r.moving_duplicate_points;
    io::RegistrationRow& row = out.row;
    row.from = from;
    row.to = to;
    row.delta = xyzrpy_from_pose(r.T_fixed_moving);
    row.rmse_m = r.rmse_m;
    row.inliers = static_cast<long long>(r.inliers);
    row.iterations = r.iterations;
    row.converged = r.converged;
    row.degenerate = r.degenerate;  // the paper mode has no test: 0 there
    if (r.has_covariance) row.covariance = r.covariance.xyzrpy;
    out.failure = r.failure;
    return out;
  };
  // The pairs in row order (by the moving map, then from the oldest fixed one).
  const std::size_t back = static_cast<std::size_t>(o.pairs_back);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // (fixed, moving) indices into steps
  for (std::size_t i = 1; i < steps.size(); ++i)
    for (std::size_t j = i > back ? i - back : 0; j < i; ++j) pairs.emplace_back(j, i);
  // Maps are read and prepared once (registration::PreparedMap: the pyramid's clouds, and the
  // fans of a fixed map, serve all its pairs) and dropped when no pair still to start needs them:
  // pairs start in row order, so once pair (j, i) starts no later one needs a map before
  // i - back. A map two pairs ask for at once may be read twice; either copy serves.
  std::mutex maps_mutex;
  std::map<std::size_t, std::shared_ptr<const registration::PreparedMap>> maps;
  const auto map_for = [&](std::size_t k, std::size_t moving) {
    {
      std::lock_guard<std::mutex> lock(maps_mutex);
      maps.erase(maps.begin(), maps.lower_bound(moving > back ? moving - back : 0));
      const auto found = maps.find(k);
      if (found != maps.end()) return found->second;
    }
    const std::string path = d.map_path(steps[k]).string();
    std::shared_ptr<const registration::PreparedMap> prepared;
    try {
      prepared = std::make_shared<const registration::PreparedMap>(
          std::make_shared<const RangeMap>(io::read_range_map(path)), ro);
    } catch (const InputError& e) {
      if (!e.file().empty()) throw;
      throw InputError(e.message(), path);  // what preparing the map found wrong with it
    }
    std::lock_guard<std::mutex> lock(maps_mutex);
    return maps.emplace(k, std::move(prepared)).first->second;
  };

  std::vector<io::RegistrationRow> rows;
  rows.reserve(pairs.size());
  ProgressBar progress("pairs", steps.size() - 1);
  // The step without a converged row onto any earlier map is a failure (its motion is unmeasured);
  // a row from further back that does not converge is written (converged 0) and only logged.
  std::size_t failed = 0, degenerate = 0;
  bool measured = false;  // the current moving map has a converged row
  ordered_parallel(
      pairs.size(), o.jobs,
      [&](std::size_t t) {
        const auto [j, i] = pairs[t];
        const auto moving = map_for(i, i);
        const auto fixed = map_for(j, i);
        return register_pair(*fixed, steps[j], *moving, steps[i]);
      },
      [&](std::size_t t, PairOutcome&& p) {
        const io::RegistrationRow& row = p.row;
        // What each map lost, once: the first map as the first pair's fixed one, every other
        // as the moving map of its first pair.
        if (t == 0) log_dropped(d.map_path(row.from).string(), p.fixed_far, p.fixed_duplicates);
        if (t == 0 || pairs[t - 1].second != pairs[t].second)
          log_dropped(d.map_path(row.to).string(), p.moving_far, p.moving_duplicates);
        if (p.chosen != 0)
          log_info("pair ", row.from, " -> ", row.to, ": kept the guess with the turn x",
                   p.chosen == 1 ? "0.75" : "1.25");
        if (!row.converged)
          log_warning("pair ", row.from, " -> ", row.to, ": not converged (", p.failure, ")");
        measured = measured || row.converged;
        degenerate += row.degenerate ? 1 : 0;
        rows.push_back(std::move(p.row));
        const bool last_of_step = t + 1 == pairs.size() || pairs[t + 1].second != pairs[t].second;
        if (last_of_step) {
          failed += measured ? 0 : 1;
          measured = false;
          progress.tick(io::step_stem(steps[pairs[t].second]));
        }
      });
  progress.finish();
  if (degenerate > 0)
    log_info(degenerate, " of ", rows.size(), " pairs degenerate (flagged; the fusion uses odometry there)");
  const std::string out = o.output.empty() ? d.registration_path().string() : o.output;
  io::write_registration_csv(rows, out);
  opts.write_resolved_config(out);
  if (failed > 0) {
    throw ComputationError(
        std::to_string(failed) + " of " + std::to_string(steps.size() - 1) +
            (back == 1 ? " registrations did not converge (rows written, converged 0)"
                       : " maps registered onto no earlier map (rows written, converged 0)"),
        out);
  }
  return kExitOk;
}

constexpr const char* kSummary =
    "Registers a moving range map onto a fixed one and writes T_fixed_moving with its "
    "covariance (methods.md §2),\nor each map of a dataset onto the previous one "
    "(registration.csv). Modes: default (pyramid, robust\nweights, point-to-plane, "
    "covariance, degeneracy test; §2.3-2.4) and paper (the paper's ICP/IPM hybrid, "
    "§2.1).";

/// Every option of register, bound to the fields of `o` (their in-class values the defaults).
void declare_options(OptionSet& opts, RegisterOptions& o) {
  registration::RegistrationOptions& ro = o.registration;
  opts.add("fixed", &o.fixed, "fixed range map (PCD or PLY)");
  opts.add("moving", &o.moving, "moving range map (PCD or PLY)");
  opts.add("init", &o.init, "initial T_fixed_moving (transform YAML)");
  opts.add_number_list("init-xyzrpy", &o.init_xyzrpy,
                       "initial T_fixed_moving as x,y,z,roll,pitch,yaw (m, rad)");
  opts.add("output", &o.output, "transform YAML ('-': standard output), or registration.csv with --dataset");
  opts.add("aligned", &o.aligned,
           "also write the moving map moved into the fixed frame by the result, with its sensor "
           "pose (binary PCD; PLY for a .ply name), also when it does not converge");
  opts.alias("o", "output");
  opts.add("dataset", &o.dataset, "dataset directory: maps/ pairwise to registration.csv");
  opts.add("rover", &o.rover, "--dataset: rover YAML for the odometry guess (default: dataset.yaml's)");
  opts.inputs({"fixed", "moving", "init", "rover"});
  opts.add("turn-guesses-above-deg", &o.turn_guesses_above_deg,
           "--dataset: turns over this are also tried from 0.75x and 1.25x the odometry's [deg]; 0: off");
  opts.add("pairs-back", &o.pairs_back,
           "--dataset: register each map onto the maps up to this many steps back (1: the previous "
           "only)");
  opts.add("jobs", &o.jobs,
           "--dataset: pairs registered at once, 0 for all cores (same rows and log)");
  opts.add_choice("mode", &ro.mode, {"default", "paper"}, "default (methods.md §2.3) or the paper's algorithm (§2.1)");
  opts.add_choice("solver", &ro.solver, {"point_to_plane", "dual_quaternion"}, "step at the finest level");
  opts.add_choice("coarse-solver", &ro.coarse_solver,
                  {"point_to_plane", "dual_quaternion", "hybrid"},
                  "step above the finest level (hybrid: Walker's until a level settles, then "
                  "point-to-plane)");
  opts.add_choice("robust", &ro.robust, registration::robust_kernel_names(), "robust weights (methods.md §2.3 item 2)");
  opts.add_choice(
      "normals", &ro.normals, {"point", "face", "blended"},
      "residual direction: PCA normal of the nearest fixed point, the face's, or the fixed and "
      "moving points' normals blended by their sigma (docs/registration.md, 18 Dec 2026)");
  opts.add("normal-neighbours", &ro.normal_neighbours, "neighbours whose PCA gives a fixed point's normal");
  opts.add("initial-error-m", &ro.initial_error_m, "largest initial translation error to recover from [m]");
  opts.add("initial-error-deg", &ro.initial_error_deg, "largest initial rotation error to recover from [deg]");
  opts.add("max-levels", &ro.max_levels, "coarse pyramid levels above the finest at most");
  opts.add("first-coarse-factor", &ro.first_coarse_factor,
           "voxel of the first level above the finest, x the finest spacing (the rest double)");
  opts.add("gate-factor", &ro.gate_factor, "gate of each level as a multiple of its voxel size");
  opts.add("stop-factor", &ro.stop_factor, "stop when the increment moves points by less than this x the spacing");
  opts.add("voxel", &ro.voxel_m, "voxel size of the finest level, 0 for the input points [m]");
  opts.add("min-range", &ro.min_range_m, "drop points closer than this to the sensor origin, e.g. (0,0,0) returns [m]");
  opts.add("max-range", &ro.max_range_m,
           "drop points farther than this from the map origin, 0 for no limit [m]");
  opts.add("noise", &ro.noise_m, "floor of the robust scale, 0 for automatic [m]");
  opts.add("min-inlier-fraction", &ro.min_inlier_fraction, "converged needs this fraction of the moving points as inliers");
  opts.add("min-inliers", &ro.min_inliers, "... and at least this many");
  opts.add("reject-boundary", &ro.reject_boundary, "drop pairs beyond the fixed scan's boundary");
  opts.add("boundary-margin", &ro.boundary_margin,
           "with --reject-boundary, also drop pairs one ring inside the boundary");
  opts.add("weak-step-ratio", &ro.weak_step_ratio, "step directions weaker than this x the strongest are frozen");
  opts.add(
      "threads", &ro.threads,
      "threads inside one registration (surface fans, matching), 0 for all cores (same result)");
  opts.add("covariance-scale", &ro.covariance.covariance_scale, "multiplies the covariance (methods.md §2.4)");
  opts.add("degeneracy-ratio", &ro.covariance.degeneracy_ratio, "degenerate below this eigenvalue ratio");
  opts.add("degeneracy-scale", &ro.degeneracy_scale_m, "surface scale of the degeneracy test's normals, 0 for the finest level [m]");
  opts.add("gate", &ro.gate_m, "paper mode: pairs farther apart than this are dropped (d_max) [m]");
  opts.add("max-iterations", &ro.max_iterations, "iterations before giving up (default mode: per level)");
  opts.add("stop-rotation-deg", &ro.stop_rotation_deg, "paper mode: stop when the increment's rotation is under this [deg]");
  opts.add("stop-translation-m", &ro.stop_translation_m, "paper mode: ... and its translation under this [m]");
  opts.add("relative-stop", &ro.relative_stop, "paper mode: stop thresholds relative to the point spacing (methods.md §2.3)");
  opts.set_example("register --fixed maps/000000.pcd --moving maps/000001.pcd -o T.yaml");
}

/// The checks of the parsed options before any file is read: their values, one against
/// another, and on a command line (OptionSet::from_command_line) that the inputs are given and
/// the output can be written. run_dataset checks its output once the dataset is open.
void check_options(const RegisterOptions& o, const OptionSet& opts) {
  opts.validate([&] { o.registration.check(); });
  opts.validate([&] {  // named as the flag, or as the config key with its line
    if (!(o.pairs_back >= 1 && o.pairs_back <= 16))
      throw InputError("pairs_back must be in [1, 16]");
    if (!(o.turn_guesses_above_deg >= 0.0 && o.turn_guesses_above_deg <= 360.0))
      throw InputError("turn_guesses_above_deg must be in [0, 360] (0: off)");
    if (!(o.jobs >= 0 && o.jobs <= 256)) throw InputError("jobs must be in [0, 256]");
  });
  if (!o.dataset.empty()) {
    std::vector<std::string> with = {"dataset"};  // and the single-pair inputs given
    for (const auto& [name, value] :
         {std::pair{"fixed", &o.fixed}, std::pair{"moving", &o.moving}, std::pair{"init", &o.init},
          std::pair{"init-xyzrpy", &o.init_xyzrpy}, std::pair{"aligned", &o.aligned}}) {
      if (!value->empty()) with.emplace_back(name);
    }
    if (with.size() > 1)
      opts.conflict("--dataset registers its own maps: no --fixed, --moving, --init or --aligned",
                    with);
    return;
  }
  if (opts.from_command_line()) {
    if (o.fixed.empty() || o.moving.empty() || o.output.empty()) {
      throw UsageError("give --fixed, --moving and -o (or --dataset DIR)");
    }
    opts.check_output(o.output);
    opts.check_second_output("aligned", o.aligned, o.output);
  }
  if (io::is_stdio(o.output) && io::is_stdio(o.aligned)) {
    opts.conflict("-o - and --aligned - would both go to standard output: give one a file",
                  {"output", "aligned"});
  }
  if (!o.init.empty() && !o.init_xyzrpy.empty())
    opts.conflict("give --init or --init-xyzrpy, not both", {"init", "init-xyzrpy"});
  if (!o.init_xyzrpy.empty()) parse_xyzrpy(o.init_xyzrpy);  // six numbers
}

int run(int argc, char** argv) {
  RegisterOptions o;
  OptionSet opts(kTool, kSummary);
  declare_options(opts, o);
  if (!opts.parse(argc, argv)) return kExitOk;
  check_options(o, opts);
  const registration::RegistrationOptions& ro = o.registration;
  if (!o.dataset.empty()) return run_dataset(o, ro, opts);
  Eigen::Isometry3d T_init = Eigen::Isometry3d::Identity();
  if (!o.init.empty()) T_init = initial_guess(o.init);
  if (!o.init_xyzrpy.empty()) T_init = parse_xyzrpy(o.init_xyzrpy);
  const RangeMap fixed = io::read_range_map(o.fixed);
  const RangeMap moving = io::read_range_map(o.moving);
  if (fixed.empty()) throw InputError("no finite points", o.fixed);
  if (moving.empty()) throw InputError("no finite points", o.moving);
  const registration::RegistrationResult r = naming_maps(
      o.fixed, o.moving, [&] { return registration::register_maps(fixed, moving, T_init, ro); });
  log_dropped(o.fixed, r.fixed_far_points, r.fixed_duplicate_points);
  log_dropped(o.moving, r.moving_far_points, r.moving_duplicate_points);
  if (!o.aligned.empty()) {  // first: the larger file, and nothing else written if it fails
    const bool ply = !io::is_stdio(o.aligned) && io::lower_extension(o.aligned) == ".ply";
    io::write_range_map(moving.transformed(r.T_fixed_moving), o.aligned,
                        ply ? io::CloudFormat::kPly : io::CloudFormat::kPcdBinary);
  }
  io::write_transform_yaml(to_record(r, ro.mode), o.output);
  opts.write_resolved_config(o.output);
  log_info("rmse ", r.rmse_m, " m, ", r.inliers, " inliers, ", r.iterations, " iterations (",
           r.total_iterations, " over ", r.levels, " levels), ", r.converged ? "converged" : "NOT converged",
           r.degenerate ? ", DEGENERATE along " + r.covariance.weak_directions : std::string(), ", ", r.seconds, " s");
  log_levels(r);
  if (!r.converged) {
    throw ComputationError("registration did not converge: " + r.failure + " (diagnostics written, converged: false)",
                           o.output);
  }
  return kExitOk;
}

}  // namespace

int run_register(int argc, char** argv) {
  return run_guarded(kTool, [&] { return run(argc, argv); });
}

void check_register_config(const std::string& text, const std::string& file) {
  RegisterOptions o;
  OptionSet opts(kTool, kSummary);
  declare_options(opts, o);
  opts.check_config(text, file, [&] { check_options(o, opts); });
}

}  // namespace roverkit::cli
