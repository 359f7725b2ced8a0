#include "roverkit/io/dataset.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <ostream>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/sha256.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::io {

namespace fs = std::filesystem;

std::string step_stem(long long step) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06lld", step);
  return buf;
}

std::string format_utc_ns(std::int64_t unix_ns) {
  std::int64_t sec = unix_ns / 1000000000;
  std::int64_t ms = (unix_ns % 1000000000) / 1000000;
  if (ms < 0) {
    ms += 1000;
    sec -= 1;
  }
  const std::time_t t = static_cast<std::time_t>(sec);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

std::string utc_timestamp() {
  const auto now = std::chrono::system_clock::now();
  return format_utc_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count());
}

void write_dataset_info(const DatasetInfo& info, const fs::path& path) {
  write_text_atomically(path, [&](std::ostream& out) {
    YAML::Emitter e;
    configure_emitter(e);
    e << YAML::BeginMap;
    e << YAML::Key << "source" << YAML::Value << info.source;
    e << YAML::Key << "rover" << YAML::Value << info.rover;
    e << YAML::Key << "rig" << YAML::Value << info.rig;
    e << YAML::Key << "plan" << YAML::Value << info.plan;
    e << YAML::Key << "seed" << YAML::Value << info.seed;
    e << YAML::Key << "start_time" << YAML::Value << info.start_time;
    e << YAML::Key << "tool_version" << YAML::Value << info.tool_version;
    if (!info.plan_sha256.empty()) e << YAML::Key << "plan_sha256" << YAML::Value << info.plan_sha256;
    if (!info.rover_sha256.empty()) e << YAML::Key << "rover_sha256" << YAML::Value << info.rover_sha256;
    e << YAML::EndMap;
    out << "# roverkit dataset: what made it (design.md, Files)\n" << e.c_str() << '\n';
  });
}

DatasetInfo read_dataset_info(const fs::path& path) {
  YamlMap m(load_yaml_file(path.string()), path.string());
  DatasetInfo info;
  info.source = m.get_string("source");
  if (info.source != "hardware" && info.source != "simulation") {
    throw InputError("'source' must be hardware or simulation", path.string(),
                     yaml_line(m.node()["source"]));
  }
  info.rover = m.get_string("rover", "");
  info.rig = m.get_string("rig", "rig.yaml");
  info.plan = m.get_string("plan", "");
  // The seed is a uint64 (get_int would reject what write_dataset_info writes above 2^31).
  const YAML::Node seed = m.get_node("seed");
  if (seed.IsDefined() && !seed.IsNull()) {
    const std::string s = seed.IsScalar() ? seed.Scalar() : std::string();
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), info.seed);
    if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) {
      throw InputError("'seed' must be an integer >= 0", path.string(), yaml_line(seed));
    }
  }
  info.start_time = m.get_string("start_time", "");
  info.tool_version = m.get_string("tool_version", "");
  // Optional (files written before they existed lack them); when present, a real hash.
  const auto read_hash = [&](const char* key) {
    const std::string hash = m.get_string(key, "");
    if (m.has(key) && !is_sha256_hex(hash)) {
      throw InputError(std::string("'") + key + "' must be 64 lower-case hex digits (a SHA-256)",
                       path.string(), yaml_line(m.node()[key]));
    }
    return hash;
  };
  info.plan_sha256 = read_hash("plan_sha256");
  info.rover_sha256 = read_hash("rover_sha256");
  m.finish();
  return info;
}

Dataset Dataset::open(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError("not a dataset directory", dir.string());
  Dataset d;
  d.dir_ = dir;
  if (!fs::exists(d.info_path(), ec)) {
    throw InputError("not a dataset (no dataset.yaml)", dir.string());
  }
  d.info_ = read_dataset_info(d.info_path());
  return d;
}

Dataset Dataset::create(const fs::path& dir, const DatasetInfo& info, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw InputError("exists and is not a directory", dir.string());
    if (!fs::is_empty(dir, ec)) {
      if (!force) {
        throw InputError("dataset directory exists and is not empty (use --force to replace it)",
                         dir.string());
      }
      // --force replaces a dataset, never an arbitrary directory (a mistyped --out $HOME).
      if (!fs::exists(dir / "dataset.yaml", ec)) {
        throw InputError("not a dataset (no dataset.yaml): refusing to delete its contents",
                         dir.string());
      }
      for (const auto& entry : fs::directory_iterator(dir)) fs::remove_all(entry.path());
    }
  }
  fs::create_directories(dir / "frames", ec);
  if (ec) throw OutputError("cannot create the dataset directory (" + ec.message() + ")", dir.string());
  Dataset d;
  d.dir_ = dir;
  d.info_ = info;
  write_dataset_info(info, d.info_path());
  return d;
}

namespace {
// dataset.yaml's relative paths: beside dataset.yaml first, else (older datasets) as written.
fs::path resolve_in_dataset(const fs::path& dir, const std::string& written) {
  if (written.empty()) return {};
  const fs::path p(written);
  if (p.is_absolute()) return p;
  const fs::path inside = dir / p;
  std::error_code ec;
  // What drive-rover writes is always inside (a missing copy is reported there, never replaced
  // by some rover.yaml of the current directory).
  if (written == kRoverFile || fs::exists(inside, ec)) return inside;
  return p;
}
}  // namespace

fs::path Dataset::rover_path() const { return resolve_in_dataset(dir_, info_.rover); }

fs::path Dataset::plan_path() const { return resolve_in_dataset(dir_, info_.plan); }

fs::path Dataset::frame_path(long long step, Camera camera) const {
  return dir_ / "frames" / (step_stem(step) + (camera == Camera::kLeft ? "_left.png" : "_right.png"));
}

fs::path Dataset::map_path(long long step) const { return dir_ / "maps" / (step_stem(step) + ".pcd"); }

namespace {
// Steps whose file name is "<6+ digits><suffix>" in `dir`.
std::vector<long long> steps_with_suffix(const fs::path& dir, const std::string& suffix) {
  std::vector<long long> steps;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return steps;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string digits = name.substr(0, name.size() - suffix.size());
    if (digits.size() < 6 || digits.size() > 18 ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;  // (more than 18 digits would overflow stoll)
    }
    const long long step = std::stoll(digits);
    // Only the name the dataset itself gives the step ("0000003.pcd" would be a second step 3).
    if (step_stem(step) != digits) continue;
    steps.push_back(step);
  }
  std::sort(steps.begin(), steps.end());
  return steps;
}
}  // namespace

std::vector<long long> Dataset::frame_steps() const {
  const std::vector<long long> left = steps_with_suffix(dir_ / "frames", "_left.png");
  const std::vector<long long> right = steps_with_suffix(dir_ / "frames", "_right.png");
  std::vector<long long> both;
  std::set_intersection(left.begin(), left.end(), right.begin(), right.end(),
                        std::back_inserter(both));
  return both;
}

std::vector<long long> Dataset::map_steps() const { return steps_with_suffix(dir_ / "maps", ".pcd"); }

std::vector<NamedPath> Dataset::recorded_files() const {
  std::vector<NamedPath> out;
  const auto add = [&](const fs::path& p) {
    const std::string inside = p.lexically_relative(dir_).generic_string();
    out.push_back(
        {p.string(), inside.empty() || inside.rfind("..", 0) == 0
                         ? "the dataset's " + p.filename().string() + " (" + p.string() + ")"
                         : "the dataset's " + inside});
  };
  add(info_path());
  add(rig_path());
  add(rover_path());
  add(odometry_path());
  add(events_path());
  add(groundtruth_path());
  for (const char* sub : {"frames", "maps"}) {
    std::error_code ec;
    for (fs::directory_iterator it(dir_ / sub, ec), end; !ec && it != end; it.increment(ec)) {
      std::error_code type_ec;
      if (it->is_regular_file(type_ec)) add(it->path());
    }
  }
  return out;
}

}  // namespace roverkit::io
