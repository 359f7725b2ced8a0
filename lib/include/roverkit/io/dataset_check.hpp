#pragma once
/// @file The dataset validator behind `drive-rover --check DIR`: every rule of design.md's dataset
/// layout and of hardware.md section 5 (commit order: both images, the odometry row, then
/// step_done) that can be checked from the files alone.

#include <filesystem>
#include <string>
#include <vector>

namespace roverkit::io {

/// One thing wrong with a dataset, shown as one line "<file>[:<line>]: <message>".
struct DatasetProblem {
  std::string file;     ///< the file concerned (path inside the dataset directory as opened)
  int line = 0;         ///< 1-based; 0 when the problem is not about one line
  std::string message;  ///< what is wrong, specifically ("odometry.csv has 36 steps but ...")
};

struct DatasetCheckReport {
  std::vector<DatasetProblem> problems;  ///< in a fixed order: dataset.yaml, rig, odometry,
                                         ///< frames, maps, temporary files, events.log,
                                         ///< groundtruth
  long long steps = 0;                   ///< rows of odometry.csv (0 when it cannot be read)
  long long frames = 0;                  ///< frame images in frames/ (left and right each count)
  long long maps = 0;  ///< range maps in maps/ named as a step's (maps/NNNNNN.pcd)
  bool ok() const { return problems.empty(); }
};

/// Checks a dataset directory. Never throws for a bad dataset: every defect found becomes a
/// problem. Checked:
/// - dataset.yaml reads (read_dataset_info), and the rig file it names exists; a rover config it
///   names inside the dataset (`rover: rover.yaml`, Dataset::rover_path) exists and has the
///   recorded rover_sha256;
/// - odometry.csv reads, and its steps are exactly 0, 1, ..., N;
/// - every odometry step has frames/NNNNNN_left.png and _right.png, no frame exists for another
///   step; every frame decodes whole as an image, left and right of a step have one size, which
///   is rig.yaml's (when it gives width and height; else every frame has the first's); and no
///   temporary file (`*.tmp`, or an atomic write's `.name.tmpPID-N.ext`)
///   remains anywhere in the dataset;
/// - maps/, when it exists (stereo2range --dataset): every `.pcd` or `.ply` file in it is named
///   as a step's map (Dataset::map_path, `maps/NNNNNN.pcd`: what register --dataset reads), for a
///   step odometry.csv has (when it cannot be read: a step with a frame), and reads with
///   read_range_map with at least one finite point;
/// - events.log reads, every CRC is valid, seq runs 0, 1, 2, ... with no gap, and it ends in a
///   whole record; there is one step_done record per odometry step, none for another step,
///   step_done steps increase, and the odometry row a step_done carries (time_s, left_rad,
///   right_rad) is exactly odometry.csv's row;
/// - for source: simulation, groundtruth.tum reads, has one pose per odometry row, and its
///   timestamps equal odometry.csv's time_s column in order (for hardware, when it exists, that it
///   reads).
DatasetCheckReport check_dataset(const std::filesystem::path& dir);

/// "<file>[:<line>]: <message>".
std::string describe(const DatasetProblem& problem);

}  // namespace roverkit::io
