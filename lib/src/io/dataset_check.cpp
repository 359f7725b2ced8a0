#include "roverkit/io/dataset_check.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/core/trajectory.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/csv.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/event_log.hpp"
#include "roverkit/io/image_io.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/io/sha256.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/trajectory_io.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::io {

namespace fs = std::filesystem;

namespace {

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// "000012_left.png" -> (12, left); nullopt for any other name.
struct FrameName {
  long long step;
  bool left;
};
std::optional<FrameName> parse_frame_name(const std::string& name) {
  for (const bool left : {true, false}) {
    const std::string_view suffix = left ? "_left.png" : "_right.png";
    if (!ends_with(name, suffix)) continue;
    const std::string_view digits = std::string_view(name).substr(0, name.size() - suffix.size());
    if (digits.size() < 6 || digits.size() > 18 || !all_digits(digits)) return std::nullopt;
    return FrameName{std::stoll(std::string(digits)), left};
  }
  return std::nullopt;
}

// Empty when the file starts with the PNG signature, else what is wrong.
std::string png_problem(const fs::path& path) {
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::ifstream in(path, std::ios::binary);
  if (!in) return "cannot be opened";
  char head[8] = {};
  in.read(head, 8);
  if (in.gcount() == 0) return "is empty";
  if (in.gcount() < 8 || std::memcmp(head, kSignature, 8) != 0) return "is not a PNG file";
  return {};
}

std::string steps_text(long long from, long long to) {
  return from == to ? "step " + std::to_string(from) + " is"
                    : "steps " + std::to_string(from) + " to " + std::to_string(to) + " are";
}

class Checker {
 public:
  explicit Checker(fs::path dir) : dir_(std::move(dir)) {}

  DatasetCheckReport run() {
    std::error_code ec;
    if (!fs::is_directory(dir_, ec)) {
      add(dir_, 0, fs::exists(dir_, ec) ? "not a directory" : "no such dataset directory");
      return std::move(report_);
    }
    guarded(dir_ / "dataset.yaml", [&] { check_info(); });
    guarded(dir_ / "odometry.csv", [&] { check_odometry(); });
    guarded(dir_ / "frames", [&] { check_frames(); });
    guarded(dir_ / "maps", [&] { check_maps(); });
    guarded(dir_, [&] { check_temporaries(); });
    guarded(dir_ / "events.log", [&] { check_events(); });
    guarded(dir_ / "groundtruth.tum", [&] { check_groundtruth(); });
    return std::move(report_);
  }

 private:
  void add(const fs::path& file, int line, std::string message) {
    report_.problems.push_back(DatasetProblem{file.string(), line, std::move(message)});
  }
  void add(const Error& e, const fs::path& fallback) {
    add(e.file().empty() ? fallback : fs::path(e.file()), e.line(), e.message());
  }
  // Runs one group of checks; an error escaping it (unreadable file, I/O error) is one problem.
  void guarded(const fs::path& file, const std::function<void()>& body) {
    try {
      body();
    } catch (const Error& e) {
      add(e, file);
    } catch (const fs::filesystem_error& e) {
      add(e.path1().empty() ? file : e.path1(), 0, e.code().message());
    } catch (const std::exception& e) {
      add(file, 0, e.what());
    }
  }
  std::string relative(const fs::path& p) const {
    return p.lexically_relative(dir_).generic_string();
  }
  bool has_step(long long step) const { return odometry_steps_.count(step) > 0; }

  // dataset.yaml, and the rig file it names.
  void check_info() {
    const fs::path path = dir_ / "dataset.yaml";
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      add(path, 0, "missing: every dataset has a dataset.yaml");
      return;
    }
    try {
      info_ = read_dataset_info(path);
    } catch (const Error& e) {
      add(e, path);
      return;
    }
    const fs::path rig = dir_ / info_->rig;
    if (!fs::is_regular_file(rig, ec)) {
      add(rig, 0, "missing: the rig file that dataset.yaml names (rig: " + info_->rig + ")");
    } else {
      read_rig_sizes(rig);
    }
    // The rover config: inside the dataset, it must be there and be the one recorded. (A path
    // outside, from datasets recorded before the copy, is the user's to keep.)
    if (info_->rover.empty()) return;
    const fs::path rover = Dataset::open(dir_).rover_path();
    const fs::path rel = rover.lexically_relative(dir_);
    if (rel.empty() || *rel.begin() == "..") return;
    if (!fs::is_regular_file(rover, ec)) {
      add(rover, 0,
          "missing: the rover config that dataset.yaml names (rover: " + info_->rover + ")");
    } else if (!info_->rover_sha256.empty() && sha256_file_hex(rover) != info_->rover_sha256) {
      add(rover, 0,
          "the rover config " + relative(rover) +
              " is not the one recorded: its SHA-256 differs from "
              "dataset.yaml's rover_sha256");
    }
  }

  // The image sizes rig.yaml gives (plain YAML as write_stereo_rig writes it; an OpenCV
  // FileStorage rig is left unchecked here).
  void read_rig_sizes(const fs::path& rig) {
    try {
      const YAML::Node root = load_yaml_file(rig.string());
      for (const bool left : {true, false}) {
        const YAML::Node cam = root[left ? "left" : "right"];
        if (!cam.IsMap() || !cam["width"] || !cam["height"]) return;
        (left ? rig_left_ : rig_right_) = cv::Size(cam["width"].as<int>(), cam["height"].as<int>());
      }
    } catch (const std::exception&) {
      rig_left_.reset();
      rig_right_.reset();
    }
  }

  // odometry.csv: readable, steps exactly 0, 1, ..., N.
  void check_odometry() {
    const fs::path path = dir_ / "odometry.csv";
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      add(path, 0, "missing: odometry.csv (one row per completed step)");
      return;
    }
    try {
      odometry_ = read_odometry_csv(path.string());
    } catch (const Error& e) {
      add(e, path);
      return;
    }
    // Read again as a table for the line of each row (comments and blank lines are allowed).
    const CsvTable table = CsvTable::read(path.string(), odometry_columns());
    report_.steps = static_cast<long long>(odometry_->size());
    if (odometry_->empty()) {
      add(path, 0, "odometry.csv has no rows (step 0, the start, is missing)");
      return;
    }
    long long expected = 0;
    for (std::size_t r = 0; r < odometry_->size(); ++r) {
      const long long step = (*odometry_)[r].step;
      odometry_steps_.insert(step);
      odometry_rows_.emplace(step, std::pair{r, table.line(r)});
      if (step != expected) {
        const std::string missing = steps_text(expected, step - 1) + " missing";
        add(path, table.line(r),
            r == 0 ? "odometry.csv starts at step " + std::to_string(step) + ", not 0 (" + missing +
                         ")"
                   : "gap in odometry.csv: step " + std::to_string(expected - 1) +
                         " is followed by step " + std::to_string(step) + " (" + missing + ")");
      }
      expected = step + 1;
    }
  }

  // frames/: both images of every odometry step, nothing for other steps, all PNG files.
  void check_frames() {
    const fs::path frames = dir_ / "frames";
    std::error_code ec;
    if (!fs::is_directory(frames, ec)) {
      add(frames, 0,
          odometry_ ? "missing: the frames/ directory (odometry.csv has " +
                          std::to_string(report_.steps) + " steps)"
                    : std::string("missing: the frames/ directory"));
      return;
    }
    std::map<long long, std::pair<bool, bool>> found;  // step -> (left, right)
    std::vector<fs::path> paths;
    for (const auto& entry : fs::directory_iterator(frames)) paths.push_back(entry.path());
    std::sort(paths.begin(), paths.end());
    for (const fs::path& p : paths) {
      const std::optional<FrameName> name = parse_frame_name(p.filename().string());
      if (!name || !fs::is_regular_file(p, ec)) continue;
      ++report_.frames;
      frame_steps_.insert(name->step);
      (name->left ? found[name->step].first : found[name->step].second) = true;
      const std::string problem = png_problem(p);
      if (!problem.empty()) {
        add(p, 0, "frame " + relative(p) + " " + problem + " (a torn write?)");
      } else {
        check_frame_image(p, name->step, name->left);
      }
      if (odometry_ && !has_step(name->step)) {
        add(p, 0,
            "extra frame: " + relative(p) + " is for step " + std::to_string(name->step) +
                ", which odometry.csv does not have");
      }
    }
    // Left and right of a step alike.
    for (const auto& [step, sizes] : frame_sizes_) {
      if (sizes.first && sizes.second && *sizes.first != *sizes.second) {
        const fs::path p = frames / (step_stem(step) + "_right.png");
        add(p, 0,
            "frame " + relative(p) + " is " + size_text(*sizes.second) +
                " but the left image of step " + std::to_string(step) + " is " +
                size_text(*sizes.first));
      }
    }
    if (!odometry_) return;
    for (const OdometryRow& row : *odometry_) {
      const auto it = found.find(row.step);
      for (const bool left : {true, false}) {
        const bool present = it != found.end() && (left ? it->second.first : it->second.second);
        if (present) continue;
        const fs::path p = frames / (step_stem(row.step) + (left ? "_left.png" : "_right.png"));
        add(p, 0,
            "missing frame: step " + std::to_string(row.step) + " has no " +
                (left ? "left" : "right") + " image (" + relative(p) + ")");
      }
    }
  }

  // maps/ (stereo2range --dataset), when present: every map named as stereo2range names a step's
  // map (Dataset::map_path, the name register --dataset looks up), for a step the dataset has,
  // and readable by read_range_map with at least one finite point (none is written empty).
  void check_maps() {
    const fs::path maps = dir_ / "maps";
    std::error_code ec;
    if (!fs::exists(maps, ec)) return;  // not every dataset has been through stereo2range
    if (!fs::is_directory(maps, ec)) {
      add(maps, 0, "maps is not a directory (stereo2range --dataset writes maps/NNNNNN.pcd)");
      return;
    }
    std::vector<fs::path> paths;
    for (const auto& entry : fs::directory_iterator(maps)) paths.push_back(entry.path());
    std::sort(paths.begin(), paths.end());
    // The steps a map may be for: odometry.csv's (stereo2range's steps), else the frames'.
    const std::set<long long>& steps = odometry_ ? odometry_steps_ : frame_steps_;
    const char* steps_from = odometry_ ? "odometry.csv" : "frames/";
    for (const fs::path& p : paths) {
      const std::string name = p.filename().string();
      if (is_temporary_name(name)) continue;  // reported by check_temporaries
      // Not a map (a `<map>.config.yaml` record is cli::check_dataset_and_configs's to read).
      if (!ends_with(name, ".pcd") && !ends_with(name, ".ply")) continue;
      const std::optional<long long> step = parse_map_name(name);
      if (!step) {
        add(p, 0,
            "stray file in maps/: " + relative(p) +
                " is not named as a step's range map (NNNNNN.pcd, the step in 6 or more digits), "
                "so register --dataset does not read it");
        continue;
      }
      if (name != step_stem(*step) + ".pcd") {
        add(p, 0,
            "misnamed range map: " + relative(p) + " reads as step " + std::to_string(*step) +
                ", whose map stereo2range names maps/" + step_stem(*step) +
                ".pcd (where register --dataset looks for it)");
        continue;
      }
      ++report_.maps;
      if ((odometry_ || !frame_steps_.empty()) && steps.count(*step) == 0) {
        add(p, 0,
            "extra range map: " + relative(p) + " is for step " + std::to_string(*step) +
                ", which " + steps_from + " does not have");
      }
      try {
        if (read_range_map(p.string()).empty()) {
          add(p, 0,
              "range map " + relative(p) +
                  " has no finite point (stereo2range writes no empty map)");
        }
      } catch (const Error& e) {
        add(p, e.line(), "range map " + relative(p) + ": " + e.message());
      }
    }
  }
  // "000012.pcd" -> 12 (the digits as Dataset::map_steps reads them); nullopt for other names.
  static std::optional<long long> parse_map_name(const std::string& name) {
    if (!ends_with(name, ".pcd")) return std::nullopt;
    const std::string_view digits = std::string_view(name).substr(0, name.size() - 4);
    if (digits.size() < 6 || digits.size() > 18 || !all_digits(digits)) return std::nullopt;
    return std::stoll(std::string(digits));
  }

  // Decodes a frame whole (a truncated or garbled PNG fails here even with a good signature)
  // and checks its size against rig.yaml's, or, without one, against the first frame's.
  void check_frame_image(const fs::path& p, long long step, bool left) {
    cv::Mat image;
    try {
      image = read_image(p.string());
    } catch (const Error& e) {
      add(p, 0, "frame " + relative(p) + ": " + e.message() + " (a torn write?)");
      return;
    }
    const cv::Size size = image.size();
    (left ? frame_sizes_[step].first : frame_sizes_[step].second) = size;
    const std::optional<cv::Size>& rig = left ? rig_left_ : rig_right_;
    if (rig) {
      if (size != *rig) {
        add(p, 0,
            "frame " + relative(p) + " is " + size_text(size) + " but rig.yaml's " +
                (left ? "left" : "right") + " camera is " + size_text(*rig));
      }
      return;
    }
    std::optional<std::pair<cv::Size, fs::path>>& first = left ? first_left_ : first_right_;
    if (!first) {
      first.emplace(size, p);
    } else if (size != first->first) {
      add(p, 0,
          "frame " + relative(p) + " is " + size_text(size) + " but " + relative(first->second) +
              " is " + size_text(first->first));
    }
  }
  static std::string size_text(const cv::Size& s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height);
  }

  // The odometry row a step_done record carries (time_s, left_rad, right_rad; decisions.md)
  // must be odometry.csv's row for that step, exactly: the commit wrote both from one value.
  void check_done_against_odometry(const fs::path& journal, const EventRecord& r) {
    if (!odometry_ || !r.step) return;
    const auto it = odometry_rows_.find(*r.step);
    if (it == odometry_rows_.end()) return;
    const OdometryRow& row = (*odometry_)[it->second.first];
    const fs::path odometry = dir_ / "odometry.csv";
    for (const auto& [key, have] :
         {std::pair{"time_s", row.time_s}, std::pair{"left_rad", row.left_rad},
          std::pair{"right_rad", row.right_rad}}) {
      const std::optional<std::string> text = r.field(key);
      if (!text) continue;  // (journals written before step_done carried the row)
      double logged = 0.0;
      const auto [ptr, ec] = std::from_chars(text->data(), text->data() + text->size(), logged);
      if (ec != std::errc() || ptr != text->data() + text->size()) {
        add(journal, r.line,
            "step_done for step " + std::to_string(*r.step) + " has " + key + "=" + *text +
                ", which is not a number");
        continue;
      }
      if (logged != have) {
        add(odometry, it->second.second,
            "odometry.csv step " + std::to_string(*r.step) + " has " + key + " " +
                format_double(have) + " but its step_done record (events.log:" +
                std::to_string(r.line) + ") has " + *text);
      }
    }
  }

  // No temporary file of an interrupted write anywhere in the dataset.
  void check_temporaries() {
    std::vector<fs::path> temporaries;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(
             dir_, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (is_temporary_name(it->path().filename().string())) temporaries.push_back(it->path());
    }
    if (ec) add(dir_, 0, "cannot list the dataset (" + ec.message() + ")");
    std::sort(temporaries.begin(), temporaries.end());
    for (const fs::path& p : temporaries) {
      add(p, 0, "leftover temporary file of an interrupted write: " + relative(p));
    }
  }

  // events.log: whole records with valid CRCs, seq 0, 1, ..., a step_done per odometry step.
  void check_events() {
    const fs::path path = dir_ / "events.log";
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      add(path, 0, "missing: events.log (the journal; a step without step_done did not happen)");
      return;
    }
    const std::string text = read_input_text(path.string());
    // Line by line rather than read_event_log, so that every bad line is reported.
    std::vector<EventRecord> records;
    std::set<int> after_bad_line;  // lines of records that follow a bad one (seq not checked)
    bool previous_bad = false;
    int line_no = 0;
    for (std::size_t pos = 0; pos < text.size();) {
      ++line_no;
      const std::size_t nl = text.find('\n', pos);
      const std::size_t end = nl == std::string::npos ? text.size() : nl;
      const std::size_t next = nl == std::string::npos ? text.size() : nl + 1;
      std::string why = "no newline at the end";
      std::optional<EventRecord> record;
      if (nl != std::string::npos)
        record = parse_event_record(std::string_view(text).substr(pos, end - pos), &why);
      if (record) {
        record->line = line_no;
        if (previous_bad) after_bad_line.insert(line_no);
        records.push_back(std::move(*record));
        previous_bad = false;
      } else if (next == text.size()) {
        add(path, line_no,
            "events.log ends in a torn record (" + why + "); drive-rover --resume repairs it");
      } else {
        add(path, line_no, "corrupt record in events.log: " + why);
        previous_bad = true;
      }
      pos = next;
    }
    std::optional<long long> previous_seq;
    std::optional<long long> previous_done;
    std::map<long long, int> done;  // step -> line of its step_done
    std::size_t done_records = 0;
    for (const EventRecord& r : records) {
      if (after_bad_line.count(r.line) == 0) {
        const std::string problem = seq_problem(previous_seq, r.seq);
        if (!problem.empty()) add(path, r.line, problem);
      }
      previous_seq = r.seq;
      if (r.event != "step_done") continue;
      ++done_records;
      if (!r.step) {
        add(path, r.line, "step_done record without a step");
        continue;
      }
      if (previous_done && *r.step <= *previous_done) {
        add(path, r.line,
            "step_done for step " + std::to_string(*r.step) + " comes after step_done for step " +
                std::to_string(*previous_done) + " (steps must increase)");
      }
      previous_done = r.step;
      done.emplace(*r.step, r.line);
      check_done_against_odometry(path, r);
    }
    if (!odometry_) return;
    const std::string counts = " (events.log has " + std::to_string(done_records) +
                               " step_done records, odometry.csv has " +
                               std::to_string(odometry_->size()) + " steps)";
    for (const OdometryRow& row : *odometry_) {
      if (done.count(row.step) == 0) {
        add(path, 0,
            "no step_done record for step " + std::to_string(row.step) +
                ", which odometry.csv has" + counts);
      }
    }
    for (const auto& [step, line] : done) {
      if (!has_step(step)) {
        add(path, line,
            "step_done for step " + std::to_string(step) + ", which odometry.csv does not have" +
                counts);
      }
    }
  }

  // groundtruth.tum: for a simulation, one pose per odometry row, stamped with its time_s.
  void check_groundtruth() {
    const fs::path path = dir_ / "groundtruth.tum";
    const bool simulation = info_ && info_->source == "simulation";
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      if (simulation) {
        add(path, 0,
            "missing: groundtruth.tum (a simulated dataset has the true pose of every step)");
      }
      return;
    }
    const std::string text = read_input_text(path.string());
    Trajectory truth;
    try {
      std::istringstream in(text);
      truth = read_tum(in, path.string());
    } catch (const Error& e) {
      add(e, path);
      return;
    }
    if (!simulation || !odometry_) return;
    if (truth.size() != odometry_->size()) {
      add(path, 0,
          "odometry.csv has " + std::to_string(odometry_->size()) +
              " steps but groundtruth.tum has " + std::to_string(truth.size()) + " poses");
    }
    // The lines of the poses, as read_tum counts them ('#' and blank lines skipped).
    std::vector<int> lines;
    {
      std::istringstream in(text);
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        const std::string_view t = trim(line);
        if (!t.empty() && t.front() != '#') lines.push_back(n);
      }
    }
    const std::size_t n = std::min(truth.size(), odometry_->size());
    std::size_t mismatches = 0;
    std::size_t first = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (truth.stamps[i] != (*odometry_)[i].time_s) {
        if (mismatches++ == 0) first = i;
      }
    }
    if (mismatches > 0) {
      const OdometryRow& row = (*odometry_)[first];
      add(path, first < lines.size() ? lines[first] : 0,
          "groundtruth.tum pose " + std::to_string(first + 1) + " has timestamp " +
              format_double(truth.stamps[first]) + " but odometry.csv step " +
              std::to_string(row.step) + " has time_s " + format_double(row.time_s) +
              (mismatches > 1 ? " (and " + std::to_string(mismatches - 1) + " more poses differ)"
                              : ""));
    }
  }

  fs::path dir_;
  DatasetCheckReport report_;
  std::optional<DatasetInfo> info_;
  std::optional<std::vector<OdometryRow>> odometry_;
  std::set<long long> odometry_steps_;
  std::set<long long> frame_steps_;  // steps with a frame (left or right) in frames/
  std::map<long long, std::pair<std::size_t, int>> odometry_rows_;  // step -> (row index, line)
  std::optional<cv::Size> rig_left_, rig_right_;                    // rig.yaml's image sizes
  std::optional<std::pair<cv::Size, fs::path>> first_left_, first_right_;  // without them
  std::map<long long, std::pair<std::optional<cv::Size>, std::optional<cv::Size>>> frame_sizes_;
};

}  // namespace

std::string describe(const DatasetProblem& problem) {
  return problem.file + (problem.line > 0 ? ":" + std::to_string(problem.line) : std::string()) +
         ": " + problem.message;
}

DatasetCheckReport check_dataset(const fs::path& dir) { return Checker(dir).run(); }

}  // namespace roverkit::io
