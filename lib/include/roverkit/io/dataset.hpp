#pragma once
/// @file The dataset directory of design.md, the unit of batch processing:
///   dataset.yaml, rig.yaml, odometry.csv, frames/NNNNNN_{left,right}.png, events.log,
///   groundtruth.tum (simulation), and derived files (maps/NNNNNN.pcd, registration.csv, ...).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "roverkit/io/atomic_file.hpp"

namespace roverkit::io {

/// What made a dataset (dataset.yaml).
struct DatasetInfo {
  std::string source = "simulation";  ///< "hardware" or "simulation"
  /// Rover config it was driven with. drive-rover copies the config into the dataset and writes
  /// "rover.yaml" (kRoverFile); older datasets name the file as given on the command line.
  std::string rover;
  std::string rig = "rig.yaml";       ///< stereo rig file, relative to the dataset
  std::string plan;                   ///< plan file it followed (as given to drive-rover)
  std::uint64_t seed = 1;             ///< simulation / run seed
  std::string start_time;             ///< ISO 8601 UTC
  std::string tool_version;           ///< roverkit version that wrote it
  /// SHA-256 of the plan file's bytes (64 lower-case hex digits; empty: not recorded, and then
  /// not written). `drive-rover --resume` refuses a plan whose hash changed (hardware.md 5).
  std::string plan_sha256;
  /// SHA-256 of the rover config file's bytes (empty: not recorded, and then not written).
  std::string rover_sha256;
};

/// The name of the verbatim copy of the rover config inside a dataset (dataset.yaml `rover:`).
/// Its own relative paths (rig, sim.world) refer to where it came from; the dataset's rig is
/// rig.yaml.
constexpr const char* kRoverFile = "rover.yaml";

enum class Camera { kLeft, kRight };

class Dataset {
 public:
  /// Opens an existing dataset; reads and checks dataset.yaml (unknown keys are errors).
  static Dataset open(const std::filesystem::path& dir);
  /// Creates a new dataset directory and writes dataset.yaml. An existing non-empty directory is
  /// an InputError unless `force` and it is a dataset (has dataset.yaml): then its contents are
  /// removed first. A non-empty directory that is not a dataset is never emptied.
  static Dataset create(const std::filesystem::path& dir, const DatasetInfo& info, bool force);

  const std::filesystem::path& dir() const { return dir_; }
  const DatasetInfo& info() const { return info_; }

  std::filesystem::path info_path() const { return dir_ / "dataset.yaml"; }
  std::filesystem::path rig_path() const { return dir_ / info_.rig; }
  /// The rover config that dataset.yaml's `rover:` names, so that a dataset is self-contained
  /// and relocatable: an absolute path as it is; a relative one against the dataset directory
  /// (drive-rover writes `rover: rover.yaml`, its copy of the config); and, for datasets
  /// recorded before drive-rover copied the config, when nothing is there, the path as written,
  /// relative to the current directory (`rover: data/rovers/srr-sim.yaml` from the repository
  /// root); `rover: rover.yaml` always resolves inside. Empty when dataset.yaml names no rover.
  /// The file is not checked to exist.
  std::filesystem::path rover_path() const;
  /// The same resolution for `plan:` (the plan is not copied: only its SHA-256 identifies it).
  std::filesystem::path plan_path() const;
  std::filesystem::path odometry_path() const { return dir_ / "odometry.csv"; }
  std::filesystem::path events_path() const { return dir_ / "events.log"; }
  std::filesystem::path groundtruth_path() const { return dir_ / "groundtruth.tum"; }
  std::filesystem::path registration_path() const { return dir_ / "registration.csv"; }
  std::filesystem::path trajectory_path() const { return dir_ / "trajectory.tum"; }
  std::filesystem::path frame_path(long long step, Camera camera) const;
  std::filesystem::path map_path(long long step) const;

  /// Steps that have both frames, in increasing order.
  std::vector<long long> frame_steps() const;
  /// Steps that have a range map, in increasing order.
  std::vector<long long> map_steps() const;
  /// What the dataset was recorded with and the range maps made from it, which a tool's output
  /// must not replace (OptionSet::check_output): dataset.yaml, the rig, the rover, odometry.csv,
  /// events.log, groundtruth.tum and every file in frames/ and maps/.
  std::vector<NamedPath> recorded_files() const;

 private:
  std::filesystem::path dir_;
  DatasetInfo info_;
};

/// "000012" for step 12 (the file-name stem of frames and maps).
std::string step_stem(long long step);
void write_dataset_info(const DatasetInfo& info, const std::filesystem::path& path);
DatasetInfo read_dataset_info(const std::filesystem::path& path);
/// The current UTC time as ISO 8601 with milliseconds ("2026-12-13T19:43:01.123Z").
std::string utc_timestamp();
/// ISO 8601 UTC with milliseconds of a Unix time in ns ("2000-01-01T12:00:00.000Z").
std::string format_utc_ns(std::int64_t unix_ns);

}  // namespace roverkit::io
