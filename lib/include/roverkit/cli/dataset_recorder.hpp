#pragma once
/// @file Durable writing of a dataset by drive-rover (hardware.md §5, "Data"): each step commits
/// both images (temporary file, fsync, rename, fsync of the directory), then its odometry.csv row
/// (appended, fdatasync), its groundtruth.tum pose (simulation), and last the journal's
/// `step_done`. A step without `step_done` did not happen.

#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "roverkit/devices/stereo_source.hpp"
#include "roverkit/io/event_log.hpp"
#include "roverkit/io/odometry_csv.hpp"

namespace roverkit::cli {

/// Writes `bytes` to `path` durably: `path.tmp`, fsync, rename, fsync of the directory.
void write_file_durably(const std::filesystem::path& path, const std::vector<unsigned char>& bytes);

/// One text file that grows by whole lines, each appended with one write() and fdatasync()ed.
class AppendFile {
 public:
  /// Creates the file with `header` (a line) when it does not exist.
  AppendFile(std::filesystem::path path, const std::string& header);
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  void append_line(const std::string& line);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

/// The odometry.csv row and groundtruth.tum line of a step, in the dataset's formats.
std::string format_odometry_row(const io::OdometryRow& row);
std::string format_tum_line(double stamp, const Eigen::Isometry3d& T_world_rover);

class DatasetRecorder {
 public:
  /// Opens (creating where needed) odometry.csv, events.log and, for simulation, groundtruth.tum.
  DatasetRecorder(std::filesystem::path dir, bool with_groundtruth);

  io::EventLog& journal() { return journal_; }

  /// Commits one step in the order above. `fields` go into the step_done record.
  void commit_step(long long step, const devices::StereoFrame& frames, const io::OdometryRow& row,
                   const std::optional<Eigen::Isometry3d>& T_world_rover,
                   const io::EventTime& time, io::EventFields fields);

 private:
  std::filesystem::path dir_;
  io::EventLog journal_;
  AppendFile odometry_;
  std::optional<AppendFile> groundtruth_;
};

}  // namespace roverkit::cli
