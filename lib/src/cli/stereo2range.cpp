#include "roverkit/cli/stereo2range.hpp"

#include <filesystem>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/cli/options.hpp"
#include "roverkit/cli/tool.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/core/ordered_parallel.hpp"
#include "roverkit/core/progress.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/image_io.hpp"
#include "roverkit/io/range_map_io.hpp"

namespace roverkit::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kTool = "stereo2range";

void bind_stereo_options(OptionSet& opts, stereo::StereoOptions& s) {
  stereo::MatcherOptions& m = s.matcher;
  opts.add_choice("mode", &m.mode, {"sgbm", "sgbm_3way", "hh", "hh4"}, "SGBM variant (methods.md §1.3)");
  opts.add("block-size", &m.block_size, "matched block side [px], odd");
  opts.add("num-disparities", &m.num_disparities,
           "disparities searched [px], a multiple of 16 (with a rig, default: enough for level "
           "ground down to the image bottom)");
  opts.add("min-disparity", &m.min_disparity, "smallest disparity searched [px]");
  opts.add("p1", &m.p1, "SGM penalty for +-1 px changes (0: 8 cn block^2)");
  opts.add("p2", &m.p2, "SGM penalty for larger changes (0: 32 cn block^2)");
  opts.add("disp12-max-diff", &m.disp12_max_diff, "SGBM's left-right check [px] (< 0: off)");
  opts.add("pre-filter-cap", &m.pre_filter_cap, "prefilter clip, 1..63");
  opts.add("uniqueness-ratio", &m.uniqueness_ratio, "uniqueness margin [%]");
  opts.add("speckle-window", &m.speckle_window_size, "speckle filter: smallest kept region [px^2] (0: off)");
  opts.add("speckle-range", &m.speckle_range, "speckle filter: connected within this disparity [px]");
  opts.add("lr-check", &m.left_right_check, "explicit left-right check (methods.md §1.4; doubles the time)");
  opts.add("lr-max-diff", &m.lr_max_diff,
           "explicit left-right check and vertical-symmetric tolerance [px]");
  opts.add("vertical-symmetric", &m.vertical_symmetric,
           "also match the pair upside down and average (cancels SGBM's top-down path bias on the "
           "ground; doubles the matching time)");
  opts.add("threads", &m.threads, "OpenCV threads while matching (1: single thread)");
  stereo::RefinementOptions& f = s.refinement;
  opts.add("subpixel-refinement", &f.enabled,
           "refine each disparity by Gauss-Newton on a slanted zero-mean SSD window (past SGBM's "
           "parabola)");
  opts.add("refinement-window", &f.window, "subpixel refinement: window side [px], odd");
  opts.add("refinement-iterations", &f.iterations,
           "subpixel refinement: Gauss-Newton steps at most");
  stereo::RectificationOptions& r = s.rectification;
  opts.add_choice("rectification", &r.method, {"auto", "opencv", "generic"},
                  "rectification (auto: opencv for pinhole rigs, generic for CAHV/CAHVOR)");
  opts.add("alpha", &r.alpha, "opencv rectification: free scaling in [-1, 1] (0: valid pixels only)");
  opts.add("rectify-scale", &r.rectify_scale, "generic rectification: focal = this x the cameras' central focal");
  stereo::RangeOptions& g = s.range;
  opts.add("sigma-disparity", &g.sigma_disparity_px, "disparity precision for the sigma field [px]");
  opts.add("min-valid-disparity", &g.min_disparity_px, "drop points with a smaller disparity [px]");
  opts.add("max-range", &g.max_range_m, "drop points deeper than this [m]");
  opts.add("max-sigma", &g.max_sigma_m, "drop points with a larger range sigma [m]");
  opts.add("min-height", &g.min_height_m, "rover frame: drop points below this height [m]");
  opts.add("max-height", &g.max_height_m, "rover frame: drop points above this height [m]");
  opts.add("voxel", &g.voxel_size_m, "voxel downsampling edge [m] (0: off)");
  opts.add_choice("frame", &g.frame, {"rover", "camera"}, "output frame (camera: the rectified left camera)");
}

/// The points of one pair; exit 1 (ComputationError) when nothing survives the filters.
RangeMap require_points(const stereo::StereoResult& r, const std::string& what) {
  if (r.map.empty()) {
    throw ComputationError("no valid points after matching and filtering", what);
  }
  return r.map;
}

bool up_to_date(const fs::path& map, const std::vector<fs::path>& inputs) {
  std::error_code ec;
  if (!fs::exists(map, ec)) return false;
  const auto t = fs::last_write_time(map, ec);
  for (const fs::path& in : inputs) {
    if (fs::last_write_time(in, ec) > t) return false;
  }
  return true;
}

int run_dataset(const Stereo2RangeOptions& o, const OptionSet& opts, io::CloudFormat format) {
  const io::Dataset d = io::Dataset::open(o.dataset);
  const std::string rig_path = o.rig.empty() ? d.rig_path().string() : o.rig;
  const camera::StereoRig rig = camera::read_stereo_rig(rig_path);
  stereo::RectifiedRig rect = stereo::build_rectification(rig, o.stereo.rectification, rig_path);
  stereo::StereoOptions so = o.stereo;
  if (!opts.given("num-disparities")) so.matcher.num_disparities = stereo::ground_num_disparities(rect);
  log_info("rectification ", rect.method, ": f ", rect.f_px, " px, baseline ", rect.baseline_m,
           " m; ", so.matcher.num_disparities, " disparities");
  const stereo::StereoPipeline pipeline(std::move(rect), so);
  const std::vector<long long> steps = d.frame_steps();
  if (steps.empty()) throw InputError("the dataset has no stereo frames", o.dataset);
  std::error_code ec;
  fs::create_directories(d.dir() / "maps", ec);
  if (ec) throw OutputError("cannot create maps/ (" + ec.message() + ")", (d.dir() / "maps").string());
  ProgressBar progress("maps", steps.size());
  std::size_t made = 0, skipped = 0, empty = 0;
  // Each pair on its own thread, the outcomes taken in step order (the log as with one job).
  enum class Outcome { kSkipped, kMade, kEmpty };
  ordered_parallel(
      steps.size(), o.jobs,
      [&](std::size_t k) {
        const long long step = steps[k];
        const fs::path lp = d.frame_path(step, io::Camera::kLeft),
                       rp = d.frame_path(step, io::Camera::kRight);
        const fs::path out = d.map_path(step);
        if (!o.force && up_to_date(out, {lp, rp, rig_path})) return Outcome::kSkipped;
        const stereo::StereoResult r = pipeline.process(
            io::read_image(lp.string()), io::read_image(rp.string()), lp.string(), rp.string());
        if (r.map.empty()) return Outcome::kEmpty;
        io::write_range_map(r.map, out.string(), format);
        return Outcome::kMade;
      },
      [&](std::size_t k, Outcome outcome) {
        if (outcome == Outcome::kSkipped) ++skipped;
        if (outcome == Outcome::kMade) ++made;
        if (outcome == Outcome::kEmpty) {
          log_warning("step ", steps[k],
                      ": no valid points after matching and filtering; no map written");
          ++empty;
        }
        progress.tick(io::step_stem(steps[k]));
      });
  progress.finish();
  opts.write_resolved_config((d.dir() / "maps").string());
  log_info(made, " maps written, ", skipped, " up to date, ", empty, " empty");
  if (empty > 0) {
    throw ComputationError(std::to_string(empty) + " of " + std::to_string(steps.size()) +
                               " pairs gave no valid points",
                           o.dataset);
  }
  return kExitOk;
}

int run(int argc, char** argv) {
  Stereo2RangeOptions o;
  OptionSet opts(kTool,
                 "Range maps from stereo pairs (methods.md §1): rectify (maps built once per rig), "
                 "match with SGBM,\ntriangulate into the rover frame with a per-point range sigma, "
                 "filter; one pair, a rectified pair, or a dataset.");
  opts.add("rig", &o.rig, "stereo rig YAML (default with --dataset: its rig.yaml)");
  opts.add("left", &o.left, "left image");
  opts.add("right", &o.right, "right image");
  opts.add("output", &o.output, "range map, PCD or PLY ('-': standard output)");
  opts.alias("o", "output");
  opts.add("dataset", &o.dataset, "dataset directory: every pair to maps/NNNNNN.pcd");
  opts.add("disparity", &o.disparity, "also write the disparity map (PFM, +inf invalid; one pair)");
  opts.add_choice("format", &o.format, {"pcd", "pcd-ascii", "ply"}, "range map format");
  opts.add("rectified", &o.rectified, "the pair is already rectified: give --focal and --baseline");
  opts.add("focal", &o.focal, "--rectified: focal length [px]");
  opts.add("baseline", &o.baseline, "--rectified: baseline [m]");
  opts.add("doffs", &o.doffs, "--rectified: disparity offset (Middlebury's doffs) [px]");
  opts.add("force", &o.force, "--dataset: redo maps that are up to date");
  opts.add("jobs", &o.jobs,
           "--dataset: pairs matched at once, 0 for all cores (same maps and log)");
  bind_stereo_options(opts, o.stereo);
  opts.set_example(
      "stereo2range --rig rig.yaml --left frames/000000_left.png --right frames/000000_right.png "
      "-o map.pcd");
  if (!opts.parse(argc, argv)) return kExitOk;
  o.stereo.matcher.check();
  o.stereo.refinement.check();
  o.stereo.rectification.check();
  o.stereo.range.check();
  const io::CloudFormat format = io::parse_cloud_format(o.format);
  if (o.jobs < 0 || o.jobs > 256) throw UsageError("--jobs must be in [0, 256]");

  if (!o.dataset.empty()) {
    if (!o.left.empty() || !o.right.empty() || !o.output.empty() || o.rectified || !o.disparity.empty()) {
      throw UsageError("--dataset writes maps/ itself: no --left, --right, -o, --disparity or --rectified");
    }
    return run_dataset(o, opts, format);
  }
  if (o.left.empty() || o.right.empty() || o.output.empty()) {
    throw UsageError("give --left, --right and -o (or --dataset DIR)");
  }
  const cv::Mat left = io::read_image(o.left);
  const cv::Mat right = io::read_image(o.right);
  stereo::RectifiedRig rect;
  if (o.rectified) {
    if (!o.rig.empty()) throw UsageError("--rectified replaces --rig: give one of them");
    if (opts.given("frame") && o.stereo.range.frame != "camera") {
      throw UsageError("--rectified has no rover frame: use --frame camera");
    }
    o.stereo.range.frame = "camera";  // no rig, so the points stay in the left camera's frame
    rect = stereo::from_rectified(left.size(), o.focal, o.baseline, o.doffs);
  } else {
    if (o.rig.empty()) throw UsageError("give --rig (or --rectified with --focal and --baseline)");
    rect = stereo::build_rectification(camera::read_stereo_rig(o.rig), o.stereo.rectification, o.rig);
    // Enough disparities to see level ground down to the image bottom, unless given.
    if (!opts.given("num-disparities")) o.stereo.matcher.num_disparities = stereo::ground_num_disparities(rect);
  }
  log_info("rectification ", rect.method, ": f ", rect.f_px, " px, centre (", rect.cx_px, ", ",
           rect.cy_px, "), baseline ", rect.baseline_m, " m; ", o.stereo.matcher.num_disparities,
           " disparities");
  const stereo::StereoPipeline pipeline(std::move(rect), o.stereo);
  const stereo::StereoResult r = pipeline.process(left, right, o.left, o.right);
  const RangeMap map = require_points(r, o.left);
  if (!o.disparity.empty()) io::write_pfm(r.disparity, o.disparity);
  io::write_range_map(map, o.output, format);
  opts.write_resolved_config(o.output);
  log_info(map.size(), " points written to ", io::display_name(o.output));
  return kExitOk;
}

}  // namespace

int run_stereo2range(int argc, char** argv) {
  return run_guarded(kTool, [&] { return run(argc, argv); });
}

}  // namespace roverkit::cli
