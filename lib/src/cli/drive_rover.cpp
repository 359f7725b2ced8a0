#include "roverkit/cli/drive_rover.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/cli/config_check.hpp"
#include "roverkit/cli/dataset_recorder.hpp"
#include "roverkit/cli/options.hpp"
#include "roverkit/cli/tool.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/core/progress.hpp"
#include "roverkit/core/version.hpp"
#include "roverkit/devices/backends.hpp"
#include "roverkit/devices/sim_motor_controller.hpp"
#include "roverkit/devices/sim_session.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/dataset_check.hpp"
#include "roverkit/io/event_log.hpp"
#include "roverkit/io/image_io.hpp"
#include "roverkit/io/plan.hpp"
#include "roverkit/io/sha256.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/yaml.hpp"
#include "roverkit/sim/rover_config.hpp"
#include "roverkit/sim/rover_motion.hpp"
#include "roverkit/sim/world.hpp"

namespace roverkit::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kTool = "drive-rover";
constexpr double kPi = 3.14159265358979323846;
constexpr double kPollPeriodS = 0.05;   // hardware.md §2.1: encoders polled at 20 Hz
constexpr double kGrabTimeoutS = 5.0;

// The signal handlers only set this flag (hardware.md §5); the poll loops act on it.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

class SignalScope {
 public:
  SignalScope() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &sa, &old_[i]);
    struct sigaction ign {};
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGPIPE, &ign, &old_pipe_);
  }
  ~SignalScope() {
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &old_[i], nullptr);
    sigaction(SIGPIPE, &old_pipe_, nullptr);
  }
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;

 private:
  static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction old_[3] {};
  struct sigaction old_pipe_ {};
};

/// Made before start_move; stops the drive on every path out unless dismissed after a verified
/// done (hardware.md §5).
class MotionGuard {
 public:
  explicit MotionGuard(devices::MotorController& drive) : drive_(drive) {}
  ~MotionGuard() {
    if (!dismissed_) drive_.stop();
  }
  MotionGuard(const MotionGuard&) = delete;
  MotionGuard& operator=(const MotionGuard&) = delete;
  void dismiss() { dismissed_ = true; }

 private:
  devices::MotorController& drive_;
  bool dismissed_ = false;
};

/// An exclusive flock on DIR/.lock for the whole run (a second drive-rover on the same dataset is
/// refused).
class DatasetLock {
 public:
  explicit DatasetLock(const fs::path& dir) {
    const fs::path p = dir / ".lock";
    fd_ = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutputError("cannot create the lock file", p.string());
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw InputError("the dataset is in use by another drive-rover (locked)", p.string());
    }
  }
  ~DatasetLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  DatasetLock(const DatasetLock&) = delete;
  DatasetLock& operator=(const DatasetLock&) = delete;

 private:
  int fd_ = -1;
};

std::string fmt(double v) { return io::format_double(v); }

/// The wheel move of a plan step, from the nominal rover geometry (hardware.md §1): a drive of
/// d turns each wheel by d/r, a turn of phi by -+phi (chi B / 2) / r; the rim speed and
/// acceleration become wheel rates.
devices::WheelMove wheel_move(const io::PlanStep& s, const sim::RoverConfig& rover) {
  const sim::WheelCommand c = s.kind == io::PlanStep::Kind::kDrive
                                  ? sim::drive_command(s.drive_m, rover)
                                  : sim::turn_command(s.turn_rad, rover);
  devices::WheelMove m;
  m.delta = {c.left_rad, c.right_rad};
  m.rate_rad_s = s.speed_mps / rover.wheel_radius;
  m.accel_rad_s2 = s.accel_mps2 / rover.wheel_radius;
  return m;
}

/// The whole plan against `safety:` before anything moves (hardware.md §5); exit 2 naming the line.
void check_plan_safety(const io::Plan& plan, const sim::RoverConfig& rover) {
  const sim::SafetyLimits& lim = rover.safety;
  double travel = 0.0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const io::PlanStep& s = plan.steps[i];
    const std::string where = "step " + std::to_string(i + 1) + ": ";
    if (s.kind == io::PlanStep::Kind::kApproach) {
      throw InputError(where + "'approach' steps need goal localization, which this build of "
                               "drive-rover does not run yet",
                       plan.source_file, s.line);
    }
    if (s.kind == io::PlanStep::Kind::kDrive && std::abs(s.drive_m) > lim.max_step_m) {
      throw InputError(where + "drive of " + fmt(s.drive_m) + " m exceeds safety.max_step_m " +
                           fmt(lim.max_step_m) + " of " + rover.source_file,
                       plan.source_file, s.line);
    }
    if (s.kind == io::PlanStep::Kind::kTurn && std::abs(s.turn_rad) * 180.0 / kPi > lim.max_turn_deg + 1e-9) {
      throw InputError(where + "turn of " + fmt(s.turn_rad * 180.0 / kPi) +
                           " deg exceeds safety.max_turn_deg " + fmt(lim.max_turn_deg) + " of " +
                           rover.source_file,
                       plan.source_file, s.line);
    }
    if (s.speed_mps > lim.max_speed_mps) {
      throw InputError(where + "speed " + fmt(s.speed_mps) + " m/s exceeds safety.max_speed_mps " +
                           fmt(lim.max_speed_mps) + " of " + rover.source_file,
                       plan.source_file, s.line);
    }
    travel += std::abs(s.drive_m) +
              std::abs(s.turn_rad) * 0.5 * rover.effective_track_factor * rover.track_width;
  }
  if (travel > lim.max_travel_m) {
    throw InputError("the plan's wheel travel " + fmt(travel) + " m exceeds safety.max_travel_m " +
                         fmt(lim.max_travel_m) + " of " + rover.source_file,
                     plan.source_file);
  }
}

/// Every step's wheel move against the drive's limits before anything moves (hardware.md §5):
/// finite, within what the drive can execute, and long enough for the encoders to measure
/// (DriveLimits::min_counts); exit 2 naming the plan line.
void check_plan_moves(const io::Plan& plan, const sim::RoverConfig& rover,
                      const devices::DriveLimits& limits) {
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const io::PlanStep& s = plan.steps[i];
    if (s.kind == io::PlanStep::Kind::kApproach) continue;
    const devices::WheelMove m = wheel_move(s, rover);
    const std::string problem = devices::move_problem(m, limits);
    if (problem.empty()) continue;
    const bool drive = s.kind == io::PlanStep::Kind::kDrive;
    std::string what = "step " + std::to_string(i + 1) + ": " +
                       (drive ? "drive of " + fmt(s.drive_m) + " m"
                              : "turn of " + fmt(s.turn_rad * 180.0 / kPi) + " deg") +
                       " cannot be commanded: " + problem;
    // The shortest step the encoders resolve, in the plan's unit.
    const double peak = std::max(std::abs(m.delta.left_rad), std::abs(m.delta.right_rad));
    const double value = drive ? std::abs(s.drive_m) : std::abs(s.turn_rad) * 180.0 / kPi;
    const double shortest = limits.min_counts * limits.rad_per_count() * value / peak;
    if (std::isfinite(shortest) && peak * limits.counts_per_rad() < limits.min_counts) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3g", shortest);
      what += "; the shortest " + std::string(drive ? "drive" : "turn") + " of this rover is " +
              buf + (drive ? " m" : " deg");
    }
    throw InputError(what + " (rover " + rover.source_file + ")", plan.source_file, s.line);
  }
}

/// --out before anything is read, moved or written (as io::check_output_path checks the other
/// tools' outputs): drive-rover creates the dataset directory itself, never its missing parents,
/// so a mistyped path is exit 2 and not a new tree. An existing --out is Dataset::create's (or,
/// with --resume, Dataset::open's) to judge.
void check_out_dir(const std::string& out) {
  fs::path dir(out);
  if (!dir.has_filename()) dir = dir.parent_path();  // "runs/p35/"
  std::error_code ec;
  if (fs::exists(fs::status(dir, ec))) return;
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  const fs::file_status st = fs::status(parent, ec);
  const std::string where = "--out: the parent directory '" + parent.string() + "'";
  if (!fs::exists(st)) {
    const char* why =
        " does not exist (drive-rover creates the dataset directory, not its parents)";
    throw UsageError(where + why, out);
  }
  if (!fs::is_directory(st)) throw UsageError(where + " is not a directory", out);
  if (::access(parent.c_str(), W_OK | X_OK) != 0) {
    throw UsageError(where + " is not writable (" + std::strerror(errno) + ")", out);
  }
}

/// Whether a name in frames/ or maps/ is one the tools write there: a step's file
/// ("000003_left.png", "000003.pcd", "000003.pcd.config.yaml"), or a temporary.
bool is_step_file(const std::string& name) {
  if (io::is_temporary_name(name)) return true;
  if (name.size() < 8) return false;
  for (std::size_t i = 0; i < 6; ++i) {
    if (name[i] < '0' || name[i] > '9') return false;
  }
  return name[6] == '_' || name[6] == '.';
}

/// The files of `dir` that the tools named as their outputs in the resolved configurations they
/// wrote there (`output:`, `plot:`, `disparity:` of every *.config.yaml; evaluate-trajectory's
/// plot has no sidecar of its own), by file name.
std::set<std::string> outputs_named_by_configs(const fs::path& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!io::ends_with(name, ".config.yaml") || !e.is_regular_file(ec)) continue;
    try {
      const YAML::Node node = io::load_yaml_file(e.path().string());
      if (!node.IsMap()) continue;
      for (const char* key : {"output", "plot", "disparity"}) {
        const YAML::Node v = node[key];
        if (v && v.IsScalar() && !v.Scalar().empty())
          names.insert(fs::path(v.Scalar()).filename().string());
      }
    } catch (const std::exception&) {
      // An unreadable configuration names nothing; the file itself is still a dataset file.
    }
  }
  return names;
}

/// The first entry (in name order) of a dataset directory that is not a dataset file, as
/// dataset-relative path, or nullopt: what drive-rover writes (dataset.yaml, rig.yaml, rover.yaml,
/// odometry.csv, events.log, groundtruth.tum, frames/, .lock), what the other tools write into a
/// dataset (maps/, registration.csv, trajectory files *.tum and their *.cov.csv, goal.yaml, every
/// <output> beside its <output>.config.yaml or named in one, and the *.config.yaml themselves),
/// a batch recipe's `<output>.log`, and temporaries of interrupted writes. frames/ and maps/ must
/// hold step files only.
std::optional<fs::path> first_foreign_entry(const fs::path& dir) {
  static const std::set<std::string> kFixed = {
      "dataset.yaml",     "rig.yaml",       io::kRoverFile,
      "odometry.csv",     "events.log",     "groundtruth.tum",
      "registration.csv", "trajectory.tum", "trajectory.cov.csv",
      "goal.yaml",        ".lock"};
  std::set<std::string> present;
  for (const auto& e : fs::directory_iterator(dir)) present.insert(e.path().filename().string());
  const std::set<std::string> named = outputs_named_by_configs(dir);
  const auto is_output = [&](const std::string& name) {
    if (kFixed.count(name) || named.count(name) || io::ends_with(name, ".config.yaml") ||
        io::ends_with(name, ".tum") || present.count(name + ".config.yaml") ||
        io::is_temporary_name(name)) {
      return true;
    }
    // "ekf.cov.csv", the covariance sidecar of "ekf.tum" (io::write_tum_with_sidecar).
    return io::ends_with(name, ".cov.csv") &&
           present.count(name.substr(0, name.size() - 8) + ".tum") > 0;
  };
  std::error_code ec;
  for (const std::string& name : present) {
    const fs::path path = dir / name;
    if (name == "frames" || name == "maps") {
      if (fs::is_symlink(fs::symlink_status(path, ec)) || !fs::is_directory(fs::status(path, ec)))
        return fs::path(name);
      std::set<std::string> inside;
      for (const auto& e : fs::directory_iterator(path))
        inside.insert(e.path().filename().string());
      for (const std::string& f : inside) {
        if (!is_step_file(f) || fs::is_directory(fs::symlink_status(path / f, ec)))
          return fs::path(name) / f;
      }
      continue;
    }
    if (fs::is_directory(fs::symlink_status(path, ec))) return fs::path(name);  // analysis/
    if (is_output(name)) continue;
    // make's `%/registration.csv: ... 2> $@.log` (hardware.md §6): the log of an output.
    if (io::ends_with(name, ".log") && is_output(name.substr(0, name.size() - 4))) continue;
    return fs::path(name);
  }
  return std::nullopt;
}

/// --force replaces a previous dataset, never what else the directory holds (hardware.md §5,
/// design.md "Files"): before anything is read, moved or written, an --out that is a dataset
/// (has dataset.yaml; anything else is Dataset::create's to refuse) must hold dataset files
/// only, and no other drive-rover may be recording into it (its lock). Exit 2 naming the first
/// other entry; nothing is deleted.
void check_force_replaces_dataset(const std::string& out) {
  const fs::path dir(out);
  std::error_code ec;
  if (!fs::is_directory(dir, ec) || !fs::exists(dir / "dataset.yaml", ec)) return;
  try {
    if (const std::optional<fs::path> foreign = first_foreign_entry(dir)) {
      throw InputError(
          "--force replaces a dataset only, and '" + foreign->generic_string() +
              "' is not a dataset file: move it out of the dataset (nothing was deleted)",
          (dir / *foreign).string());
    }
  } catch (const fs::filesystem_error& e) {
    throw InputError(std::string("--force: cannot list the dataset (") + e.code().message() +
                         "), nothing was deleted",
                     e.path1().string());
  }
  const fs::path lock = dir / ".lock";
  const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  ::close(fd);
  if (held) {
    throw InputError(
        "--force: the dataset is in use by another drive-rover (locked), nothing was deleted",
        lock.string());
  }
}

/// --start as "x,y,yaw_deg" in the map, checked before any file is read: three finite numbers,
/// the heading in [-360, 360] deg (a larger one is a typo, and 1e308 deg overflows to NaN poses);
/// nullopt for a name, which the world resolves. The InputErrors start with the option's key, so
/// OptionSet::validate names the flag or the --config key with its line.
std::optional<sim::StartPose> parse_start_numbers(const std::string& text) {
  if (text.find(',') == std::string::npos) return std::nullopt;
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(io::parse_double(item, "start", "", 0));
  // getline drops an empty last item: "0,0,0," would pass for three numbers.
  if (v.size() != 3 || text.back() == ',') throw InputError("start takes a name or x,y,yaw_deg");
  if (!(std::abs(v[2]) <= sim::WorldConfig::kMaxYawDeg)) {
    throw InputError("start: the heading yaw_deg " + fmt(v[2]) +
                     " must be in [-360, 360] deg (x,y,yaw_deg)");
  }
  return sim::StartPose{"custom", v[0], v[1], v[2]};
}

/// --start: a name from the world, or "x,y,yaw_deg" in the map.
sim::StartPose parse_start(const std::string& text, const sim::World& world) {
  if (std::optional<sim::StartPose> p = parse_start_numbers(text)) return *p;
  return world.start(text);
}

std::string fmt_m(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

/// The plan dead-reckoned from the start with the nominal geometry (a drive moves the rover along
/// its heading, a turn turns it in place) against the world's safe area (the start area: the map
/// less 1 m at each edge), before anything moves: a plan that drives the rover off the terrain is
/// refused (exit 2 naming the plan line of the first step that leaves it). Drives are straight
/// and the area convex, so the poses after each step decide. The true rover slips and turns
/// short of the plan; the sim drive faults if it still reaches the map's edge.
void check_plan_path(const io::Plan& plan, const sim::StartPose& start,
                     const sim::WorldConfig& world, const std::string& world_file) {
  double x = start.x_m;
  double y = start.y_m;
  double phi = start.yaw_deg * kPi / 180.0;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const io::PlanStep& s = plan.steps[i];
    if (s.kind == io::PlanStep::Kind::kDrive) {
      x += s.drive_m * std::cos(phi);
      y += s.drive_m * std::sin(phi);
    } else if (s.kind == io::PlanStep::Kind::kTurn) {
      phi += s.turn_rad;
    }
    if (world.inside_safe_area(x, y)) continue;
    throw InputError("step " + std::to_string(i + 1) +
                         ": the plan's dead-reckoned path leaves the world's safe area at (" +
                         fmt_m(x) + ", " + fmt_m(y) + ") m (start '" + start.name + "' at (" +
                         fmt_m(start.x_m) + ", " + fmt_m(start.y_m) + ") m): the map of " +
                         world_file + " is " + fmt(world.terrain.size_m) +
                         " m square about the origin, and the rover must keep |x| and |y| below " +
                         fmt(world.safe_half_extent_m()) + " m (1 m from its edge)",
                     plan.source_file, s.line);
  }
}

std::string kind_name(const io::PlanStep& s) {
  return s.kind == io::PlanStep::Kind::kDrive ? "drive" : s.kind == io::PlanStep::Kind::kTurn ? "turn" : "approach";
}

/// One drive-rover run: the devices, the clock, the plan and (when recording) the dataset.
class PlanRun {
 public:
  PlanRun(const sim::RoverConfig& rover, const io::Plan& plan, devices::RoverDeviceSet& devices,
          devices::Clock& clock, devices::SimSession* session)
      : rover_(rover), plan_(plan), dev_(devices), clock_(clock), session_(session) {}

  io::EventTime now() const {
    const std::int64_t t = clock_.now_mono_ns();
    return {t, clock_.wall_utc(t)};
  }

  void set_recorder(DatasetRecorder* recorder) { recorder_ = recorder; }

  /// Runs dataset step `step` (0: the start, no move; k: plan step k) and commits it when a
  /// recorder is set; returns its odometry row (and the true pose in `truth` for simulation).
  io::OdometryRow execute(long long step, std::optional<Eigen::Isometry3d>& truth) {
    devices::WheelRad after = dev_.drive->read();
    io::EventFields done_fields;
    double settle_s = 0.0;
    if (step > 0) {
      const io::PlanStep& s = plan_.steps[static_cast<std::size_t>(step - 1)];
      settle_s = s.settle_s;
      const double value = s.kind == io::PlanStep::Kind::kDrive ? s.drive_m : s.turn_rad * 180.0 / kPi;
      log_event(step, "step_start", {{"kind", kind_name(s)}, {"value", fmt(value)}});
      after = move(step, s);
      done_fields = {{"kind", kind_name(s)}, {"value", fmt(value)}};
    }
    clock_.sleep_for_s(settle_s);
    check_signal(step);
    const std::int64_t not_before = clock_.now_mono_ns();
    const devices::StereoFrame frames = dev_.cameras->grab(not_before, kGrabTimeoutS);
    log_event(step, "frame",
              {{"t_ns", std::to_string(frames.left.t_mono_ns)},
               {"seq", std::to_string(frames.left.sequence)},
               {"skew_ns", std::to_string(frames.skew_ns)}});
    io::OdometryRow row;
    row.step = step;
    row.time_s = static_cast<double>(frames.left.t_mono_ns) * 1e-9;
    row.left_rad = after.left_rad;
    row.right_rad = after.right_rad;
    truth.reset();
    if (session_) truth = session_->T_world_rover();
    if (recorder_) {
      done_fields.insert(done_fields.end(), {{"time_s", fmt(row.time_s)},
                                             {"left_rad", fmt(row.left_rad)},
                                             {"right_rad", fmt(row.right_rad)}});
      recorder_->commit_step(step, frames, row, truth, now(), done_fields);
    }
    return row;
  }

  /// Runs dataset steps from `first` on, at most `max_steps` plan steps (-1: to the end of the
  /// plan; step 0, the start, is not a plan step), then journals run_done or run_paused.
  void run_steps(long long first, int max_steps) {
    const long long n_plan = static_cast<long long>(plan_.steps.size());
    const long long last = max_steps < 0 ? n_plan : std::min(n_plan, std::max(first - 1, 0LL) + max_steps);
    ProgressBar progress("steps", static_cast<std::size_t>(std::max(1LL, last - first + 1)));
    for (long long k = first; k <= last; ++k) {
      std::optional<Eigen::Isometry3d> truth;
      execute(k, truth);
      progress.tick(io::step_stem(k));
    }
    progress.finish();
    log_event(std::nullopt, last == n_plan ? "run_done" : "run_paused", {{"steps", std::to_string(last)}});
    if (last < n_plan) {
      log_info("stopped after step ", last, " of ", n_plan, " (--max-steps); --resume continues");
    }
  }

  void log_event(std::optional<long long> step, const std::string& event, const io::EventFields& f) {
    if (recorder_) recorder_->journal().append(now(), step, event, f);
  }

  /// Stops everything, journals the fault and throws (exit 1). Faults latch: the run ends.
  /// `reason` is the journal's token; `detail`, when given, what a device said (its words go to
  /// stderr, and into the record as a token).
  [[noreturn]] void fault(long long step, const std::string& reason, const std::string& detail = {},
                          const std::string& next = "continue with --resume") {
    dev_.stop_all();
    io::EventFields fields = {{"reason", reason}};
    if (!detail.empty()) fields.emplace_back("detail", journal_token(detail));
    try {
      log_event(step, "fault", fields);
    } catch (const std::exception&) {
    }
    throw ComputationError("fault at step " + std::to_string(step) + ": " +
                           (detail.empty() ? reason : detail) + " (the motors are stopped; " +
                           next + ")");
  }

 private:
  /// Free text as one events.log token: no spaces, tabs, newlines or '='.
  static std::string journal_token(const std::string& text) {
    std::string t;
    for (const char c : text) {
      const bool plain = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' ||
                         c == ',' || c == '(' || c == ')' || c == ':' || c == '|';
      if (plain) {
        t += c;
      } else if (t.empty() || t.back() != '_') {
        t += '_';
      }
    }
    return t.empty() ? "-" : t.substr(0, 200);
  }

  /// A call into the drive whose failure (a device fault: ComputationError) is journalled as a
  /// fault of `step`, with everything stopped (hardware.md §5: faults latch, exit 1).
  template <typename F>
  auto drive_call(long long step, F&& call) -> decltype(call()) {
    try {
      return call();
    } catch (const devices::WorldEdgeError& e) {
      // The plan, as the rover really drives it, leaves the world: resuming would meet the edge
      // again.
      fault(step, "drive_fault", e.message(),
            "the plan leaves the world from here: shorten it before --resume");
    } catch (const ComputationError& e) {
      fault(step, "drive_fault", e.message());
    }
  }

  void check_signal(long long step) {
    if (g_stop_signal != 0) {
      fault(step, g_stop_signal == SIGINT ? "interrupted_by_SIGINT"
                  : g_stop_signal == SIGTERM ? "terminated_by_SIGTERM" : "hangup_SIGHUP");
    }
  }

  /// The stop-and-go move of hardware.md §2.1: before counts, command, poll until done with a
  /// deadline and stall detection, after counts, the shortfall check.
  devices::WheelRad move(long long step, const io::PlanStep& s) {
    const devices::WheelRad before = dev_.drive->read();
    const devices::WheelMove m = wheel_move(s, rover_);
    // Checked for the whole plan up front (check_plan_moves); again here, before the command.
    if (const std::string problem = devices::move_problem(m, devices::drive_limits(rover_));
        !problem.empty()) {
      throw InputError(
          "step " + std::to_string(step) + ": the move cannot be commanded: " + problem,
          plan_.source_file, s.line);
    }
    log_event(step, "move_cmd",
              {{"left_before", fmt(before.left_rad)}, {"right_before", fmt(before.right_rad)},
               {"dleft", fmt(m.delta.left_rad)}, {"dright", fmt(m.delta.right_rad)}});
    const double peak = std::max(std::abs(m.delta.left_rad), std::abs(m.delta.right_rad));
    const double planned_s = peak / m.rate_rad_s + m.rate_rad_s / m.accel_rad_s2;
    const std::int64_t t0 = clock_.now_mono_ns();
    const std::int64_t deadline =
        t0 + static_cast<std::int64_t>((rover_.safety.deadline_factor * planned_s + 1.0) * 1e9);
    // Still encoders are a stall only where the profile should have moved them (StallDetector):
    // at the slowest speeds and ramps the plan allows, a count can take longer than stall_s.
    devices::StallDetector stall(m, devices::drive_limits(rover_), rover_.safety.stall_s, before);
    MotionGuard guard(*dev_.drive);
    drive_call(step, [&] { dev_.drive->start_move(m); });
    while (drive_call(step, [&] { return dev_.drive->poll(); }) == devices::MoveState::kRunning) {
      check_signal(step);
      clock_.sleep_for_s(kPollPeriodS);
      const std::int64_t t = clock_.now_mono_ns();
      const devices::WheelRad w = drive_call(step, [&] { return dev_.drive->read(); });
      if (stall.update(static_cast<double>(t - t0) * 1e-9, w)) {
        char still[32];
        std::snprintf(still, sizeof still, "%.3g", stall.still_s());
        fault(step, "stall_encoders_still_for_" + std::string(still) + "s");
      }
      if (t > deadline) fault(step, "deadline_move_not_done_in_" + fmt((deadline - t0) * 1e-9) + "s");
    }
    const devices::WheelRad after = dev_.drive->read();
    guard.dismiss();
    // Shortfall of the encoders against the command (hardware.md §2.1: 2 % logged, 20 % a fault).
    double shortfall = 0.0;
    for (const auto& [cmd, got] : {std::pair{m.delta.left_rad, after.left_rad - before.left_rad},
                                   std::pair{m.delta.right_rad, after.right_rad - before.right_rad}}) {
      if (std::abs(cmd) > 0.0) shortfall = std::max(shortfall, 1.0 - got / cmd);
    }
    log_event(step, "move_done",
              {{"left_after", fmt(after.left_rad)}, {"right_after", fmt(after.right_rad)},
               {"duration_s", fmt(static_cast<double>(clock_.now_mono_ns() - t0) * 1e-9)}});
    if (shortfall > 0.20) fault(step, "move_short_by_" + fmt(100.0 * shortfall) + "%");
    if (shortfall > 0.02) {
      log_event(step, "move_short", {{"percent", fmt(100.0 * shortfall)}});
      log_warning("step ", step, ": the move came out ", 100.0 * shortfall, " % short");
    }
    return after;
  }

  const sim::RoverConfig& rover_;
  const io::Plan& plan_;
  devices::RoverDeviceSet& dev_;
  devices::Clock& clock_;
  devices::SimSession* session_;
  DatasetRecorder* recorder_ = nullptr;
};

/// The committed steps of an interrupted run (hardware.md §5, resume steps 1-3), read without
/// writing anything: the journal's records (a torn last line is reported, and repaired only once
/// every check has passed), the run's identity, and the step_done records with their odometry.
struct ResumeState {
  std::vector<io::EventRecord> done;      // step_done records, steps 0..k
  std::vector<io::OdometryRow> rows;      // their odometry, as journalled
  std::optional<io::PartialRecord> torn;  // the torn last line, to repair
};

std::string required_field(const io::EventRecord& r, const char* key, const fs::path& journal) {
  const std::optional<std::string> v = r.field(key);
  if (!v) {
    throw InputError(std::string("record without '") + key + "'", journal.string(), r.line);
  }
  return *v;
}

ResumeState read_resume_state(const fs::path& dir,
                              const std::map<std::string, std::string>& identity) {
  ResumeState st;
  const fs::path journal = dir / "events.log";
  if (!fs::exists(journal)) throw InputError("nothing to resume: no events.log", dir.string());
  io::EventLogContents log = io::read_event_log(journal);
  st.torn = std::move(log.partial);
  bool seen_start = false;
  for (const io::EventRecord& r : log.records) {
    if (r.event == "run_start" && !seen_start) {
      seen_start = true;
      for (const auto& [key, want] : identity) {
        const std::string have = r.field(key).value_or("");
        if (have != want) {
          throw InputError("cannot resume: " + key + " differs from the interrupted run's (" +
                               have + " there, " + want + " now)",
                           journal.string(), r.line);
        }
      }
    }
    if (r.event != "step_done") continue;
    if (!r.step || *r.step != static_cast<long long>(st.done.size())) {
      throw InputError("step_done records are not the steps 0, 1, 2, ... in order",
                       journal.string(), r.line);
    }
    io::OdometryRow row;
    row.step = *r.step;
    row.time_s =
        io::parse_double(required_field(r, "time_s", journal), "time_s", journal.string(), r.line);
    row.left_rad = io::parse_double(required_field(r, "left_rad", journal), "left_rad",
                                    journal.string(), r.line);
    row.right_rad = io::parse_double(required_field(r, "right_rad", journal), "right_rad",
                                     journal.string(), r.line);
    st.done.push_back(r);
    st.rows.push_back(row);
  }
  if (!seen_start)
    throw InputError("cannot resume: the journal has no run_start record", journal.string());
  return st;
}

/// What the journal says was committed must be there before a resume moves or writes anything
/// (hardware.md §5: a step with step_done happened, and its images were durably written before
/// it, so a missing one is damage, not an interruption; the resume procedure redoes only steps
/// without step_done, and odometry.csv and groundtruth.tum it rebuilds from the journal): the
/// dataset's rig.yaml and rover copy, and both images of every committed step, present, decodable
/// and of the rig's size. Exit 2 naming the file.
void check_committed_files(const io::Dataset& dataset, const ResumeState& st) {
  camera::StereoRig rig;
  try {
    rig = camera::read_stereo_rig(dataset.rig_path().string());
  } catch (const InputError& e) {
    throw InputError("cannot resume: the dataset's rig: " + e.message(), e.file(), e.line());
  }
  if (dataset.info().rover == io::kRoverFile) {
    try {
      io::read_input_text((dataset.dir() / io::kRoverFile).string());
    } catch (const InputError& e) {
      throw InputError("cannot resume: the dataset's copy of the rover config: " + e.message(),
                       e.file(), e.line());
    }
  }
  for (std::size_t i = 0; i < st.done.size(); ++i) {
    const long long step = *st.done[i].step;
    const std::string committed =
        "step " + std::to_string(step) +
        " is committed (step_done at events.log:" + std::to_string(st.done[i].line) + ")";
    for (const io::Camera camera : {io::Camera::kLeft, io::Camera::kRight}) {
      const bool left = camera == io::Camera::kLeft;
      const char* side = left ? "left" : "right";
      const fs::path path = dataset.frame_path(step, camera);
      std::error_code ec;
      if (!fs::is_regular_file(path, ec)) {
        throw InputError("cannot resume: " + committed + " but its " + side +
                             " image is missing (a resume redoes only uncommitted steps: restore "
                             "the file, or record the dataset again)",
                         path.string());
      }
      cv::Mat image;
      try {
        image = io::read_image(path.string());
      } catch (const InputError& e) {
        throw InputError("cannot resume: " + committed + " but its " + side +
                             " image is unreadable: " + e.message(),
                         path.string());
      }
      const camera::CameraModel& model = left ? *rig.left.model : *rig.right.model;
      if (image.cols != model.width() || image.rows != model.height()) {
        throw InputError("cannot resume: " + committed + " but its " + side + " image is " +
                             std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                             ", not the " + std::to_string(model.width()) + "x" +
                             std::to_string(model.height()) + " of rig.yaml's " + side + " camera",
                         path.string());
      }
    }
  }
}

/// Deletes what an interrupted step left: temporary files and frames of uncommitted steps.
int remove_uncommitted(const fs::path& dir, long long last_committed) {
  int removed = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "frames", ec)) {
    const std::string name = e.path().filename().string();
    bool drop = name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0;
    if (!drop && name.size() >= 6) {
      long long step = -1;
      try {
        step = std::stoll(name.substr(0, 6));
      } catch (const std::exception&) {
        step = -1;
      }
      drop = step > last_committed;
    }
    if (drop) {
      fs::remove(e.path());
      ++removed;
    }
  }
  for (const char* f : {"odometry.csv.tmp", "groundtruth.tum.tmp"}) {
    if (fs::remove(dir / f, ec)) ++removed;
  }
  return removed;
}

int check_mode(const std::string& dir) {
  const io::DatasetCheckReport report = check_dataset_and_configs(dir);
  if (report.ok()) {
    std::cout << dir << ": ok, " << report.steps << " steps, " << report.frames << " frames, "
              << report.maps << " range maps\n";
    return kExitOk;
  }
  // The problems are the check's output (stdout, one per line); stderr gets the one error line.
  for (const io::DatasetProblem& p : report.problems) std::cout << io::describe(p) << '\n';
  throw InputError("the dataset has " + std::to_string(report.problems.size()) +
                       " problem(s), the first: " + io::describe(report.problems.front()),
                   dir);
}

constexpr const char* kSummary =
    "Runs a plan step by step on the rover's devices (read encoders, move, settle, grab "
    "a stereo pair, log)\nand records a dataset (design.md); the rover config chooses "
    "the backends (this build: sim).";

/// Every option of drive-rover, bound to the fields of `o` (their in-class values the
/// defaults).
void declare_options(OptionSet& opts, DriveRoverOptions& o) {
  opts.add("rover", &o.rover, "rover config YAML (geometry, devices, safety; sim: block)");
  opts.add("plan", &o.plan, "plan YAML (steps of drive_m / turn_deg)");
  opts.add("out", &o.out, "dataset directory to write");
  opts.alias("o", "out");
  opts.add("seed", &o.seed, "simulation seed: slip, dig-in and camera noise");
  opts.add("start", &o.start,
           "simulation: start pose, a name from the world's starts or x,y,yaw_deg (yaw in "
           "[-360, 360])");
  opts.add("world", &o.world, "simulation: world YAML (default: the rover's sim.world)");
  opts.add("resume", &o.resume, "continue an interrupted run of the same plan in --out");
  opts.add("force", &o.force,
           "replace a previous dataset in --out (refused if it holds anything but dataset files)");
  opts.add("arm", &o.arm, "allow motion on hardware (sim backends need none)");
  opts.add("preflight-only", &o.preflight_only, "check the devices and the plan; move and write nothing");
  opts.add("max-steps", &o.max_steps, "run at most this many plan steps now (-1: all); --resume continues");
  opts.add("check", &o.check, "validate the dataset in this directory and exit (0 ok, 2 problems)");
  opts.set_example(
      "drive-rover --rover data/rovers/srr-sim.yaml --plan data/plans/paper-35.yaml --out runs/p35");
}

/// The checks of the parsed options before any file is read: their values, one against
/// another, and on a command line (OptionSet::from_command_line) that the run's files are
/// given and --out can be made. Nothing for --check DIR, which takes no other option.
void check_options(const DriveRoverOptions& o, const OptionSet& opts) {
  if (!o.check.empty()) return;
  if (opts.from_command_line()) {
    for (const char* key : {"rover", "plan", "out"}) {
      if (!opts.given(key))
        throw UsageError(std::string("--") + key + " is required (or give --check DIR)");
    }
  }
  if ((opts.from_command_line() && o.out.empty()) || io::is_stdio(o.out)) {
    throw UsageError("--out must name a dataset directory ('" + o.out +
                     "': a dataset is a directory of files, it cannot go to standard output)");
  }
  if (o.resume && o.force) opts.conflict("--resume and --force conflict", {"resume", "force"});
  opts.validate([&] {  // named as the flag, or as the config key with its line
    if (o.max_steps < -1) throw InputError("max_steps must be -1 (all) or >= 0");
    parse_start_numbers(o.start);
  });
  if (opts.from_command_line()) {
    check_out_dir(o.out);
    if (o.force) check_force_replaces_dataset(o.out);
  }
}

int drive(int argc, char** argv) {
  DriveRoverOptions o;
  OptionSet opts(kTool, kSummary);
  declare_options(opts, o);
  if (!opts.parse(argc, argv)) return kExitOk;
  check_options(o, opts);
  if (!o.check.empty()) return check_mode(o.check);

  const sim::RoverConfig rover = sim::read_rover_config(o.rover);
  const io::Plan plan = io::read_plan(o.plan);
  check_plan_safety(plan, rover);
  check_plan_moves(plan, rover, devices::drive_limits(rover));
  const bool simulated = devices::is_simulated(rover);
  if (!simulated && !o.arm && !plan.steps.empty()) {
    throw UsageError("hardware backends move only with --arm");
  }

  // The simulated world, rig and shared session of the sim backends.
  const std::string rig_path = rover.resolve(rover.rig);
  camera::StereoRig rig = camera::read_stereo_rig(rig_path);
  std::optional<sim::World> world;
  std::optional<devices::SimSession> session;
  std::string world_path = o.world;
  if (simulated) {
    if (world_path.empty()) {
      if (!rover.sim || rover.sim->world.empty()) {
        throw InputError("a simulated rover needs sim.world (or --world)", rover.source_file);
      }
      world_path = rover.resolve(rover.sim->world);
    }
    world.emplace(sim::World::from_file(world_path));
    sim::StartPose start;
    try {
      start = parse_start(o.start, *world);
      world->config().check_start(start);
    } catch (const InputError& e) {
      throw InputError("--start: " + e.message(), world_path);  // the world it is looked up in
    }
    check_plan_path(plan, start, world->config(), world_path);
    const std::uint64_t seed = o.seed + (rover.sim ? rover.sim->seed_offset : 0);
    session.emplace(rover, *world, rig, start, seed);
  } else if (opts.given("start") || opts.given("world")) {
    std::vector<std::string> given;  // named as the user gave them
    for (const char* name : {"start", "world"}) {
      if (opts.given(name)) given.emplace_back(name);
    }
    opts.conflict("--start and --world apply to simulated rovers only", given);
  }
  devices::SimClock* sim_clock = session ? &session->clock() : nullptr;
  devices::SystemClock system_clock;
  devices::Clock& clock = sim_clock ? static_cast<devices::Clock&>(*sim_clock) : system_clock;

  // What identifies the run: a resume must match it (hardware.md §5, resume step 2).
  const std::string rover_sha = io::sha256_file_hex(o.rover);
  const std::map<std::string, std::string> identity = {
      {"plan_sha256", plan.sha256},
      {"rover_sha256", rover_sha},
      {"seed", std::to_string(o.seed)},
      {"start", o.start},
      {"world_sha256", simulated ? io::sha256_file_hex(world_path) : "-"}};

  // A resume checks the dataset before any device is opened: the lock, the journal (read only),
  // the run's identity and every committed step's files. Nothing is written or moved until they
  // pass.
  const fs::path dir = o.out;
  std::optional<DatasetLock> lock;
  ResumeState resumed;
  if (o.resume) {
    const io::Dataset dataset = io::Dataset::open(dir);  // checks dataset.yaml
    lock.emplace(dir);
    resumed = read_resume_state(dir, identity);
    check_committed_files(dataset, resumed);
  }

  devices::RoverDeviceSet dev = devices::make_devices(rover, session ? &*session : nullptr);
  SignalScope signals;
  // Pre-flight (hardware.md §5): open and identify every device; nothing moves.
  dev.drive->open();
  dev.cameras->open();
  if (dev.arm) dev.arm->open();
  for (devices::Device* d : {static_cast<devices::Device*>(dev.drive.get()),
                             static_cast<devices::Device*>(dev.cameras.get()),
                             static_cast<devices::Device*>(dev.arm.get())}) {
    if (!d) continue;
    const devices::DeviceHealth h = d->health();
    if (!h.ok) throw ComputationError("pre-flight: " + h.detail);
    if (h.battery_v > 0.0 && h.battery_v < rover.safety.min_battery_v) {
      throw ComputationError("pre-flight: battery " + fmt(h.battery_v) + " V is below safety.min_battery_v");
    }
  }
  log_info("pre-flight ok: ", plan.steps.size(), " steps, ", fmt(plan.total_drive_m()), " m of drives, ",
           fmt(plan.total_turn_rad() * 180.0 / kPi), " deg of turns (", dev.drive->backend(), " backends)");
  if (o.preflight_only) return kExitOk;
  if (simulated || o.arm) {
    dev.drive->arm();
    if (dev.arm) dev.arm->arm();
  }

  PlanRun run(rover, plan, dev, clock, session ? &*session : nullptr);
  if (o.resume) {
    const long long last = static_cast<long long>(resumed.done.size()) - 1;
    // Restore the true state of the simulation by re-running the committed steps (it is
    // deterministic), checking that they reproduce the journal's odometry; nothing is written
    // yet. Hardware does not redo committed steps (hardware.md §5, resume step 6): its odometry is
    // the journal's.
    std::vector<std::string> truth_lines;
    if (session) {
      session->skip_rendering = true;
      for (long long k = 0; k <= last; ++k) {
        std::optional<Eigen::Isometry3d> truth;
        const io::OdometryRow row = run.execute(k, truth);
        if (format_odometry_row(row) !=
            format_odometry_row(resumed.rows[static_cast<std::size_t>(k)])) {
          throw ComputationError("resume: re-running step " + std::to_string(k) +
                                 " does not reproduce the journal (different build or world?)");
        }
        if (truth) truth_lines.push_back(format_tum_line(row.time_s, *truth));
      }
      session->skip_rendering = false;
    }
    // Resume steps 1 and 3: truncate the torn last record, delete what uncommitted steps left,
    // and rebuild odometry.csv (and the ground truth) from the committed steps, atomically.
    std::string torn = "none";
    if (resumed.torn) {
      if (const std::optional<io::PartialRecord> p = io::repair_event_log(dir / "events.log")) {
        torn = "line" + std::to_string(p->line);
        log_warning("resume: removed a torn last record of events.log (line ", p->line, ": ",
                    p->reason, ")");
      }
    }
    const int removed = remove_uncommitted(dir, last);
    io::write_odometry_csv(resumed.rows, (dir / "odometry.csv").string());
    if (session) {
      io::write_text_atomically(dir / "groundtruth.tum", [&](std::ostream& out) {
        out << "# timestamp tx ty tz qx qy qz qw\n";
        for (const std::string& l : truth_lines) out << l << '\n';
      });
    }
    const long long first_step = last + 1;
    DatasetRecorder recorder(dir, session.has_value());
    run.set_recorder(&recorder);
    run.log_event(std::nullopt, "resume",
                  {{"from_step", std::to_string(first_step)},
                   {"removed_files", std::to_string(removed)},
                   {"torn_record", torn}});
    log_info("resuming at step ", first_step, " (", removed, " uncommitted file(s) removed)");
    run.run_steps(first_step, o.max_steps);
    return kExitOk;
  }

  // The rover config goes into the dataset byte for byte (its SHA-256 is dataset.yaml's
  // rover_sha256), so that the tools reading the dataset (register, fuse-odometry, through
  // Dataset::rover_path) need nothing outside it. Read before anything is written.
  const std::string rover_bytes = io::read_input_text(o.rover);
  if (io::sha256_hex(rover_bytes) != rover_sha) {
    throw InputError("the rover config changed while drive-rover read it", o.rover);
  }
  io::DatasetInfo info;
  info.source = simulated ? "simulation" : "hardware";
  info.rover = io::kRoverFile;  // the copy below: the dataset is self-contained
  info.plan = o.plan;
  info.seed = o.seed;
  info.start_time = clock.wall_utc(clock.now_mono_ns());
  info.tool_version = version_string();
  info.plan_sha256 = plan.sha256;
  info.rover_sha256 = rover_sha;
  io::Dataset::create(dir, info, o.force);
  lock.emplace(dir);
  camera::write_stereo_rig(rig, (dir / "rig.yaml").string());
  io::write_binary_atomically(dir / io::kRoverFile, [&](std::ostream& out) { out << rover_bytes; });
  // The resolved options inside the dataset: `drive-rover --config DIR/drive-rover.config.yaml`
  // replays the run (into another --out, or with --force).
  opts.write_resolved_config((dir / "drive-rover").string());
  DatasetRecorder recorder(dir, session.has_value());
  run.set_recorder(&recorder);
  io::EventFields start_fields(identity.begin(), identity.end());
  start_fields.insert(start_fields.begin(), {{"tool", kTool}, {"version", version_string()},
                                             {"backend", dev.drive->backend()}});
  for (auto& [k, v] : start_fields) {
    for (char& c : v) {
      if (c == ' ' || c == '=') c = '_';
    }
  }
  run.log_event(std::nullopt, "run_start", start_fields);
  run.run_steps(0, o.max_steps);
  return kExitOk;
}

}  // namespace

int run_drive_rover(int argc, char** argv) {
  return run_guarded(kTool, [&] { return drive(argc, argv); });
}

void check_drive_rover_config(const std::string& text, const std::string& file) {
  DriveRoverOptions o;
  OptionSet opts(kTool, kSummary);
  declare_options(opts, o);
  opts.check_config(text, file, [&] { check_options(o, opts); });
}

}  // namespace roverkit::cli
