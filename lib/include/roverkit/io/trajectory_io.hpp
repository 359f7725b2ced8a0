#pragma once
/// @file Trajectory files: TUM text (`timestamp tx ty tz qx qy qz qw`, scalar last) with an
/// optional covariance sidecar, and KITTI odometry poses (12 numbers: row-major 3x4 [R|t]).

#include <Eigen/Core>
#include <filesystem>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "roverkit/core/trajectory.hpp"

namespace roverkit::io {

/// Reads TUM text. '#' lines and blank lines are skipped; each pose line needs 8 finite numbers,
/// a quaternion of norm within 1e-2 of 1 (normalised on reading) and a timestamp greater than
/// the previous one. Throws InputError with file:line.
Trajectory read_tum(std::istream& in, const std::string& file);
Trajectory read_tum(const std::string& path_or_dash);
/// Writes TUM text with a '#' header, 17 digits, quaternions with qw >= 0.
void write_tum(const Trajectory& trajectory, std::ostream& out);
void write_tum(const Trajectory& trajectory, const std::string& path_or_dash);

/// Reads KITTI poses; stamps are the row index (0, 1, ...) unless `times` is given (one stamp
/// per line, as KITTI's times.txt), which must have as many lines as there are poses. Rotations
/// are re-orthonormalised; one further than 1e-3 from a rotation is an InputError.
Trajectory read_kitti(std::istream& in, const std::string& file);
Trajectory read_kitti(const std::string& path_or_dash, const std::string& times_path = {});
void write_kitti(const Trajectory& trajectory, std::ostream& out);

/// One row of the covariance sidecar `<trajectory>.cov.csv`: the planar state (x, y, phi)
/// covariance of fuse-odometry after a step [m^2, m rad, rad^2], with the average wheel rotation
/// alpha [rad] at that step. Columns: step,alpha,cov00,cov01,cov02,cov11,cov12,cov22.
struct PlanarCovarianceRow {
  long long step = 0;
  double alpha_rad = 0.0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};
/// The sidecar path beside a trajectory: "traj.tum" -> "traj.cov.csv".
std::filesystem::path covariance_sidecar_path(const std::filesystem::path& trajectory_path);
std::vector<PlanarCovarianceRow> read_planar_covariance(const std::string& path_or_dash);
std::vector<PlanarCovarianceRow> read_planar_covariance(std::istream& in, const std::string& file);
void write_planar_covariance(const std::vector<PlanarCovarianceRow>& rows, std::ostream& out);

/// What write_tum_with_sidecar() did about the sidecar `<trajectory>.cov.csv`.
enum class SidecarOutcome {
  kNone,     ///< no covariance given, and no sidecar file was there
  kWritten,  ///< the covariance written to the sidecar beside the trajectory
  kRemoved,  ///< no covariance given: the sidecar there (another trajectory's) was removed
  kDropped,  ///< covariance given, but the trajectory went to `-` or a special output
             ///< (io::is_special_output), which has no sidecar: the covariance is not written
};

/// Writes a trajectory as TUM (`-`: standard output) so that its covariance sidecar never
/// describes another trajectory. With `covariance` (one row per pose, else InternalError) and a
/// regular output, both files are built in full first, then the trajectory and then the sidecar
/// are renamed into place; should the sidecar's rename fail, the sidecar left there (the earlier
/// trajectory's) is removed before the error is thrown. Without `covariance`, a sidecar file (or
/// symlink) already beside the output is removed once the trajectory is written (a directory or
/// other special file there is left as it is: kNone). Throws OutputError when a file cannot be
/// written or a stale sidecar cannot be removed; nothing is created beside a special output.
SidecarOutcome write_tum_with_sidecar(const Trajectory& trajectory,
                                      const std::vector<PlanarCovarianceRow>* covariance,
                                      const std::string& path_or_dash);

}  // namespace roverkit::io
