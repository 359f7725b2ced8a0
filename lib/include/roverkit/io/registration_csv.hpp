#pragma once
/// @file Registration deltas CSV (design.md): from,to,dx,dy,dz,droll,dpitch,dyaw,rmse,inliers,
/// iterations,converged,degenerate,cov00..cov55 (21 upper-triangle terms, x y z roll pitch yaw).
/// `d*` is T_from_to: the pose of step `to` in the frame of step `from` (ZYX roll-pitch-yaw).

#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "roverkit/core/pose.hpp"

namespace roverkit::io {

struct RegistrationRow {
  long long from = 0;
  long long to = 0;
  Vector6d delta = Vector6d::Zero();  ///< (dx, dy, dz [m], droll, dpitch, dyaw [rad])
  double rmse_m = 0.0;  ///< [m]; NaN when unknown (an empty cell in the file)
  long long inliers = 0;
  long long iterations = 0;
  bool converged = false;
  bool degenerate = false;
  std::optional<Matrix6d> covariance;  ///< absent when the columns are empty
  int line = 0;  ///< 1-based line in the file it was read from (0: not read from a file)

  Eigen::Isometry3d T_from_to() const { return pose_from_xyzrpy(delta); }
};

/// Largest |dx|, |dy|, |dz| of a row [m] and |droll|, |dpitch|, |dyaw| [rad] the reader takes.
constexpr double kMaxStepTranslationM = 1e4;
constexpr double kMaxStepAngleRad = 2.0 * 3.14159265358979323846;

/// Each row's covariance columns are either all empty or all set (symmetric positive definite);
/// from != to; values finite, translations within kMaxStepTranslationM and angles within
/// kMaxStepAngleRad. Throws InputError with file:line.
std::vector<RegistrationRow> read_registration_csv(std::istream& in, const std::string& file);
std::vector<RegistrationRow> read_registration_csv(const std::string& path_or_dash);
void write_registration_csv(const std::vector<RegistrationRow>& rows, std::ostream& out);
void write_registration_csv(const std::vector<RegistrationRow>& rows,
                            const std::string& path_or_dash);
const std::vector<std::string>& registration_columns();

}  // namespace roverkit::io
