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

}  // namespace roverkit::io
