#include "roverkit/cli/stereo2range.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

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
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/pcd_header.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/yaml.hpp"
#include "roverkit/stereo/matcher.hpp"
#include "roverkit/stereo/triangulation.hpp"

namespace roverkit::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kTool = "stereo2range";

void bind_stereo_options(OptionSet& opts, stereo::StereoOptions& s) {
  stereo::MatcherOptions& m = s.matcher;
  opts.add_choice("mode", &m.mode, {"sgbm", "sgbm_3way", "hh", "hh4"}, "SGBM variant (methods.md §1.3)");
  opts.add("block-size", &m.block_size, "matched block side [px], odd, 1..31");
  opts.add("num-disparities", &m.num_disparities,
           "disparities searched [px], a multiple of 16 (with a rig, default: enough for level "
           "ground down to the image bottom)");
  opts.add("min-disparity", &m.min_disparity, "smallest disparity searched [px]");
  opts.add("p1", &m.p1, "SGM penalty for +-1 px changes (0: 8 cn block^2)");
  opts.add("p2", &m.p2, "SGM penalty for larger changes (0: 32 cn block^2)");
  opts.add("disp12-max-diff", &m.disp12_max_diff,
           "SGBM's left-right check [px], 1..4096 (OpenCV's SGBM cannot turn it off)");
  opts.add("pre-filter-cap", &m.pre_filter_cap, "prefilter clip, 15..63");
  opts.add("uniqueness-ratio", &m.uniqueness_ratio, "uniqueness margin [%], 0..100 (0: off)");
  opts.add("speckle-window", &m.speckle_window_size, "speckle filter: smallest kept region [px^2] (0: off)");
  opts.add("speckle-range", &m.speckle_range,
           "speckle filter: connected within this disparity [px], 0..64");
  opts.add("lr-check", &m.left_right_check, "explicit left-right check (methods.md §1.4; doubles the time)");
  opts.add("lr-max-diff", &m.lr_max_diff,
           "explicit left-right check and vertical-symmetric tolerance [px]");
  opts.add("vertical-symmetric", &m.vertical_symmetric,
           "also match the pair upside down and average (cancels SGBM's top-down path bias on the "
           "ground; doubles the matching time)");
  opts.add("match-left-band", &m.match_left_band,
           "also match the left columns SGBM leaves out (under min + num disparities), on images "
           "padded on the left; keeps the band's points the right camera sees");
  opts.add("threads", &m.threads,
           "OpenCV threads while matching (1: single thread, 0: OpenCV's default)");
  stereo::RefinementOptions& f = s.refinement;
  opts.add("subpixel-refinement", &f.enabled,
           "refine each disparity by Gauss-Newton on a slanted zero-mean SSD window (past SGBM's "
           "parabola)");
  opts.add("refinement-window", &f.window, "subpixel refinement: window side [px], odd, 3..31");
  opts.add("refinement-iterations", &f.iterations,
           "subpixel refinement: Gauss-Newton steps at most, 1..20");
  stereo::RectificationOptions& r = s.rectification;
  opts.add_choice("rectification", &r.method, {"auto", "opencv", "generic"},
                  "rectification (auto: opencv for pinhole rigs, generic for CAHV/CAHVOR)");
  opts.add("alpha", &r.alpha, "opencv rectification: free scaling in [-1, 1] (0: valid pixels only)");
  opts.add("rectify-scale", &r.rectify_scale,
           "generic rectification: focal = this x the cameras' central focal, in (0, 2]");
  stereo::RangeOptions& g = s.range;
  opts.add("sigma-disparity", &g.sigma_disparity_px, "disparity precision for the sigma field [px]");
  opts.add("min-valid-disparity", &g.min_disparity_px, "drop points with a smaller disparity [px]");
  opts.add("max-range", &g.max_range_m, "drop points deeper than this [m]");
  opts.add("max-sigma", &g.max_sigma_m, "drop points with a larger range sigma [m]");
  opts.add("min-height", &g.min_height_m, "rover frame: drop points below this height [m]");
  opts.add("max-height", &g.max_height_m, "rover frame: drop points above this height [m]");
  opts.add("voxel", &g.voxel_size_m,
           "voxel downsampling edge [m] (0: off; too small for the map's extent is an error)");
  opts.add_choice("frame", &g.frame, {"rover", "camera"}, "output frame (camera: the rectified left camera)");
}

// The option (config key) bound to each field of the stereo options structs, as
// bind_stereo_options binds them. Their check() messages start with the field ("voxel_size_m
// must be >= 0", "'block_size' must be odd"); OptionSet::validate names the option as the user
// gave it (the flag, or the config key with file:line) when the message starts with its key.
struct FieldKey {
  const char* field;
  const char* key;
};
constexpr FieldKey kMatcherKeys[] = {
    {"mode", "mode"},
    {"block_size", "block_size"},
    {"p1", "p1"},
    {"p2", "p2"},
    {"min_disparity", "min_disparity"},
    {"num_disparities", "num_disparities"},
    {"disp12_max_diff", "disp12_max_diff"},
    {"pre_filter_cap", "pre_filter_cap"},
    {"uniqueness_ratio", "uniqueness_ratio"},
    {"speckle_window_size", "speckle_window"},
    {"speckle_range", "speckle_range"},
    {"left_right_check", "lr_check"},
    {"lr_max_diff", "lr_max_diff"},
    {"vertical_symmetric", "vertical_symmetric"},
    {"match_left_band", "match_left_band"},
    {"threads", "threads"},
};
constexpr FieldKey kRefinementKeys[] = {
    {"enabled", "subpixel_refinement"},
    {"window", "refinement_window"},
    {"iterations", "refinement_iterations"},
};
constexpr FieldKey kRectificationKeys[] = {
    {"method", "rectification"},
    {"alpha", "alpha"},
    {"rectify_scale", "rectify_scale"},
};
constexpr FieldKey kRangeKeys[] = {
    {"sigma_disparity_px", "sigma_disparity"},
    {"min_disparity_px", "min_valid_disparity"},
    {"max_range_m", "max_range"},
    {"max_sigma_m", "max_sigma"},
    {"min_height_m", "min_height"},
    {"max_height_m", "max_height"},
    {"voxel_size_m", "voxel"},
    {"frame", "frame"},
};
constexpr FieldKey kRectifiedKeys[] = {
    // stereo::from_rectified's parameters
    {"f_px", "focal"},
    {"baseline_m", "baseline"},
    {"doffs_px", "doffs"},
};

/// Runs an options struct's check(), its message's leading field (quoted or not) turned into
/// the option's key: "voxel_size_m must be >= 0" -> "voxel must be >= 0".
template <std::size_t N>
void check_by_key(const std::function<void()>& check, const FieldKey (&keys)[N]) {
  try {
    check();
  } catch (const InputError& e) {
    if (!e.file().empty()) throw;
    const std::string& m = e.message();
    const std::size_t begin = !m.empty() && m[0] == '\'' ? 1 : 0;
    std::size_t end = begin;
    while (end < m.size() && (std::isalnum(static_cast<unsigned char>(m[end])) || m[end] == '_'))
      ++end;
    const std::string field = m.substr(begin, end - begin);
    if (begin == 1) {
      if (end >= m.size() || m[end] != '\'') throw;
      ++end;
    }
    for (const FieldKey& k : keys) {
      if (field == k.field) throw InputError(k.key + m.substr(end));
    }
    throw;
  }
}

/// SGBM needs p2 > p1 once a 0 is resolved for the images' channels (channels 0: not known yet,
/// so only when both are set). Named after the penalty the user set, p1 when both are: validate
/// blames the first option, in declaration order, whose default passes.
void check_penalties(const stereo::MatcherOptions& m, int channels) {
  if (m.p1 < 0 || m.p2 < 0) return;  // check() refuses them
  if (channels == 0 && (m.p1 == 0 || m.p2 == 0)) return;
  const int p1 = m.resolved_p1(channels), p2 = m.resolved_p2(channels);
  if (p2 > p1) return;
  if (m.p1 > 0) {
    throw InputError("p1 must be less than the penalty for larger disparity changes, " +
                     std::to_string(p2) +
                     (m.p2 == 0 ? " (its default for these images, 32·channels·block size²)" : ""));
  }
  throw InputError("p2 must be greater than the penalty for +-1 px disparity changes, " +
                   std::to_string(p1) + " (its default for these images, 8·channels·block size²)");
}

/// The stereo options' checks, each failure starting with the key of the option it is about.
/// The checks across two options come first, worded after the one moved from its default.
void check_stereo_options(const stereo::StereoOptions& s) {
  check_penalties(s.matcher, 0);
  const stereo::RangeOptions& g = s.range;
  if (!(g.min_height_m < g.max_height_m)) {
    if (g.min_height_m != stereo::RangeOptions{}.min_height_m) {
      throw InputError("min_height must be below the maximum height, " +
                       io::format_double(g.max_height_m) + " m");
    }
    throw InputError("max_height must be above the minimum height, " +
                     io::format_double(g.min_height_m) + " m");
  }
  check_by_key([&] { s.matcher.check(); }, kMatcherKeys);
  check_by_key([&] { s.refinement.check(); }, kRefinementKeys);
  check_by_key([&] { s.rectification.check(); }, kRectificationKeys);
  check_by_key([&] { s.range.check(); }, kRangeKeys);
}

/// OptionSet::validate for checks that need the images: a failure no option is the cause of
/// (every one involved at its default) is about the images, and names `image`.
void validate_for_images(const OptionSet& opts, const std::function<void()>& check,
                         const std::string& image) {
  try {
    opts.validate(check);
  } catch (const InputError& e) {
    if (!e.file().empty()) throw;
    throw InputError(e.message(), image);
  }
}

/// The matcher's options against the images' size and channels (known once the rig or the
/// first image is), before any matching. `ground_disparities` replaces num_disparities when
/// not given (stereo2range's default with a rig); `channels` 0 skips the penalties.
void check_matcher_for_images(const Stereo2RangeOptions& o, const OptionSet& opts, cv::Size size,
                              int channels, std::optional<int> ground_disparities,
                              const std::string& image) {
  // block_size passed check(): here the penalties, not the block, are the culprits.
  const int block = o.stereo.matcher.block_size;
  validate_for_images(
      opts,
      [&] {
        stereo::MatcherOptions m = o.stereo.matcher;
        if (ground_disparities && !opts.given("num-disparities")) {
          m.num_disparities = *ground_disparities;
        }
        stereo::check_matchable(m, size);
        m.block_size = block;
        if (channels == 1 || channels == 3) check_penalties(m, channels);
      },
      image);
}

/// pipeline.process, a voxel too small for the pair's points named as the user gave it (the
/// flag, or the config key with file:line) and with the left image. Called by the --dataset
/// workers too: it only reads `opts`.
stereo::StereoResult process_pair(const stereo::StereoPipeline& pipeline, const OptionSet& opts,
                                  const cv::Mat& left, const cv::Mat& right,
                                  const std::string& left_name, const std::string& right_name) {
  try {
    return pipeline.process(left, right, left_name, right_name);
  } catch (const stereo::VoxelSizeError& e) {
    opts.rethrow_from_config(InputError(
        "voxel " + io::format_double(e.voxel_size_m()) + " m is too small for the map of " +
        io::display_name(left_name) + " (a coordinate reaches " + io::format_double(e.reach_m()) +
        " m: voxel indices would pass 2^62)"));
  }
}

/// The points of one pair; exit 1 (ComputationError) when nothing survives the filters.
RangeMap require_points(const stereo::StereoResult& r, const std::string& what) {
  if (r.map.empty()) {
    throw ComputationError("no valid points after matching and filtering", what);
  }
  return r.map;
}

/// Whether a PCD map's VIEWPOINT is `T_map_sensor` (to 1e-12): maps made before maps carried
/// their sensor pose, or from another rig, are not this run's. False for an unreadable header.
bool has_sensor_pose(const fs::path& map, const Eigen::Isometry3d& T_map_sensor) {
  std::ifstream in(map, std::ios::binary);
  try {
    const io::PcdHeader h = io::parse_pcd_header(in, map.string());
    return (h.viewpoint.matrix() - T_map_sensor.matrix()).cwiseAbs().maxCoeff() < 1e-12;
  } catch (const InputError&) {
    return false;
  }
}

/// A map that need not be remade (with maps.config.yaml recording this run's options): a regular,
/// non-empty file not older than any of `inputs` (its frames and the rig) whose VIEWPOINT is this
/// run's sensor pose (the dataset's maps are PCD). An empty file, or anything unreadable, is
/// remade.
bool up_to_date(const fs::path& map, const std::vector<fs::path>& inputs,
                const Eigen::Isometry3d& T_map_sensor) {
  std::error_code ec;
  const fs::file_status st = fs::status(map, ec);
  if (ec || !fs::is_regular_file(st)) return false;
  const std::uintmax_t size = fs::file_size(map, ec);
  if (ec || size == 0) return false;
  const auto t = fs::last_write_time(map, ec);
  if (ec) return false;
  for (const fs::path& in : inputs) {
    const auto t_in = fs::last_write_time(in, ec);
    if (ec || t_in > t) return false;
  }
  return has_sensor_pose(map, T_map_sensor);
}

const char* file_type_text(fs::file_type type) {
  switch (type) {
    case fs::file_type::directory:
      return "a directory";
    case fs::file_type::fifo:
      return "a FIFO";
    case fs::file_type::socket:
      return "a socket";
    case fs::file_type::block:
      return "a block device";
    case fs::file_type::character:
      return "a character device";
    default:
      return "not a regular file";
  }
}

/// Where each step's map goes holds nothing or a regular file (a symlink to one counts): a
/// directory or another kind of file there is bad input, refused before any work.
void check_map_places(const io::Dataset& d, const std::vector<long long>& steps) {
  for (const long long step : steps) {
    const fs::path p = d.map_path(step);
    std::error_code ec;
    const fs::file_status st = fs::status(p, ec);
    if (st.type() == fs::file_type::not_found) continue;
    if (ec)
      throw InputError("cannot inspect where the map of step " + std::to_string(step) + " goes (" +
                           ec.message() + ")",
                       p.string());
    if (fs::is_regular_file(st)) continue;
    throw InputError("where the map of step " + std::to_string(step) + " goes is " +
                         file_type_text(st.type()) + ", not a regular file (remove it)",
                     p.string());
  }
}

/// The options of a resolved configuration that decide the maps, by key, as text: every key but
/// `dataset` (where the dataset is) and `force`. `format` auto is the pcd the dataset's maps
/// get. Empty for a text that is not a YAML map.
std::map<std::string, std::string> map_options(const std::string& yaml) {
  std::map<std::string, std::string> out;
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception&) {
    return out;
  }
  if (!root.IsMap()) return out;
  for (const auto& kv : root) {
    std::string key, value;
    try {
      key = kv.first.as<std::string>();
      value = kv.second.IsScalar() ? kv.second.Scalar() : YAML::Dump(kv.second);
    } catch (const YAML::Exception&) {
      return {};
    }
    out[key] = value;
  }
  out.erase("dataset");
  out.erase("force");
  const auto format = out.find("format");
  if (format != out.end() && format->second == "auto") format->second = "pcd";
  return out;
}

/// Why the maps on disk cannot be taken as this run's (maps.config.yaml, the record of the run
/// that made them, is missing or records other options): "" when they can.
std::string record_differs(const fs::path& record, const std::string& resolved) {
  std::error_code ec;
  if (!fs::exists(record, ec)) return io::display_name(record.string()) + " is missing";
  std::string text;
  try {
    text = io::read_input_text(record.string());
  } catch (const InputError&) {
    return io::display_name(record.string()) + " cannot be read";
  }
  std::map<std::string, std::string> had = map_options(text);
  if (had.empty()) return io::display_name(record.string()) + " is not a resolved configuration";
  std::map<std::string, std::string> now = map_options(resolved);
  // jobs changes no map while every pair is matched on one OpenCV thread (threads 1, the
  // default); on several, SGBM's stripes follow the thread count, which jobs changes.
  const auto single_threaded = [](const std::map<std::string, std::string>& m) {
    const auto it = m.find("threads");
    return it != m.end() && it->second == "1";
  };
  if (single_threaded(had) || single_threaded(now)) {
    had.erase("jobs");
    now.erase("jobs");
  }
  std::vector<std::string> diffs;
  for (const auto& [key, value] : now) {
    const auto it = had.find(key);
    if (it == had.end()) {
      diffs.push_back(key + " not recorded");
    } else if (it->second != value) {
      diffs.push_back(key + " " + it->second + ", not " + value);
    }
  }
  for (const auto& [key, value] : had) {
    if (now.count(key) == 0) diffs.push_back(key + " " + value + ", unknown to this run");
  }
  if (diffs.empty()) return "";
  std::string list;
  for (std::size_t i = 0; i < diffs.size() && i < 3; ++i) list += (i ? "; " : "") + diffs[i];
  if (diffs.size() > 3) list += "; ...";
  return io::display_name(record.string()) + " records other options (" + list + ")";
}

/// The steps of a dataset's pairs: every row of odometry.csv (design.md: every odometry step is
/// an image step). A step without both frames is an InputError naming the missing file; files in
/// frames/ that are no step's frame are left alone, with a warning.
std::vector<long long> dataset_steps(const io::Dataset& d) {
  const std::vector<io::OdometryRow> rows = io::read_odometry_csv(d.odometry_path().string());
  if (rows.empty()) {
    throw InputError("odometry.csv has no steps (every step is a stereo pair)",
                     d.odometry_path().string());
  }
  std::vector<long long> steps;
  std::set<std::string> frames;
  for (const io::OdometryRow& row : rows) {
    for (const io::Camera camera : {io::Camera::kLeft, io::Camera::kRight}) {
      const fs::path p = d.frame_path(row.step, camera);
      std::error_code ec;
      if (!fs::exists(p, ec)) {
        throw InputError("missing frame: odometry.csv has step " + std::to_string(row.step) +
                             ", and every step needs both frames",
                         p.string());
      }
      frames.insert(p.filename().string());
    }
    steps.push_back(row.step);
  }
  std::vector<std::string> stray;
  std::error_code ec;
  for (fs::directory_iterator it(d.dir() / "frames", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (frames.count(name) == 0) stray.push_back(name);
  }
  if (!stray.empty()) {
    std::sort(stray.begin(), stray.end());
    std::string names;
    for (std::size_t i = 0; i < stray.size() && i < 5; ++i) names += (i ? ", " : "") + stray[i];
    if (stray.size() > 5) names += ", ...";
    log_warning((d.dir() / "frames").string(), ": ", stray.size(),
                stray.size() == 1 ? " file is" : " files are",
                " no odometry step's frame (ignored): ", names);
  }
  return steps;
}

/// The size in a PNG's header (IHDR), without decoding the image; nullopt for anything else.
std::optional<cv::Size> png_header_size(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24];
  if (!in.read(reinterpret_cast<char*>(h), sizeof h)) return std::nullopt;
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (std::memcmp(h, kSignature, 8) != 0 || std::memcmp(h + 12, "IHDR", 4) != 0) {
    return std::nullopt;
  }
  const auto be32 = [&](int at) {
    return (std::uint32_t{h[at]} << 24) | (std::uint32_t{h[at + 1]} << 16) |
           (std::uint32_t{h[at + 2]} << 8) | std::uint32_t{h[at + 3]};
  };
  const std::uint32_t w = be32(16), hgt = be32(20);
  if (w == 0 || hgt == 0 || w > 0x7fffffffu || hgt > 0x7fffffffu) return std::nullopt;
  return cv::Size(static_cast<int>(w), static_cast<int>(hgt));
}

/// A range map encoded in full to the temporary file of an AtomicFile for `target`: commit()
/// puts it in place, destruction without commit removes it (a failed run leaves no map).
std::unique_ptr<io::AtomicFile> staged_map(const RangeMap& map, const fs::path& target,
                                           io::CloudFormat format) {
  auto file = std::make_unique<io::AtomicFile>(target, true);
  file->stream().flush();
  // The writer names the path it was given: errors name the map the user asked for instead.
  const std::string temp = file->temp_path().string();
  try {
    io::write_range_map(map, temp, format);
  } catch (const ComputationError& e) {
    if (e.file() != temp) throw;
    throw ComputationError(e.message(), target.string());
  } catch (const OutputError& e) {
    if (e.file() != temp) throw;
    throw OutputError(e.message(), target.string());
  }
  return file;
}

int run_dataset(Stereo2RangeOptions& o, const OptionSet& opts, io::CloudFormat format) {
  const io::Dataset d = io::Dataset::open(o.dataset);
  io::check_output_path(resolved_config_path((d.dir() / "maps").string()).string());
  const std::string rig_path = o.rig.empty() ? d.rig_path().string() : o.rig;
  const camera::StereoRig rig = camera::read_stereo_rig(rig_path);
  const std::vector<long long> steps = dataset_steps(d);
  check_map_places(d, steps);
  // The frames' size against the rig's before the maps, which grow with the rig's size.
  const fs::path first = d.frame_path(steps.front(), io::Camera::kLeft);
  const std::optional<cv::Size> header = png_header_size(first);
  stereo::check_image_size(rig, header ? *header : io::read_image(first.string()).size(),
                           first.string());
  stereo::RectifiedRig rect = stereo::build_rectification(rig, o.stereo.rectification, rig_path);
  const int ground = stereo::ground_num_disparities(rect);
  // The penalties' defaults need the images' channels: the first frame's (decoded only then).
  const int channels = o.stereo.matcher.p1 != 0 || o.stereo.matcher.p2 != 0
                           ? io::read_image(first.string()).channels()
                           : 0;
  check_matcher_for_images(o, opts, rect.size, channels, ground, first.string());
  // The count the maps use goes into the bound options, so that maps.config.yaml replays it.
  if (!opts.given("num-disparities")) o.stereo.matcher.num_disparities = ground;
  const stereo::StereoOptions& so = o.stereo;
  log_info("rectification ", rect.method, ": f ", rect.f_px, " px, baseline ", rect.baseline_m,
           " m; ", so.matcher.num_disparities, " disparities");
  const stereo::StereoPipeline pipeline(std::move(rect), so);
  const fs::path maps_dir = d.dir() / "maps";
  const Eigen::Isometry3d T_map_sensor =
      stereo::map_sensor_pose(pipeline.rig(), pipeline.options().range);
  // A map counts as up to date only where maps.config.yaml, written after the maps of the run
  // that made them, records this run's options: otherwise every map is remade. A record of
  // other options is removed before the first new map goes in (also with --force): a run
  // failing part-way then leaves no record that claims maps made otherwise.
  const fs::path record = resolved_config_path(maps_dir.string());
  const std::string why_remake = record_differs(record, opts.resolved_yaml());
  std::error_code record_ec;
  bool stale_record = !why_remake.empty() && fs::exists(record, record_ec);
  bool remake_all = false;
  if (!o.force && !why_remake.empty()) {
    remake_all = true;
    // Said only where some map would otherwise have been taken as up to date.
    const bool any_map = std::any_of(steps.begin(), steps.end(), [&](long long step) {
      std::error_code e;
      return fs::is_regular_file(d.map_path(step), e);
    });
    if (any_map) log_info(why_remake, ": every map is remade");
  }
  std::error_code ec;
  const bool made_maps_dir = !fs::exists(maps_dir, ec);
  fs::create_directories(maps_dir, ec);
  if (ec) throw OutputError("cannot create maps/ (" + ec.message() + ")", maps_dir.string());
  // A run that fails before its first map leaves no empty maps/ that it made.
  struct EmptyDirCleanup {
    const fs::path& dir;
    bool armed;
    ~EmptyDirCleanup() {
      std::error_code ignored;
      if (armed && std::uncaught_exceptions() > 0 && fs::is_empty(dir, ignored))
        fs::remove(dir, ignored);
    }
  } cleanup{maps_dir, made_maps_dir};
  ProgressBar progress("maps", steps.size());
  std::size_t made = 0, skipped = 0, empty = 0;
  // Each pair on its own thread, encoded there to a temporary file; the outcomes are taken in
  // step order, and only then is a map renamed into place: the maps, the log and the exit code
  // are one job's, also when a pair fails part-way.
  // OpenCV's thread count is set once for the run, before the workers start: a scope per pair
  // changed it while another worker was inside OpenCV (a remap), which can hang OpenCV's pool.
  // With several jobs every pair is single-threaded inside anyway (the matcher's threads
  // option asks for 1 by default).
  const int jobs = std::min<int>(worker_count(o.jobs), static_cast<int>(steps.size()));
  const stereo::OpenCvThreadScope opencv_threads(jobs > 1 ? 1 : 0);
  enum class Outcome { kSkipped, kMade, kEmpty };
  struct PairResult {
    Outcome outcome = Outcome::kSkipped;
    // Encoded by the worker, renamed into place by the in-order take (so the maps left by a
    // failed run are those one job leaves), removed when never taken.
    std::unique_ptr<io::AtomicFile> map;
  };
  ordered_parallel(
      steps.size(), o.jobs,
      [&](std::size_t k) {
        const long long step = steps[k];
        const fs::path lp = d.frame_path(step, io::Camera::kLeft),
                       rp = d.frame_path(step, io::Camera::kRight);
        const fs::path out = d.map_path(step);
        if (!o.force && !remake_all && up_to_date(out, {lp, rp, rig_path}, T_map_sensor))
          return PairResult{};
        const stereo::StereoResult r =
            process_pair(pipeline, opts, io::read_image(lp.string()), io::read_image(rp.string()),
                         lp.string(), rp.string());
        if (r.map.empty()) return PairResult{Outcome::kEmpty, nullptr};
        return PairResult{Outcome::kMade, staged_map(r.map, out, format)};
      },
      [&](std::size_t k, PairResult result) {
        if (result.outcome == Outcome::kSkipped) ++skipped;
        if (result.outcome == Outcome::kMade) {
          if (stale_record) {
            std::error_code e;
            fs::remove(record, e);
            stale_record = false;
          }
          result.map->commit();
          ++made;
        }
        if (result.outcome == Outcome::kEmpty) {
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

/// One pair's outputs, every one encoded in full before any is written (design.md: a failed run
/// leaves no output), then put in place: standard output and special files first (they cannot
/// be taken back), then the files by rename, the resolved config, the disparity and the map
/// last. Should a rename fail, the files this run already renamed into place are removed.
void write_pair_outputs(const Stereo2RangeOptions& o, const OptionSet& opts, io::CloudFormat format,
                        const cv::Mat& disparity, const RangeMap& map) {
  struct Staged {
    std::unique_ptr<io::AtomicFile> file;
    fs::path path;
    bool special = false;
  };
  std::vector<Staged> staged;  // in the order of the renames
  if (!io::is_special_output(o.output)) {
    const fs::path config = resolved_config_path(o.output);
    auto file = std::make_unique<io::AtomicFile>(config, false);
    file->stream() << opts.resolved_yaml();
    staged.push_back({std::move(file), config, false});
  }
  std::string disparity_stdout;
  if (io::is_stdio(o.disparity)) {
    std::ostringstream bytes;
    io::write_pfm(disparity, bytes);
    disparity_stdout = bytes.str();
  } else if (!o.disparity.empty()) {
    auto file = std::make_unique<io::AtomicFile>(o.disparity, true);
    io::write_pfm(disparity, file->stream());
    staged.push_back({std::move(file), o.disparity, io::is_special_output(o.disparity)});
  }
  if (!io::is_stdio(o.output)) {
    staged.push_back(
        {staged_map(map, o.output, format), o.output, io::is_special_output(o.output)});
  }

  if (!disparity_stdout.empty()) {
    std::cout.write(disparity_stdout.data(), static_cast<std::streamsize>(disparity_stdout.size()));
    std::cout.flush();
    if (!std::cout) throw OutputError("writing the disparity to standard output failed");
  }
  if (io::is_stdio(o.output)) io::write_range_map(map, "-", format);
  for (Staged& s : staged) {
    if (s.special) s.file->commit();
  }
  std::vector<fs::path> renamed;
  try {
    for (Staged& s : staged) {
      if (s.special) continue;
      s.file->commit();
      std::error_code ec;
      const fs::path real = fs::canonical(s.path, ec);  // a symlink's target was replaced
      renamed.push_back(ec ? s.path : real);
    }
  } catch (...) {
    for (const fs::path& p : renamed) {
      std::error_code ec;
      fs::remove(p, ec);
    }
    throw;
  }
}

constexpr const char* kSummary =
    "Range maps from stereo pairs (methods.md §1): rectify (maps built once per rig), "
    "match with SGBM,\ntriangulate into the rover frame with a per-point range sigma, "
    "filter; one pair, a rectified pair, or a dataset.";

/// Every option of stereo2range, bound to the fields of `o` (their in-class values the
/// defaults).
void declare_options(OptionSet& opts, Stereo2RangeOptions& o) {
  opts.add("rig", &o.rig, "stereo rig YAML (default with --dataset: its rig.yaml)");
  opts.add("left", &o.left, "left image");
  opts.add("right", &o.right, "right image");
  opts.add("output", &o.output, "range map, PCD or PLY ('-': standard output)");
  opts.inputs({"rig", "left", "right"});
  opts.alias("o", "output");
  opts.add("dataset", &o.dataset, "dataset directory: every pair to maps/NNNNNN.pcd");
  opts.add("disparity", &o.disparity,
           "also write the disparity map (PFM, +inf invalid; one pair; '-': standard output, "
           "then -o names a file)");
  opts.add_choice("format", &o.format, {"auto", "pcd", "pcd-ascii", "ply"},
                  "range map format (auto: by -o's extension, .ply PLY, else binary PCD; "
                  "--dataset: PCD)");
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
}

/// An output's extension in lower case ("" for standard output).
std::string output_extension(const std::string& output) {
  return io::is_stdio(output) ? std::string() : io::lower_extension(output);
}

/// The format a range map is written in: --format, or for auto the extension of -o (.ply: PLY;
/// anything else, standard output and --dataset's maps/NNNNNN.pcd: binary PCD).
std::string effective_format(const Stereo2RangeOptions& o) {
  if (o.format != "auto") return o.format;
  return o.dataset.empty() && output_extension(o.output) == ".ply" ? "ply" : "pcd";
}

/// A --format that contradicts the name of the map it writes (-o's .pcd or .ply extension, or
/// --dataset's .pcd maps) is refused before any work.
void check_format_against_output(const Stereo2RangeOptions& o, const OptionSet& opts) {
  if (o.format == "auto") return;
  const bool ply = o.format == "ply";
  if (!o.dataset.empty()) {
    if (ply) {
      opts.conflict(
          "--format ply contradicts --dataset, whose maps are maps/NNNNNN.pcd: give "
          "pcd or pcd-ascii",
          {"format", "dataset"});
    }
    return;
  }
  const std::string ext = output_extension(o.output);
  if ((ext == ".pcd" && ply) || (ext == ".ply" && !ply)) {
    opts.conflict("--format " + o.format + " contradicts -o " + o.output + " (a " + ext +
                      " name): leave --format out, the extension chooses",
                  {"format", "output"});
  }
}

/// One pair's output files: writable, and not one file twice.
void check_pair_output_files(const Stereo2RangeOptions& o, const OptionSet& opts) {
  opts.check_output(o.output);
  opts.check_second_output("disparity", o.disparity, o.output);
}

/// The checks of the parsed options before any file is read (the images' size and channels
/// are checked against them once read: check_matcher_for_images). On a command line
/// (OptionSet::from_command_line) also that the inputs are given and the outputs can be
/// written; run_dataset checks its outputs once the dataset is open.
void check_options(const Stereo2RangeOptions& o, const OptionSet& opts) {
  opts.validate([&] {  // named as the flag, or as the config key with its line
    check_stereo_options(o.stereo);
    if (!(o.jobs >= 0 && o.jobs <= 256)) throw InputError("jobs must be in [0, 256]");
  });
  if (!o.dataset.empty()) {
    std::vector<std::string> with = {"dataset"};  // and the single-pair options given
    for (const auto& [name, set] :
         {std::pair{"left", !o.left.empty()}, std::pair{"right", !o.right.empty()},
          std::pair{"output", !o.output.empty()}, std::pair{"disparity", !o.disparity.empty()},
          std::pair{"rectified", o.rectified}}) {
      if (set) with.emplace_back(name);
    }
    if (with.size() > 1) {
      opts.conflict(
          "--dataset writes maps/ itself: no --left, --right, -o, --disparity or --rectified",
          with);
    }
    check_format_against_output(o, opts);
    return;
  }
  if (opts.from_command_line() && (o.left.empty() || o.right.empty() || o.output.empty())) {
    throw UsageError("give --left, --right and -o (or --dataset DIR)");
  }
  if (io::is_stdio(o.output) && io::is_stdio(o.disparity)) {
    opts.conflict("-o - and --disparity - would both go to standard output: give one a file",
                  {"output", "disparity"});
  }
  check_format_against_output(o, opts);
  if (opts.from_command_line()) check_pair_output_files(o, opts);
  if (!o.rectified) {
    if (opts.from_command_line() && o.rig.empty())
      throw UsageError("give --rig (or --rectified with --focal and --baseline)");
    return;
  }
  if (!o.rig.empty())
    opts.conflict("--rectified replaces --rig: give one of them", {"rectified", "rig"});
  if (opts.given("frame") && o.stereo.range.frame != "camera") {
    opts.conflict("--rectified has no rover frame: use --frame camera", {"rectified", "frame"});
  }
  opts.validate([&] {
    if (o.focal < 0.0) throw InputError("focal must be > 0 px");
    if (o.baseline < 0.0) throw InputError("baseline must be > 0 m");
  });
  if (!opts.from_command_line()) return;
  // Left at 0 (their defaults): not given.
  if (!(o.focal > 0.0)) throw UsageError("--focal must be > 0 px (--rectified needs it)");
  if (!(o.baseline > 0.0)) throw UsageError("--baseline must be > 0 m (--rectified needs it)");
}

int run(int argc, char** argv) {
  Stereo2RangeOptions o;
  OptionSet opts(kTool, kSummary);
  declare_options(opts, o);
  if (!opts.parse(argc, argv)) return kExitOk;
  check_options(o, opts);
  const io::CloudFormat format = io::parse_cloud_format(effective_format(o));
  if (!o.dataset.empty()) return run_dataset(o, opts, format);

  const cv::Mat left = io::read_image(o.left);
  const cv::Mat right = io::read_image(o.right);
  stereo::RectifiedRig rect;
  if (o.rectified) {
    o.stereo.range.frame = "camera";  // no rig, so the points stay in the left camera's frame
    // The library's checks of the geometry, named as the user gave it: by the key their
    // message starts with (validate would blame --focal for a bad --doffs, as focal's default,
    // 0, fails too).
    try {
      check_by_key(
          [&] { rect = stereo::from_rectified(left.size(), o.focal, o.baseline, o.doffs); },
          kRectifiedKeys);
    } catch (const InputError& e) {
      if (!e.file().empty()) throw;
      opts.rethrow_from_config(e);
    }
    check_matcher_for_images(o, opts, rect.size, left.channels(), std::nullopt, o.left);
  } else {
    const camera::StereoRig rig = camera::read_stereo_rig(o.rig);
    // Before the maps, which grow with the rig's image size (the right image: process()).
    stereo::check_image_size(rig, left.size(), o.left);
    rect = stereo::build_rectification(rig, o.stereo.rectification, o.rig);
    // Enough disparities to see level ground down to the image bottom, unless given.
    const int ground = stereo::ground_num_disparities(rect);
    check_matcher_for_images(o, opts, rect.size, left.channels(), ground, o.left);
    if (!opts.given("num-disparities")) o.stereo.matcher.num_disparities = ground;
  }
  log_info("rectification ", rect.method, ": f ", rect.f_px, " px, centre (", rect.cx_px, ", ",
           rect.cy_px, "), baseline ", rect.baseline_m, " m; ", o.stereo.matcher.num_disparities,
           " disparities");
  const stereo::StereoPipeline pipeline(std::move(rect), o.stereo);
  const stereo::StereoResult r = process_pair(pipeline, opts, left, right, o.left, o.right);
  const RangeMap map = require_points(r, o.left);
  write_pair_outputs(o, opts, format, r.disparity, map);
  log_info(map.size(), " points written to ", io::display_name(o.output));
  return kExitOk;
}

}  // namespace

int run_stereo2range(int argc, char** argv) {
  return run_guarded(kTool, [&] { return run(argc, argv); });
}

void check_stereo2range_config(const std::string& text, const std::string& file) {
  Stereo2RangeOptions o;
  OptionSet opts(kTool, kSummary);
  declare_options(opts, o);
  opts.check_config(text, file, [&] { check_options(o, opts); });
}

}  // namespace roverkit::cli
