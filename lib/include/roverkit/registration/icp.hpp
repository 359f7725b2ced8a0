#pragma once
/// @file The paper's hybrid ICP/IPM registration (methods.md 2.1): closest points on the fixed
/// cloud's surface fans, Walker's dual-quaternion step (2.2), increments accumulated until
/// they fall under the stop thresholds.

#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <string>

#include "roverkit/core/range_map.hpp"

namespace roverkit::registration {

/// Options of register_paper. Defaults follow methods.md 2.1 / 2.3.
struct RegistrationOptions {
  std::string mode = "paper";        ///< Only "paper" (methods.md 2.1) is implemented here.
  double gate_m = 0.05;              ///< d_max: pairs |p1 - c| at or over this are dropped [m].
  int max_iterations = 50;           ///< Iterations before giving up (converged false).
  double stop_rotation_deg = 0.01;   ///< eps_theta: stop when |rotvec(dR)| is under this [deg].
  double stop_translation_m = 1e-4;  ///< eps_t: ... and |dt| is under this [m].
  /// Scale-relative stop instead (methods.md 2.3 item 3): with s the fixed cloud's median
  /// spacing, |dt| < 0.01 s and |rotvec(dR)| * r_rms < 0.01 s (r_rms: RMS distance of the fixed
  /// points from their centroid). Off for the paper mode.
  bool relative_stop = false;
  /// Throws InputError naming the key for a bad value (NaN fails every check).
  void check() const;
};

/// Outcome of a registration; non-convergence is a status, not an exception.
struct RegistrationResult {
  /// Maps moving points into the fixed frame: p_fixed = T_fixed_moving * p_moving [m].
  Eigen::Isometry3d T_fixed_moving = Eigen::Isometry3d::Identity();
  /// RMS of the last iteration's pair residuals after its step, sqrt(E_min / n) [m].
  double rmse_m = std::numeric_limits<double>::quiet_NaN();
  std::size_t inliers = 0;  ///< Pairs under the gate in the last iteration.
  int iterations = 0;       ///< Walker steps taken (1 when the first step is already small).
  bool converged = false;   ///< The stop rule held (false: max_iterations, < 3 pairs, degenerate).
  double seconds = 0.0;     ///< Wall time, fans included [s].
};

/// The paper's loop (methods.md 2.1) from T_init (the guess of T_fixed_moving). Non-finite
/// points are dropped; the work is done in doubles about the fixed centroid.
/// @throws InputError for fewer than 100 finite points in either cloud or bad options.
/// @note Fewer than 3 pairs, or a degenerate Walker step, end the loop with converged false and
///       the last good estimate.
RegistrationResult register_paper(const RangeMap& fixed, const RangeMap& moving,
                                  const Eigen::Isometry3d& T_init,
                                  const RegistrationOptions& options = {});

}  // namespace roverkit::registration
