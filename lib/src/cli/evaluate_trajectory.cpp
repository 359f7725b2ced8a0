#include "roverkit/cli/evaluate_trajectory.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "roverkit/cli/options.hpp"
#include "roverkit/cli/tool.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/evaluation/trajectory_metrics.hpp"
#include "roverkit/evaluation/trajectory_plot.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/trajectory_io.hpp"

namespace roverkit::cli {

namespace {

constexpr const char* kTool = "evaluate-trajectory";

std::vector<double> parse_lengths(const std::string& text) {
  std::vector<double> v;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    double len = 0;
    try {
      len = io::parse_double(item, "--kitti-lengths", "", 0);
    } catch (const InputError& e) {
      throw UsageError(e.message());
    }
    if (!(len > 0)) throw UsageError("--kitti-lengths: lengths must be > 0");
    v.push_back(len);
  }
  if (v.empty()) throw UsageError("--kitti-lengths: give at least one length");
  return v;
}

Trajectory read_trajectory(const std::string& path, const std::string& times,
                           const std::string& format) {
  if (format == "kitti") return io::read_kitti(path, times);
  return io::read_tum(path);  // no times file without kitti: check_options
}


constexpr const char* kSummary =
    "Absolute and relative trajectory error of an estimate against a reference "
    "(TUM text or KITTI poses),\nas the TUM benchmark tools, evo and the KITTI "
    "devkit compute them; report as YAML.";

/// Every option of evaluate-trajectory, bound to the fields of `o` (their in-class values the
/// defaults).
void declare_options(OptionSet& opts, EvaluateTrajectoryOptions& o) {
  opts.add("estimate", &o.estimate, "estimated trajectory");
  opts.add("reference", &o.reference, "reference (ground-truth) trajectory");
  opts.add("output", &o.output, "report YAML ('-': standard output)");
  opts.alias("o", "output");
  opts.add_choice("format", &o.format, {"tum", "kitti"}, "file format of both trajectories");
  opts.add("estimate-times", &o.estimate_times, "KITTI times file of the estimate (else row index)");
  opts.add("reference-times", &o.reference_times, "KITTI times file of the reference (else row index)");
  opts.add("max-difference", &o.max_difference, "association: max |t_ref - t_est| [s]");
  opts.add("offset", &o.offset, "added to estimate timestamps [s]");
  opts.add_choice("align", &o.align, {"none", "first", "first-yaw", "se3", "sim3"},
                  "alignment before the absolute error (se3: Umeyama without scale; first-yaw: the "
                  "first pose's position and yaw only, for planar estimates)");
  opts.add("delta", &o.delta, "RPE: distance between the poses of a pair");
  opts.add_choice("delta-unit", &o.delta_unit, {"frames", "m", "s"}, "RPE: unit of --delta");
  opts.add_choice("rpe-pairs", &o.rpe_pairs, {"all", "consecutive"},
                  "RPE pairs: every pose (TUM fixed delta) or consecutive (evo)");
  opts.add("kitti", &o.kitti, "also compute the KITTI odometry metric");
  opts.add_number_list("kitti-lengths", &o.kitti_lengths,
                       "KITTI metric: segment lengths [m], comma-separated");
  opts.add("plot", &o.plot, "write a PNG plot (a .png file): paths from above, error over time");
  opts.inputs({"estimate", "reference", "estimate-times", "reference-times"});
  opts.add_choice("plot-plane", &o.plot_plane, {"xy", "xz", "yz"}, "plot: the top view's axes");
  opts.add(
      "covariance", &o.covariance,
      "planar covariance sidecar of the estimate, for the NEES (default: <estimate>.cov.csv if "
      "it exists; none: skip)");
  opts.require("estimate");
  opts.require("reference");
  opts.set_example(
      "evaluate-trajectory --estimate KITTI_00_ORB.txt --reference KITTI_00_gt.txt "
      "--format kitti --kitti --delta 10 --delta-unit m -o report.yaml --plot report.png");
}

/// The checks of the parsed options before any file is read: their values, one against
/// another, and on a command line (OptionSet::from_command_line) that the outputs can be
/// written; there, too, the warning about lengths without --kitti (every resolved config
/// holds kitti_lengths).
void check_options(const EvaluateTrajectoryOptions& o, const OptionSet& opts) {
  opts.validate([&] {  // named as the flag, or as the config key with its line
    if (!(o.max_difference > 0)) throw InputError("max_difference must be > 0");
    if (!(o.delta > 0)) throw InputError("delta must be > 0");
    // In frames the step is known before any file is read: a delta that can pair no pose on any
    // trajectory is bad usage (in m and s it depends on the data: a warning once evaluated).
    if (o.delta_unit == "frames" && o.rpe_pairs == "consecutive" &&
        !(o.delta >= 1 && o.delta == std::floor(o.delta)))
      throw InputError("delta must be a whole number >= 1 in frames for consecutive pairs");
    if (o.delta_unit == "frames" && o.rpe_pairs == "all" && !(o.delta > 0.5))
      throw InputError(
          "delta must be > 0.5 in frames (the pose nearest to i + delta is then i itself: no "
          "pair)");
  });
  // The plot is a PNG file (its encoder is chosen by the extension): said before any work.
  opts.validate([&] {
    if (io::is_stdio(o.plot))
      throw InputError("plot: a PNG on standard output is not supported (give a .png file)");
    if (!o.plot.empty() && io::lower_extension(o.plot) != ".png")
      throw InputError("plot must name a .png file, not '" + o.plot + "'");
  });
  // An empty -o names no file ('-' is standard output): bad usage, as for the other tools.
  if (o.output.empty())
    opts.conflict("-o is empty: give a file, or - for standard output", {"output"});
  // Lengths other than the default's: a replayed config holds the default ones whatever --kitti.
  if (opts.from_command_line() && !o.kitti &&
      o.kitti_lengths != EvaluateTrajectoryOptions{}.kitti_lengths)
    log_warning("--kitti-lengths has no effect without --kitti");
  parse_lengths(o.kitti_lengths);
  if (io::is_stdio(o.estimate) && io::is_stdio(o.reference)) {
    opts.conflict("only one of --estimate and --reference can be standard input",
                  {"estimate", "reference"});
  }
  if (opts.from_command_line()) {
    opts.check_output(o.output);
    if (!o.plot.empty()) {
      io::check_output_path(o.plot);
      opts.check_not_an_input(o.plot);
      if (io::same_file(o.plot, o.output) ||
          (!io::is_special_output(o.output) &&
           io::same_file(o.plot, resolved_config_path(o.output).string()))) {
        throw UsageError("--plot names the same file as -o or its resolved config", o.plot);
      }
    }
  }
  if (o.format != "kitti" && (!o.estimate_times.empty() || !o.reference_times.empty())) {
    std::vector<std::string> with = {"format"};  // and the times files given
    if (!o.estimate_times.empty()) with.emplace_back("estimate-times");
    if (!o.reference_times.empty()) with.emplace_back("reference-times");
    opts.conflict("--estimate-times/--reference-times need --format kitti", with);
  }
}

int evaluate(int argc, char** argv) {
  EvaluateTrajectoryOptions o;
  OptionSet opts(kTool, kSummary);
  declare_options(opts, o);
  if (!opts.parse(argc, argv)) return kExitOk;
  check_options(o, opts);

  evaluation::EvaluationOptions eo;
  eo.align = evaluation::parse_alignment_mode(o.align);
  eo.max_difference_s = o.max_difference;
  eo.offset_s = o.offset;
  eo.delta = o.delta;
  eo.delta_unit = evaluation::parse_delta_unit(o.delta_unit);
  eo.rpe_pairs = evaluation::parse_rpe_pairs(o.rpe_pairs);
  eo.kitti = o.kitti;
  eo.kitti_lengths_m = parse_lengths(o.kitti_lengths);

  const Trajectory estimate = read_trajectory(o.estimate, o.estimate_times, o.format);
  const Trajectory reference = read_trajectory(o.reference, o.reference_times, o.format);
  if (estimate.size() < 2) throw InputError("needs at least 2 poses", io::display_name(o.estimate));
  if (reference.size() < 2) throw InputError("needs at least 2 poses", io::display_name(o.reference));
  log_info("read ", estimate.size(), " estimated and ", reference.size(), " reference poses");

  // The estimate's covariance sidecar (fuse-odometry's <output>.cov.csv), for the NEES.
  std::string covariance_path = o.covariance;
  if (covariance_path.empty() && !io::is_stdio(o.estimate)) {
    const std::filesystem::path side = io::covariance_sidecar_path(o.estimate);
    if (std::filesystem::exists(side)) covariance_path = side.string();
  }
  const bool with_covariance = !covariance_path.empty() && covariance_path != "none";
  std::vector<Eigen::Matrix3d> covariance;
  if (with_covariance) {
    for (const io::PlanarCovarianceRow& r : io::read_planar_covariance(covariance_path))
      covariance.push_back(r.covariance);
    if (covariance.size() != estimate.size()) {
      throw InputError(std::to_string(covariance.size()) + " covariance rows for " +
                           std::to_string(estimate.size()) + " estimated poses",
                       io::display_name(covariance_path));
    }
    log_info("covariance for the NEES from ", covariance_path);
  }
  const evaluation::EvaluationReport report = evaluation::evaluate_trajectory(
      estimate, reference, eo, with_covariance ? &covariance : nullptr);
  log_info("matched ", report.matched, " poses; ATE rmse ", report.ate.rmse, " m");
  if (report.matched < std::min(estimate.size(), reference.size()) / 2) {
    log_warning("only ", report.matched, " of ", estimate.size(),
                " estimated poses matched a reference pose");
  }
  if (report.kitti && report.kitti->segments == 0) {
    log_warning("--kitti: no segment of the lengths asked for fits in the reference path (",
                report.reference_length_m, " m): its figures are .nan in the report");
  }
  if (report.rpe_pair_count == 0) {
    log_warning("--delta ", o.delta, " ", o.delta_unit, " (--rpe-pairs ", o.rpe_pairs,
                ") forms no RPE pair among the ", report.matched,
                " matched poses: its figures are .nan in the report (pair_count: 0)");
  }
  const std::string yaml = evaluation::report_yaml(report, eo);
  if (!o.plot.empty()) {
    evaluation::PlotOptions po;
    po.plane = o.plot_plane;
    evaluation::write_trajectory_plot(report, po, o.plot);
  }
  io::write_text_output(o.output, [&](std::ostream& out) { out << yaml; });
  opts.write_resolved_config(o.output);
  return kExitOk;
}

}  // namespace

int run_evaluate_trajectory(int argc, char** argv) {
  return run_guarded(kTool, [&] { return evaluate(argc, argv); });
}

void check_evaluate_trajectory_config(const std::string& text, const std::string& file) {
  EvaluateTrajectoryOptions o;
  OptionSet opts(kTool, kSummary);
  declare_options(opts, o);
  opts.check_config(text, file, [&] { check_options(o, opts); });
}

}  // namespace roverkit::cli
