#pragma once
/// @file Range-map registration (methods.md 2): the paper's hybrid ICP/IPM (`paper` mode, 2.1:
/// closest points on the fixed cloud's surface fans, Walker's dual-quaternion step, 2.2) and the
/// default mode built on the same core (2.3-2.4): a coarse-to-fine voxel pyramid with a
/// shrinking gate, robust weights, scale-relative stopping, a minimum-range filter, a
/// Gauss-Newton point-to-plane step (or Walker's), the covariance of the estimate and a
/// degeneracy test.

#include <Eigen/Geometry>
#include <Eigen/StdVector>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/core/range_map.hpp"
#include "roverkit/registration/covariance.hpp"

namespace roverkit::registration {

/// Options of register_maps. The one source of the defaults (register --help shows them).
struct RegistrationOptions {
  /// "default" (methods.md 2.3-2.4) or "paper" (2.1 exactly: one level, absolute gate and
  /// thresholds, unit weights, Walker's step, no covariance).
  std::string mode = "default";
  /// Default mode's step at the finest level: "point_to_plane" (Gauss-Newton on n^T (p - c),
  /// 2.3 item 5) or "dual_quaternion" (Walker's closed form on the pairs, as the paper).
  std::string solver = "point_to_plane";
  /// The step above the finest level: "dual_quaternion" (Walker's closed form), "point_to_plane"
  /// (Gauss-Newton) or "hybrid": Walker's until the level settles, then point-to-plane from
  /// there until it settles again (the widened copies at the pyramid's top: Walker's alone).
  /// Gauss-Newton alone on voxel centroids under a wide gate can leap to a wrong basin (bunny
  /// from 10 deg + 10 cm: 5/10, against 9/10 with Walker's; paper-35: one pair 37 deg off);
  /// Walker's on closest points creeps along a surface, which the coarse levels of a terrain
  /// need to cross (example-4's raw maps without a guess: 16 mm of the 138 mm at the top level,
  /// then a slide at the finest level to 8 deg off). Hybrid: the bunny's far start 10/10, that
  /// pair converged (docs/registration.md, fifth session).
  std::string coarse_solver = "hybrid";
  /// Default mode's residual direction: "point" (the PCA normal of the nearest fixed point, from
  /// its normal_neighbours), "face" (the normal of the fan face the closest point lies on) or
  /// "blended": the fixed point's and the moving point's PCA normals averaged with weights
  /// 1 / sigma^2 of their range sigmas (equal weights for maps without sigma), the fixed one alone
  /// where the moving point lies next to its own map's boundary. A normal estimated from the
  /// fixed map's own noisy points tilts with the local noise, and where that noise grows with
  /// range (stereo) the point-to-plane optimum then under-measures the motion (paper-35: -0.28 %
  /// of the travel); the moving map's noise is independent of the fixed map's and biases the
  /// other way, so the blend cancels most of it (-0.02 %; docs/registration.md, "18 Dec 2026").
  /// Needs the moving map's fans too: free in register --dataset, whose maps are each fixed once.
  std::string normals = "point";
  /// Neighbours of a fixed point whose PCA gives its normal (the fans use 6; more smooths the
  /// normals of a noisy scan: bunny 3 mm 0.098 -> 0.096 deg from 6 to 10).
  int normal_neighbours = 10;
  /// Default mode's weights (2.3 item 2): none, huber, cauchy, tukey, geman_mcclure, trimmed.
  std::string robust = "geman_mcclure";

  // --- the paper mode's absolute parameters (2.1) ---
  double gate_m = 0.05;              ///< paper: pairs |p1 - c| at or over this are dropped [m].
  double stop_rotation_deg = 0.01;   ///< paper: stop when |rotvec(dR)| is under this [deg] ...
  double stop_translation_m = 1e-4;  ///< ... and |dt| is under this [m].
  /// paper: the default mode's scale-relative stop (with the fixed cloud's median spacing s:
  /// |dt| < 0.01 s and |rotvec(dR)| r_rms < 0.01 s) instead of the two thresholds above.
  bool relative_stop = false;
  /// Iterations before giving up (default mode: per level). Stereo maps on rolling ground slide
  /// slowly at the finest level: example-4's raw default-stereo drives need 143, and 50 had left
  /// 2 of lsr-6m's 41 hazcam pairs unconverged; the bunny and synthetic cases stop far earlier.
  int max_iterations = 150;

  // --- the default mode (2.3) ---
  /// The largest initial error to recover from [m] and [deg]: the top level's gate covers
  /// initial_error_m + initial_error_deg * r_rms (a 10 cm / 10 deg rover step, 2.3 item 1).
  double initial_error_m = 0.1;
  double initial_error_deg = 10.0;
  int max_levels = 8;          ///< Coarse levels above the finest at most.
  /// Voxel of the first level above the finest as a multiple of the finest spacing v_0; the
  /// levels above it double (v_l = f v_0 2^(l-1)). 4 skips the 2 v_0 level, whose fans cost
  /// nearly as much as the finest's and which the finest level does not need (bunny 3 mm:
  /// 14.2 -> 11.4 ms and full resolution 249 -> 200 ms at the same errors; far starts 10/10
  /// unchanged); 2 is a plain halving pyramid.
  double first_coarse_factor = 4.0;
  double gate_factor = 3.0;    ///< Gate of level l: gate_factor * v_l (v_l its voxel size).
  /// Stop a level when |dt| < f v_l and |rotvec(dR)| r_rms < f v_l, f = stop_factor at the
  /// finest level and 30 stop_factor above it (2.3 item 3; v_0: the finest spacing), or when
  /// the last 5 steps stayed under 10 f v_l and went nowhere (a limit cycle on noisy maps).
  double stop_factor = 0.003;
  /// Voxel size of the finest level [m]; 0: the input points themselves.
  double voxel_m = 0.0;
  /// Points closer than this to their sensor's origin (RangeMap::T_map_sensor, PCD VIEWPOINT)
  /// are invalid returns and dropped, the (0, 0, 0) points of many real files in particular [m].
  /// Raise it for a blind zone.
  double min_range_m = 1e-6;
  /// Points farther than this from their map's frame origin (the rover's, for rover-frame maps)
  /// are dropped [m]; 0: no limit. For stereo maps whose far returns, at grazing angles, are
  /// the least accurate.
  double max_range_m = 0.0;
  /// Floor of the robust scale [m]; 0: the median pair sigma where the maps carry sigma, else
  /// 0.05 of the finest spacing.
  double noise_m = 0.0;
  /// Converged needs at least max(min_inliers, min_inlier_fraction * moving points) inliers
  /// at the finest level (2.3 item 8).
  double min_inlier_fraction = 0.1;
  int min_inliers = 50;
  /// Drop pairs whose closest point is not inside the fixed point's fan (on its rim, or the
  /// point itself): moving points beyond the fixed scan's boundary (Turk & Levoy 1994).
  bool reject_boundary = true;
  /// With reject_boundary, also drop pairs whose nearest fixed point has an open fan or a fan
  /// neighbour with one: a margin of one ring inside the fixed scan's boundary, holes and
  /// occlusion edges included, where stereo ranges are worst. Every level but the widened copies
  /// at the pyramid's top, whose sparse fans are open nearly everywhere (the bunny's far starts
  /// found no pairs there); the coarse levels matter, because a stereo map's weak yaw settles
  /// where they hand over (paper-35 chained heading rms 1.23 deg with the margin at the finest
  /// level only, 0.60 at every level). The degeneracy test still sees those pairs (much of a
  /// map's relief).
  bool boundary_margin = true;
  /// The degeneracy test's surface scale [m]: > 0 takes each final pair's normal from the
  /// pyramid level whose voxel is nearest this (its PCA over 6 neighbours), so that the
  /// noise of a stereo map does not pass for terrain relief; 0 uses the finest level's
  /// normals. The covariance itself always comes from the finest level.
  double degeneracy_scale_m = 0.0;
  /// Threads for the surface fans and the correspondence search (0: all cores); the result
  /// does not depend on it.
  int threads = 1;
  /// Directions of the point-to-plane step whose normalised eigenvalue is under this times the
  /// largest are not moved along (2.4 "Handling": the null space of a plane keeps the initial
  /// guess). Far below degeneracy_ratio: freezing the merely weak directions of a plane with a
  /// few rocks (eigen ratio 2e-3) stopped it short of the optimum.
  double weak_step_ratio = 1e-6;
  CovarianceOptions covariance;  ///< Covariance scale and the degeneracy test (2.4).

  /// Throws InputError naming the key for a bad value (NaN fails every check).
  void check() const;
};

/// Bad input that concerns one of the two maps (too few usable points, points that all
/// coincide, none in overlap): the tool names that map's file.
class MapInputError : public InputError {
 public:
  enum class Map { kFixed, kMoving };
  MapInputError(Map map, const std::string& what) : InputError(what), map_(map) {}
  Map map() const noexcept { return map_; }

 private:
  Map map_;
};

/// Too few moving points lie within the top level's gate of the fixed surface at the initial
/// guess (a MapInputError about the moving map): for one pair bad input, in a dataset one pair
/// the odometry's guess left without overlap.
class OverlapError : public MapInputError {
 public:
  explicit OverlapError(const std::string& what) : MapInputError(Map::kMoving, what) {}
};

/// What one pyramid level did (the default mode), for logs and tuning.
struct LevelReport {
  double voxel_m = 0.0;          ///< The level's voxel (the finest: the point spacing) [m].
  double gate_m = 0.0;           ///< Pairs farther apart than this were dropped [m].
  bool widened = false;          ///< A copy of the level below with a wider gate (the top).
  std::size_t fixed_points = 0;  ///< The level's clouds.
  std::size_t moving_points = 0;
  std::size_t pairs = 0;  ///< Pairs at the level's last step.
  int steps = 0;          ///< Steps taken at the level.
  int plane_steps = 0;    ///< Of those, point-to-plane steps (a hybrid level's after Walker's).
  bool settled = false;   ///< Its stop rule (or stall test) held before max_iterations.
  /// How far the level moved the estimate: |dt| + angle x r_rms of its net motion, with r_rms
  /// the moving points' RMS radius about the fixed centroid [m].
  double moved_m = 0.0;
  double seconds = 0.0;  ///< Wall time of its steps, its clouds and fans not included [s].
};

/// Outcome of a registration; non-convergence is a status, not an exception.
struct RegistrationResult {
  /// Maps moving points into the fixed frame: p_fixed = T_fixed_moving * p_moving [m].
  Eigen::Isometry3d T_fixed_moving = Eigen::Isometry3d::Identity();
  /// RMS of the last iteration's point-to-surface residuals (paper: sqrt(E_min / n)) [m].
  double rmse_m = std::numeric_limits<double>::quiet_NaN();
  std::size_t inliers = 0;  ///< Pairs under the gate in the last iteration.
  int iterations = 0;       ///< Steps at the finest level (1 when the first is already small).
  int total_iterations = 0; ///< Steps over all levels.
  int levels = 1;           ///< Pyramid levels used (the paper mode: 1).
  /// The default mode's levels, coarsest first (as they ran); empty for the paper mode.
  std::vector<LevelReport> level_reports;
  bool converged = false;   ///< The stop rule held with enough inliers (see `failure`).
  std::string failure;      ///< Why converged is false, in words; empty when converged.
  /// Covariance over (x y z roll pitch yaw) of T_fixed_moving and the degeneracy test; the
  /// default mode only (has_covariance false for paper).
  bool has_covariance = false;
  RegistrationCovariance covariance;
  bool degenerate = false;  ///< covariance.degenerate (false when not tested).
  std::size_t fixed_points =
      0;  ///< Usable points after the NaN, range, far-outlier and duplicate filters.
  std::size_t moving_points = 0;
  /// Points dropped as far outliers (usable_points: over kFarOutlierFactor x the map's median
  /// radius from its median centre), which would otherwise set the working frame's centre.
  std::size_t fixed_far_points = 0;
  std::size_t moving_far_points = 0;
  /// Exact duplicates of other points, dropped (the default mode; a scan that repeats points).
  std::size_t fixed_duplicate_points = 0;
  std::size_t moving_duplicate_points = 0;
  double seconds = 0.0;     ///< Wall time, trees and fans included [s].
};

/// Registers `moving` onto `fixed` from T_init (the guess of T_fixed_moving) by options.mode.
/// Non-finite points and points under min_range_m are dropped; the work is done in doubles
/// about the fixed centroid.
/// @throws InputError for fewer than 100 usable points in either cloud, fewer than
///         max(6, min(min_inliers, a tenth of the top level's moving points)) pairs within the
///         top gate at the start ("too few points in
///         overlap"), a non-finite T_init or bad options.
RegistrationResult register_maps(const RangeMap& fixed, const RangeMap& moving,
                                 const Eigen::Isometry3d& T_init,
                                 const RegistrationOptions& options = {});

/// register_maps from each guess, keeping the best: among the converged results with at least
/// 80 % of the most inliers, the lowest rmse (on rolling terrain a wrong basin can gather more
/// pairs than the right one but fits them worse: lsr-6m seed 3, a 15 deg turn on soft soil,
/// 18.4 deg with 12687 inliers at 8.6 mm against 14.7 deg with 12285 at 8.1 mm). When none
/// converged, the first guess's result. A guess with too few points in overlap is passed over;
/// when every guess has too few, the first one's OverlapError is thrown. `chosen` (optional)
/// receives the index of the guess kept.
RegistrationResult register_best_of(const RangeMap& fixed, const RangeMap& moving,
                                    const std::vector<Eigen::Isometry3d,
                                                      Eigen::aligned_allocator<Eigen::Isometry3d>>& guesses,
                                    const RegistrationOptions& options = {}, std::size_t* chosen = nullptr);

/// The paper's loop (methods.md 2.1) regardless of options.mode.
RegistrationResult register_paper(const RangeMap& fixed, const RangeMap& moving,
                                  const Eigen::Isometry3d& T_init,
                                  const RegistrationOptions& options = {});

}  // namespace roverkit::registration
