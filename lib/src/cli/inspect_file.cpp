#include "roverkit/cli/inspect_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/cli/config_check.hpp"
#include "roverkit/cli/options.hpp"
#include "roverkit/cli/tool.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/dataset_check.hpp"
#include "roverkit/io/event_log.hpp"
#include "roverkit/io/image_io.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/plan.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/io/registration_csv.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/trajectory_io.hpp"
#include "roverkit/io/transform_yaml.hpp"
#include "roverkit/io/yaml.hpp"
#include "roverkit/sim/rover_config.hpp"
#include "roverkit/sim/world_config.hpp"

namespace roverkit::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kTool = "inspect-file";
using io::format_double;

// A dataset's problems, found while summarising it: the summary is written, then the run ends
// with this error (exit 2), as drive-rover --check does. One per run_inspect_file call.
thread_local std::optional<InputError> t_dataset_verdict;

// YAML kinds that detect_kind guesses from the top-level keys, not from the name: an error reading
// one says which kind was assumed.
bool guessed_from_keys(const std::string& kind) {
  return kind == "plan" || kind == "rig" || kind == "rover" || kind == "world" ||
         kind == "transform";
}

std::string vec3(const Eigen::Vector3d& v) {
  return "[" + format_double(v.x()) + ", " + format_double(v.y()) + ", " + format_double(v.z()) +
         "]";
}

// Guesses the kind from the name (and, for CSV, the header line).
std::string detect_kind(const std::string& path) {
  if (io::is_stdio(path)) throw UsageError("give --kind when reading standard input");
  std::error_code ec;
  if (fs::is_directory(path, ec)) return "dataset";
  const fs::path p(path);
  const std::string ext = p.extension().string();
  if (ext == ".pcd" || ext == ".ply") return "pcd";
  if (ext == ".tum") return "tum";
  if (ext == ".png") return "png";
  if (ext == ".pfm") return "pfm";
  if (ext == ".log") return "events";
  if (ext == ".yaml" || ext == ".yml") {
    if (p.filename() == "dataset.yaml") return "dataset";
    // A tool's resolved configuration (design.md: `<output>.config.yaml`), by name or by the
    // first line every one starts with.
    const std::string name = p.filename().string();
    if (name.size() > 12 && name.compare(name.size() - 12, 12, ".config.yaml") == 0)
      return "config";
    {
      std::ifstream in = io::open_input(path);
      std::string first;
      std::getline(in, first);
      if (first.rfind(kResolvedConfigLine, 0) == 0) return "config";
    }
    // By the top-level keys: a plan has steps, a rig left and right, a rover wheels, a world
    // terrain/rocks/soil/...; anything else is read as a transform.
    const YAML::Node root = io::load_yaml_file(path);
    if (root.IsMap()) {
      if (root["steps"]) return "plan";
      if (root["left"] && root["right"]) return "rig";
      if (root["wheels"]) return "rover";
      for (const char* k : {"terrain", "rocks", "soil", "texture", "sun", "objects", "starts"}) {
        if (root[k]) return "world";
      }
    }
    return "transform";
  }
  if (ext == ".csv") {
    // The header is the first line that is neither blank nor a '#' comment (the CSV readers
    // skip those too).
    std::string line;
    std::ifstream in = io::open_input(path);
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      const std::size_t first = line.find_first_not_of(" \t");
      if (first != std::string::npos && line[first] != '#') break;
      line.clear();
    }
    if (line.rfind("step,time_s", 0) == 0) return "odometry";
    if (line.rfind("from,to", 0) == 0) return "registration";
    if (line.rfind("step,alpha", 0) == 0) return "covariance";
    throw InputError("unrecognised CSV header (not odometry, registration or covariance)", path,
                     std::max(line_no, 1));
  }
  if (ext == ".txt") return "tum";
  throw UsageError("cannot tell the kind of '" + path + "' from its name: give --kind");
}

std::string summarise_cloud(const std::string& path) {
  const RangeMap m = io::read_range_map(path);
  std::ostringstream o;
  o << "kind: range_map\npoints: " << m.size() << "\nfields: [x, y, z"
    << (m.has_intensity() ? ", intensity" : "") << (m.has_sigma() ? ", sigma" : "") << "]\n";
  if (!m.empty()) {
    const Eigen::Vector3d lo = m.points.rowwise().minCoeff().cast<double>();
    const Eigen::Vector3d hi = m.points.rowwise().maxCoeff().cast<double>();
    o << "min: " << vec3(lo) << "\nmax: " << vec3(hi) << '\n';
    if (m.has_sigma()) {
      float smin = std::numeric_limits<float>::max(), smax = 0;
      for (const float s : m.sigma) {
        smin = std::min(smin, s);
        smax = std::max(smax, s);
      }
      o << "sigma_range_m: [" << format_double(smin) << ", " << format_double(smax) << "]\n";
    }
  }
  if (!m.T_map_sensor.isApprox(Eigen::Isometry3d::Identity(), 0.0)) {
    // The sensor's pose in the map's frame (VIEWPOINT), where the viewing rays start.
    const Eigen::Quaterniond q = canonical_quaternion(m.T_map_sensor);
    o << "sensor_origin: " << vec3(m.T_map_sensor.translation()) << "\nsensor_orientation_wxyz: ["
      << format_double(q.w()) << ", " << format_double(q.x()) << ", " << format_double(q.y())
      << ", " << format_double(q.z()) << "]\n";
  }
  return o.str();
}

std::string summarise_trajectory(const Trajectory& t, const char* kind) {
  std::ostringstream o;
  double length = 0;
  for (std::size_t i = 1; i < t.size(); ++i)
    length += (t.poses[i].translation() - t.poses[i - 1].translation()).norm();
  o << "kind: " << kind << "\nposes: " << t.size() << '\n';
  if (!t.empty()) {
    o << "first_stamp: " << format_double(t.stamps.front())
      << "\nlast_stamp: " << format_double(t.stamps.back())
      << "\npath_length_m: " << format_double(length)
      << "\nlast_position: " << vec3(t.poses.back().translation())
      << "\nlast_heading_deg: " << format_double(rad_to_deg(planar_from_pose(t.poses.back()).phi))
      << '\n';
  }
  return o.str();
}

std::string summarise_dataset(const std::string& dir) {
  const io::Dataset d = io::Dataset::open(dir);
  std::ostringstream o;
  o << "kind: dataset\nsource: " << d.info().source << "\nrover: \"" << d.info().rover
    << "\"\nplan: \"" << d.info().plan << "\"\nseed: " << d.info().seed << '\n';
  const auto frames = d.frame_steps();
  o << "stereo_frames: " << frames.size() << "\nrange_maps: " << d.map_steps().size() << '\n';
  std::error_code ec;
  if (fs::exists(d.odometry_path(), ec)) {
    o << "odometry_rows: " << io::read_odometry_csv(d.odometry_path().string()).size() << '\n';
  }
  if (fs::exists(d.groundtruth_path(), ec)) {
    o << "groundtruth_poses: " << io::read_tum(d.groundtruth_path().string()).size() << '\n';
  }
  if (fs::exists(d.registration_path(), ec)) {
    o << "registration_rows: " << io::read_registration_csv(d.registration_path().string()).size()
      << '\n';
  }
  // The validator's verdict: the same checks as drive-rover --check (the resolved
  // configurations included), and exit 2 on a problem.
  const io::DatasetCheckReport report = check_dataset_and_configs(dir);
  o << "check_problems: " << report.problems.size() << '\n';
  if (!report.ok()) {
    o << "problems:\n";
    for (const io::DatasetProblem& p : report.problems) {
      YAML::Emitter e;
      e << YAML::DoubleQuoted << io::describe(p);
      o << "  - " << e.c_str() << '\n';
    }
    t_dataset_verdict =
        InputError("the dataset has " + std::to_string(report.problems.size()) +
                       " problem(s), the first: " + io::describe(report.problems.front()),
                   dir);
  }
  return o.str();
}

// A resolved configuration: the tool it replays (its first line) and its options, read by that
// tool's own option table as its --config reads them and checked as the tool checks their
// values, so a file the tool refuses exits 2 here with the tool's message.
std::string summarise_config(const std::string& path) {
  const std::string text = io::read_input_text(path);
  const std::string file = io::display_name(path);
  const std::string tool = check_resolved_config(text, file);
  const YAML::Node root = io::load_yaml_string(text, file);  // a mapping: checked by the tool
  YAML::Emitter e;
  e << YAML::DoubleQuoted << tool;
  std::ostringstream o;
  o << "kind: resolved_config\ntool: " << e.c_str() << "\noptions: " << root.size() << '\n';
  return o.str();
}

std::string summarise_kind(const InspectFileOptions& o, const std::string& kind);

std::string summarise(const InspectFileOptions& o) {
  if (o.kind != "auto") return summarise_kind(o, o.kind);
  const std::string kind = detect_kind(o.input);
  if (!guessed_from_keys(kind)) return summarise_kind(o, kind);
  try {
    return summarise_kind(o, kind);
  } catch (const InputError& e) {
    throw InputError("read as a " + kind +
                         " file (guessed from its keys; give --kind otherwise): " + e.message(),
                     e.file(), e.line());
  }
}

std::string summarise_kind(const InspectFileOptions& o, const std::string& kind) {
  if (kind == "pcd") return summarise_cloud(o.input);
  if (kind == "config") return summarise_config(o.input);
  if (kind == "tum") return summarise_trajectory(io::read_tum(o.input), "tum_trajectory");
  if (kind == "kitti") return summarise_trajectory(io::read_kitti(o.input), "kitti_trajectory");
  if (kind == "dataset") {
    const fs::path p(o.input);
    return summarise_dataset(p.filename() == "dataset.yaml" ? p.parent_path().string() : o.input);
  }
  std::ostringstream s;
  if (kind == "odometry") {
    const auto rows = io::read_odometry_csv(o.input);
    s << "kind: odometry\nrows: " << rows.size() << '\n';
    if (!rows.empty()) {
      s << "steps: [" << rows.front().step << ", " << rows.back().step << "]\nlast_wheel_rad: ["
        << format_double(rows.back().left_rad) << ", " << format_double(rows.back().right_rad)
        << "]\n";
    }
  } else if (kind == "registration") {
    const auto rows = io::read_registration_csv(o.input);
    std::size_t converged = 0, degenerate = 0, with_cov = 0;
    for (const auto& r : rows) {
      converged += r.converged;
      degenerate += r.degenerate;
      with_cov += r.covariance.has_value();
    }
    s << "kind: registration\nrows: " << rows.size() << "\nconverged: " << converged
      << "\ndegenerate: " << degenerate << "\nwith_covariance: " << with_cov << '\n';
  } else if (kind == "covariance") {
    s << "kind: planar_covariance\nrows: " << io::read_planar_covariance(o.input).size() << '\n';
  } else if (kind == "transform") {
    const io::TransformRecord r = io::read_transform_yaml(o.input);
    const Vector6d v = xyzrpy_from_pose(r.T);
    s << "kind: transform\nname: T_" << r.to_frame << "_" << r.from_frame
      << "\ntranslation_m: " << vec3(v.head<3>())
      << "\nroll_pitch_yaw_deg: " << vec3(v.tail<3>() * (180.0 / M_PI))
      << "\ncovariance: " << (r.covariance ? "true" : "false")
      << "\ndiagnostics: " << r.diagnostics.size() << '\n';
  } else if (kind == "events") {
    const io::EventLogContents log = io::read_event_log(o.input);
    io::check_event_seq(log, io::display_name(o.input));  // a lost record is corruption
    std::size_t steps_done = 0, faults = 0;
    for (const io::EventRecord& r : log.records) {
      steps_done += r.event == "step_done" ? 1 : 0;
      faults += r.event == "fault" ? 1 : 0;
    }
    s << "kind: events\nrecords: " << log.records.size() << "\nsteps_done: " << steps_done
      << "\nfaults: " << faults << "\ntorn_last_record: " << (log.partial ? "true" : "false")
      << '\n';
  } else if (kind == "plan") {
    const io::Plan plan = io::read_plan(o.input);
    std::size_t drives = 0, turns = 0;
    for (const io::PlanStep& st : plan.steps) {
      drives += st.kind == io::PlanStep::Kind::kDrive ? 1 : 0;
      turns += st.kind == io::PlanStep::Kind::kTurn ? 1 : 0;
    }
    s << "kind: plan\nname: \"" << plan.name << "\"\nsteps: " << plan.steps.size()
      << "\ndrives: " << drives << "\nturns: " << turns
      << "\ndrive_m: " << format_double(plan.total_drive_m())
      << "\nturn_deg: " << format_double(rad_to_deg(plan.total_turn_rad()))
      << "\nsha256: " << plan.sha256 << '\n';
  } else if (kind == "rig") {
    const camera::StereoRig rig = camera::read_stereo_rig(o.input);
    s << "kind: stereo_rig\nname: \"" << rig.name << "\"\nmodel: " << rig.left.model->kind()
      << "\nsize: [" << rig.left.model->width() << ", " << rig.left.model->height()
      << "]\nbaseline_m: " << format_double(rig.baseline_m()) << '\n';
  } else if (kind == "rover") {
    const sim::RoverConfig r = sim::read_rover_config(o.input);
    s << "kind: rover\nname: \"" << r.name << "\"\nwheels: " << r.wheels
      << "\nwheel_radius: " << format_double(r.wheel_radius)
      << "\ntrack_width: " << format_double(r.track_width)
      << "\neffective_track_factor: " << format_double(r.effective_track_factor)
      << "\nbackends: {drive: " << r.devices.drive.backend << ", arm: " << r.devices.arm.backend
      << ", cameras: " << r.devices.cameras.backend
      << "}\nsimulated: " << (r.sim ? "true" : "false") << '\n';
  } else if (kind == "world") {
    const sim::WorldConfig w = sim::read_world_config(o.input);
    s << "kind: world\nseed: " << w.seed << "\nsize_m: " << format_double(w.terrain.size_m)
      << "\nresolution_m: " << format_double(w.terrain.resolution_m)
      << "\nobjects: " << w.objects.size() << "\nstarts: " << w.starts.size() + 1 << '\n';
  } else if (kind == "png") {
    const cv::Mat img = io::read_png(o.input);  // --kind png (or a .png name) asks for a PNG
    s << "kind: image\nwidth: " << img.cols << "\nheight: " << img.rows
      << "\nchannels: " << img.channels() << "\nbits: " << (img.depth() == CV_16U ? 16 : 8) << '\n';
  } else if (kind == "pfm") {
    const cv::Mat img = io::read_pfm(o.input);
    std::size_t valid = 0;
    for (int r = 0; r < img.rows; ++r)
      for (int c = 0; c < img.cols * img.channels(); ++c)
        valid += std::isfinite(img.ptr<float>(r)[c]) ? 1 : 0;
    s << "kind: pfm\nwidth: " << img.cols << "\nheight: " << img.rows
      << "\nchannels: " << img.channels() << "\nfinite_values: " << valid << '\n';
  } else {
    throw UsageError("unknown kind '" + kind + "'");
  }
  return s.str();
}

/// A summary written into the dataset being inspected would change it (a stray file for the
/// next check, or a replaced recording): refused before reading anything.
void check_not_in_dataset(const std::string& input, const std::string& output) {
  std::error_code ec;
  if (io::is_stdio(input) || io::is_special_output(output) || !fs::is_directory(input, ec)) return;
  const fs::path dir = fs::weakly_canonical(fs::absolute(input, ec), ec);
  if (ec) return;
  const fs::path out = fs::weakly_canonical(fs::absolute(output, ec), ec);
  if (ec) return;
  const fs::path rel = out.lexically_relative(dir);
  if (!rel.empty() && rel.begin()->string() != "..") {
    throw UsageError("the output lies in the dataset being inspected: write it elsewhere", output);
  }
}

int inspect(int argc, char** argv) {
  InspectFileOptions o;
  OptionSet opts(kTool,
                 "Read a roverkit file (or dataset directory) with the library's strict readers "
                 "and print a YAML summary;\nexit 2 with the file, line and problem when it is "
                 "corrupt.");
  opts.add("input", &o.input, "file or dataset directory ('-': standard input, needs --kind)");
  opts.alias("i", "input");
  opts.add_choice(
      "kind", &o.kind,
      {"auto", "pcd", "tum", "kitti", "odometry", "registration", "covariance", "transform", "png",
       "pfm", "dataset", "events", "plan", "rig", "rover", "world", "config"},
      "what the input is (auto: from its name, CSV header or YAML keys; config: a "
      "tool's resolved <output>.config.yaml)");
  opts.add("output", &o.output, "summary YAML ('-': standard output)");
  opts.alias("o", "output");
  opts.require("input");
  opts.inputs({"input"});
  opts.set_example("inspect-file --input runs/pit-01/maps/000012.pcd");
  if (!opts.parse(argc, argv)) return kExitOk;
  io::check_output_path(o.output);
  opts.check_not_an_input(o.output);
  check_not_in_dataset(o.input, o.output);
  const std::string summary = "# inspect-file: " + io::display_name(o.input) + "\n" + summarise(o);
  io::write_text_output(o.output, [&](std::ostream& out) { out << summary; });
  return kExitOk;
}

}  // namespace

int run_inspect_file(int argc, char** argv) {
  return run_guarded(kTool, [&] {
    t_dataset_verdict.reset();
    const int rc = inspect(argc, argv);
    if (t_dataset_verdict) {
      const InputError verdict = *t_dataset_verdict;
      t_dataset_verdict.reset();
      throw verdict;  // after the summary, which lists the problems
    }
    return rc;
  });
}

}  // namespace roverkit::cli
