// register_maps in the default mode (methods.md 2.3-2.4) with RegistrationOptions' defaults: a
// cloud onto itself, a known offset, scale invariance (x1000), thread independence, the
// minimum-range filter, bun045 onto bun000 at 3 mm, the covariance against a Monte-Carlo
// through the whole registration, degeneracy, bad input and non-convergence.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "registration_fixtures.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/registration/icp.hpp"
#include "roverkit/sim/seeded_random.hpp"
#include "roverkit/stereo/triangulation.hpp"
#include "roverkit_test_config.hpp"
#include "synthetic_terrain.hpp"

namespace roverkit::registration {
namespace {

constexpr double kPi = 3.14159265358979323846;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::string kBunny = std::string(ROVERKIT_SHARED_DATA_DIR) + "/bunny/";

void pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double& rot_rad,
                double& trans_m) {
  rot_rad = rotation_angle(a.linear().transpose() * b.linear());
  trans_m = (a.translation() - b.translation()).norm();
}

// The registration converged onto T_true to well under a micrometre and a microradian (on
// noise-free scenes).
void expect_found(const RegistrationResult& r, const Eigen::Isometry3d& T_true) {
  double dr = 0, dt = 0;
  pose_error(r.T_fixed_moving, T_true, dr, dt);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_LT(dt, 1e-6);
  EXPECT_LT(dr, 1e-5);
}

double max_abs_diff(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

using test::wavy_grid;

// A wavy surface with three Gaussian bumps of different sizes at asymmetric places [m]:
// well conditioned in all six directions.
double bumpy(double x, double y) {
  const auto bump = [x, y](double x0, double y0, double h, double s) {
    return h * std::exp(-((x - x0) * (x - x0) + (y - y0) * (y - y0)) / (2 * s * s));
  };
  return 0.02 * std::sin(20 * x) * std::cos(15 * y) + bump(0.15, 0.40, 0.06, 0.04) +
         bump(0.45, 0.12, 0.04, 0.06) + bump(0.38, 0.48, 0.08, 0.03);
}
// Its grid starts at (0.005, 0.005): a point at (0, 0, 0) would be dropped as an invalid return
// by the minimum-range filter (and leave the moving copy's corner point unmatched).
RangeMap bumpy_grid(int n = 60, double step = 0.01) {
  RangeMap m;
  m.points.resize(3, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = 0.005 + i * step, y = 0.005 + j * step;
      m.points.col(i * n + j) = Eigen::Vector3f(float(x), float(y), float(bumpy(x, y)));
    }
  return m;
}

using test::bun000;
using test::shifted_points;

using test::bun045;
const RangeMap& bun000_3mm() {
  static const RangeMap m = stereo::voxel_downsample(bun000(), 0.003);
  return m;
}
const RangeMap& bun045_3mm() {
  static const RangeMap m = stereo::voxel_downsample(bun045(), 0.003);
  return m;
}

using test::T_bun000_bun045;

// Portable draws as the benchmark makes them (sim/seeded_random: 53-bit uniforms, no std::
// distributions).
using sim::random_unit;
using sim::uniform01;

using test::gaussian;  // Box-Muller from the portable uniforms (synthetic_terrain.hpp)

// T_gt perturbed by angle_deg about a random axis through `pivot`, then trans_m in a random
// direction (bench_registration's perturbed_start).
Eigen::Isometry3d perturbed_start(const Eigen::Isometry3d& T_gt, const Eigen::Vector3d& pivot,
                                  double angle_deg, double trans_m, std::mt19937_64& rng) {
  const Eigen::Vector3d axis = random_unit(rng);
  const Eigen::Vector3d dir = random_unit(rng);
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = Eigen::AngleAxisd(deg_to_rad(angle_deg), axis).toRotationMatrix();
  D.translation() = pivot - D.linear() * pivot + trans_m * dir;
  return D * T_gt;
}

Eigen::Vector3d centroid(const RangeMap& m) { return m.points.cast<double>().rowwise().mean(); }

// ---------------------------------------------------------------------------------------------
// 1. A cloud onto itself (methods.md 2.3 item 6).

void expect_self_converges_at_once(
    const RangeMap& cloud, const char* name, const RegistrationOptions& opt,
    const Eigen::Isometry3d& T_init = Eigen::Isometry3d::Identity()) {
  SCOPED_TRACE(name);
  const RegistrationResult r = register_maps(cloud, cloud, T_init, opt);
  std::printf(
      "[ self ] %s (reject_boundary %d): %d levels, %d finest / %d total iterations, %zu inliers, "
      "%.3f s\n",
      name, int(opt.reject_boundary), r.levels, r.iterations, r.total_iterations, r.inliers,
      r.seconds);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.iterations, 1);
  EXPECT_LT(max_abs_diff(r.T_fixed_moving, Eigen::Isometry3d::Identity()), 1e-9);
  EXPECT_EQ(r.moving_points, cloud.size());
}

// wavy_grid() off the sensor origin (its first point (0, 0, 0) is an invalid return): the points
// move, the sensor stays at the origin.
RangeMap wavy_grid_off_origin() {
  return shifted_points(wavy_grid(), Eigen::Vector3d(0.1, 0.2, 0.5));
}

TEST(RegisterDefault, CloudOntoItselfConvergesInOneIteration) {
  // methods.md 2.3 item 6. A query exactly on a fixed point (vertex A of its fan) counts as
  // inside when the fan closes, so the boundary rejection keeps these pairs.
  const RangeMap grid = wavy_grid_off_origin();
  expect_self_converges_at_once(grid, "wavy grid", {});
  expect_self_converges_at_once(bun000(), "bun000", {});
}

TEST(RegisterDefault, CloudOntoItselfWithoutBoundaryRejection) {
  // The same with reject_boundary off: the 1-iteration stop rule itself holds.
  RegistrationOptions opt;
  opt.reject_boundary = false;
  const RangeMap grid = wavy_grid_off_origin();
  expect_self_converges_at_once(grid, "wavy grid", opt);
  expect_self_converges_at_once(bun000(), "bun000", opt);
}

TEST(RegisterDefault, CloudOntoItselfFromA1umStart) {
  // With the default boundary rejection, a start 1 um off (no moving point exactly on a fixed
  // one) converges at once: the failure above is the exact vertex match only.
  const RangeMap grid = wavy_grid_off_origin();
  const Eigen::Isometry3d T(Eigen::Translation3d(1e-6, -1e-6, 1e-6));
  SCOPED_TRACE("wavy grid, 1 um");
  const RegistrationResult r = register_maps(grid, grid, T);
  std::printf("[ self ] wavy grid from 1 um: %d finest / %d total iterations, %zu inliers\n",
              r.iterations, r.total_iterations, r.inliers);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.iterations, 1);
  EXPECT_LT(max_abs_diff(r.T_fixed_moving, Eigen::Isometry3d::Identity()), 1e-5);
}

// ---------------------------------------------------------------------------------------------
// 2. A known 5 cm / 5 deg offset on a well-conditioned noise-free scene.

TEST(RegisterDefault, KnownOffsetOnBumpyScene) {
  const RangeMap fixed = bumpy_grid();  // 3600 points, 1 cm
  const Eigen::Isometry3d T_true =
      Eigen::Translation3d(Eigen::Vector3d(0.6, -0.5, 0.62).normalized() * 0.05) *
      Eigen::AngleAxisd(deg_to_rad(5.0), Eigen::Vector3d(0.3, -0.4, 1).normalized());
  const RangeMap moving = fixed.transformed(T_true.inverse());
  const RegistrationResult r = register_maps(fixed, moving, Eigen::Isometry3d::Identity());
  double dr = 0, dt = 0;
  pose_error(r.T_fixed_moving, T_true, dr, dt);
  std::printf(
      "[ offset ] 5 cm / 5 deg: %d levels, %d / %d iterations, %.3g rad, %.3g m, %zu inliers\n",
      r.levels, r.iterations, r.total_iterations, dr, dt, r.inliers);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_LT(dt, 1e-6);
  EXPECT_LT(dr, 1e-5);
  EXPECT_TRUE(r.has_covariance);
  EXPECT_FALSE(r.degenerate) << r.covariance.weak_directions;
}

// The level reports (register --verbose) account for the run: one per level, coarsest first,
// the voxels and gates not growing towards the finest, the steps summing to total_iterations,
// the finest level's steps and settling being iterations and converged, and the levels' motions
// adding up to at least the offset's (each is a net motion, so their sum bounds the whole).
TEST(RegisterDefault, LevelReportsAccountForTheRun) {
  const RangeMap fixed = bumpy_grid();
  const Eigen::Isometry3d T_true =
      Eigen::Translation3d(Eigen::Vector3d(0.6, -0.5, 0.62).normalized() * 0.05) *
      Eigen::AngleAxisd(deg_to_rad(5.0), Eigen::Vector3d(0.3, -0.4, 1).normalized());
  const RegistrationResult r =
      register_maps(fixed, fixed.transformed(T_true.inverse()), Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.converged) << r.failure;
  ASSERT_EQ(r.level_reports.size(), static_cast<std::size_t>(r.levels));
  int steps = 0;
  double moved = 0.0;
  for (std::size_t k = 0; k < r.level_reports.size(); ++k) {
    const LevelReport& l = r.level_reports[k];
    EXPECT_GT(l.steps, 0) << k;
    EXPECT_GT(l.pairs, 0u) << k;
    EXPECT_GE(l.seconds, 0.0) << k;
    if (k > 0) {
      EXPECT_LE(l.voxel_m, r.level_reports[k - 1].voxel_m) << k;
      EXPECT_LT(l.gate_m, r.level_reports[k - 1].gate_m) << k;
    }
    steps += l.steps;
    moved += l.moved_m;
  }
  const LevelReport& finest = r.level_reports.back();
  EXPECT_FALSE(finest.widened);
  EXPECT_EQ(finest.fixed_points, fixed.size());
  EXPECT_EQ(finest.pairs, r.inliers);
  EXPECT_EQ(steps, r.total_iterations);
  EXPECT_EQ(finest.steps, r.iterations);
  EXPECT_TRUE(finest.settled);
  // 5 cm and 5 deg about the points' centroid: at least the 5 cm.
  EXPECT_GT(moved, 0.05);
  // The paper mode has no pyramid and reports none.
  RegistrationOptions paper;
  paper.mode = "paper";
  EXPECT_TRUE(
      register_maps(fixed, fixed, Eigen::Isometry3d::Identity(), paper).level_reports.empty());
}

// coarse_solver: hybrid (the default) takes Walker's steps at a coarse level until it settles,
// then point-to-plane steps; the widened copies at the top take Walker's alone. The other two
// take one kind of step; every choice lands on the same optimum.
TEST(RegisterDefault, HybridCoarseLevelsFinishWithPointToPlane) {
  const RangeMap fixed = bumpy_grid();
  const Eigen::Isometry3d T_true =
      Eigen::Translation3d(Eigen::Vector3d(0.6, -0.5, 0.62).normalized() * 0.05) *
      Eigen::AngleAxisd(deg_to_rad(5.0), Eigen::Vector3d(0.3, -0.4, 1).normalized());
  const RangeMap moving = fixed.transformed(T_true.inverse());
  for (const char* coarse : {"hybrid", "dual_quaternion", "point_to_plane"}) {
    SCOPED_TRACE(coarse);
    RegistrationOptions o;
    o.coarse_solver = coarse;
    const RegistrationResult r = register_maps(fixed, moving, Eigen::Isometry3d::Identity(), o);
    ASSERT_TRUE(r.converged) << r.failure;
    double dr = 0, dt = 0;
    pose_error(r.T_fixed_moving, T_true, dr, dt);
    EXPECT_LT(dt, 1e-5);
    EXPECT_LT(dr, 1e-4);
    int hybrid_levels = 0;
    for (std::size_t k = 0; k + 1 < r.level_reports.size(); ++k) {  // the coarse levels
      const LevelReport& l = r.level_reports[k];
      if (std::string(coarse) == "point_to_plane") {
        EXPECT_EQ(l.plane_steps, l.steps) << k;
      } else if (std::string(coarse) == "dual_quaternion" || l.widened) {
        EXPECT_EQ(l.plane_steps, 0) << k;
      } else {
        // At least one Walker step first, then point-to-plane ones once it settled.
        EXPECT_LT(l.plane_steps, l.steps) << k;
        if (l.settled) {
          EXPECT_GT(l.plane_steps, 0) << k;
        }
        ++hybrid_levels;
      }
    }
    if (std::string(coarse) == "hybrid") {
      EXPECT_GT(hybrid_levels, 0);
    }
    // The finest level takes `solver`'s steps (point-to-plane by default).
    EXPECT_EQ(r.level_reports.back().plane_steps, r.level_reports.back().steps);
  }
}

// Blended normals (the fixed and the moving point's PCA normal, weighted by inverse range
// variance): on noise-free maps both normals describe one surface, so the same offset is found as
// exactly, with sigma (the weights) and without (equal weights), and a cloud onto itself still
// converges at once.
TEST(RegisterDefault, BlendedNormalsFindTheKnownOffset) {
  RangeMap fixed = bumpy_grid();
  const Eigen::Isometry3d T_true =
      Eigen::Translation3d(Eigen::Vector3d(0.6, -0.5, 0.62).normalized() * 0.05) *
      Eigen::AngleAxisd(deg_to_rad(5.0), Eigen::Vector3d(0.3, -0.4, 1).normalized());
  RegistrationOptions o;
  o.normals = "blended";
  for (const bool with_sigma : {false, true}) {
    SCOPED_TRACE(with_sigma ? "with sigma" : "without sigma");
    RangeMap f = fixed;
    if (with_sigma) {
      // Sigma growing with the distance from the map origin, as stereo's does with range.
      f.sigma.resize(f.size());
      for (std::size_t i = 0; i < f.size(); ++i)
        f.sigma[i] = 0.001f + 0.004f * f.points.col(static_cast<Eigen::Index>(i)).squaredNorm();
    }
    RangeMap moving = f.transformed(T_true.inverse());
    moving.sigma = f.sigma;
    const RegistrationResult r = register_maps(f, moving, Eigen::Isometry3d::Identity(), o);
    expect_found(r, T_true);
    EXPECT_FALSE(r.degenerate) << r.covariance.weak_directions;
  }
  expect_self_converges_at_once(wavy_grid_off_origin(), "wavy grid, blended", o);
}

// The first level above the finest is at first_coarse_factor (4) x the spacing, or at 2x where
// that would leave too few points: the 1 cm scene's 4 cm level keeps 225 points (under 300), so
// its pyramid is the factor-2 pyramid, to the bit; a 2.5x larger scene keeps a 4 cm level.
TEST(RegisterDefault, FirstCoarseLevelFallsBackToTwiceTheSpacing) {
  const Eigen::Isometry3d T_true = Eigen::Translation3d(0.02, -0.01, 0.005) *
                                   Eigen::AngleAxisd(deg_to_rad(3.0), Eigen::Vector3d::UnitZ());
  RegistrationOptions two;
  two.first_coarse_factor = 2.0;
  {
    const RangeMap fixed = bumpy_grid(60);
    const RangeMap moving = fixed.transformed(T_true.inverse());
    const RegistrationResult r4 = register_maps(fixed, moving, Eigen::Isometry3d::Identity());
    const RegistrationResult r2 = register_maps(fixed, moving, Eigen::Isometry3d::Identity(), two);
    EXPECT_TRUE(r4.converged) << r4.failure;
    EXPECT_EQ(r4.levels, r2.levels);
    EXPECT_EQ(r4.total_iterations, r2.total_iterations);
    EXPECT_EQ(r4.T_fixed_moving.matrix(), r2.T_fixed_moving.matrix());
  }
  {
    const RangeMap fixed = bumpy_grid(150);
    const RangeMap moving = fixed.transformed(T_true.inverse());
    const RegistrationResult r4 = register_maps(fixed, moving, Eigen::Isometry3d::Identity());
    const RegistrationResult r2 = register_maps(fixed, moving, Eigen::Isometry3d::Identity(), two);
    expect_found(r4, T_true);
    EXPECT_EQ(r4.levels + 1, r2.levels);  // no 2 cm level
  }
}

TEST(RegisterDefault, BestOfGuessesKeepsTheConvergedLowestRmse) {
  const RangeMap fixed = bumpy_grid();
  const Eigen::Isometry3d T_true =
      Eigen::Translation3d(0.02, -0.01, 0.0) * Eigen::AngleAxisd(deg_to_rad(4.0), Eigen::Vector3d::UnitZ());
  const RangeMap moving = fixed.transformed(T_true.inverse());
  RegistrationOptions o;
  // With Walker's steps alone above the finest level the far guess cannot converge in 3 steps a
  // level, the near one can (the hybrid coarse solver converges from both).
  o.coarse_solver = "dual_quaternion";
  o.max_iterations = 3;
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> guesses = {
      Eigen::Isometry3d(Eigen::AngleAxisd(deg_to_rad(-6.0), Eigen::Vector3d::UnitZ())),
      T_true * Eigen::Isometry3d(Eigen::Translation3d(1e-4, 0.0, 0.0))};
  std::size_t chosen = 99;
  const RegistrationResult r = register_best_of(fixed, moving, guesses, o, &chosen);
  EXPECT_EQ(chosen, 1u);
  EXPECT_TRUE(r.converged) << r.failure;
  double dr = 0, dt = 0;
  pose_error(r.T_fixed_moving, T_true, dr, dt);
  EXPECT_LT(dt, 1e-5);
  // None converges: the first guess's result comes back.
  o.max_iterations = 1;
  guesses[1] = guesses[0];
  const RegistrationResult none = register_best_of(fixed, moving, guesses, o, &chosen);
  EXPECT_FALSE(none.converged);
  EXPECT_EQ(chosen, 0u);
}

TEST(RegisterDefault, BestOfGuessesPassesOverAGuessWithoutOverlap) {
  const RangeMap fixed = bumpy_grid();
  const Eigen::Isometry3d T_true(Eigen::Translation3d(0.01, 0.0, 0.0));
  const RangeMap moving = fixed.transformed(T_true.inverse());
  const Eigen::Isometry3d away(Eigen::Translation3d(50.0, 0.0, 0.0));  // no point within any gate
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> guesses = {away,
                                                                                         T_true};
  std::size_t chosen = 99;
  const RegistrationResult r = register_best_of(fixed, moving, guesses, {}, &chosen);
  EXPECT_EQ(chosen, 1u);
  EXPECT_TRUE(r.converged) << r.failure;
  // Every guess without overlap: the first one's OverlapError (a MapInputError on the moving map).
  guesses[1] = away;
  try {
    register_best_of(fixed, moving, guesses);
    ADD_FAILURE() << "no OverlapError";
  } catch (const OverlapError& e) {
    EXPECT_EQ(e.map(), MapInputError::Map::kMoving);
    EXPECT_NE(std::string(e.what()).find("too few points in overlap"), std::string::npos)
        << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// 3. Scale (methods.md 2.3 item 3): inputs x1000 with the absolute keys x1000.
//
// The inputs are built so that x1000 is exact in float: every coordinate is a multiple of 2^-14
// under 1 m in magnitude (at most 24 significant bits after x1000). The fixed sampling is
// jittered so that no point lies on a voxel boundary of the pyramid.

float dyadic(double v) { return static_cast<float>(std::round(v * 16384.0) / 16384.0); }

TEST(RegisterDefault, ScaleTimes1000ScalesTheResult) {
  std::mt19937_64 rng(42);
  const int n = 56;
  const double step = 0.01;
  RangeMap fixed;
  fixed.points.resize(3, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = (i + 0.6 * (uniform01(rng) - 0.5)) * step;
      const double y = (j + 0.6 * (uniform01(rng) - 0.5)) * step;
      fixed.points.col(i * n + j) = Eigen::Vector3f(dyadic(x), dyadic(y), dyadic(bumpy(x, y)));
    }
  // Moving: another jittered sampling, 1 mm Gaussian noise in z, in a frame moved by T_true.
  const Eigen::Isometry3d T_true =
      Eigen::Translation3d(0.02, -0.015, 0.01) *
      Eigen::AngleAxisd(deg_to_rad(4.0), Eigen::Vector3d(0.2, 0.1, 1).normalized());
  const int m = 45;
  RangeMap moving;
  moving.points.resize(3, m * m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double x = 0.05 + (i + uniform01(rng)) * 0.01, y = 0.05 + (j + uniform01(rng)) * 0.01;
      const Eigen::Vector3d s(x, y, bumpy(x, y) + 0.001 * gaussian(rng));
      const Eigen::Vector3d q = T_true.inverse() * s;
      moving.points.col(i * m + j) = Eigen::Vector3f(dyadic(q.x()), dyadic(q.y()), dyadic(q.z()));
    }
  RangeMap fixed_k = fixed, moving_k = moving;
  fixed_k.points *= 1000.0f;
  moving_k.points *= 1000.0f;
  // Precondition: the scaling is exact.
  ASSERT_EQ(((fixed_k.points.cast<double>() - 1000.0 * fixed.points.cast<double>())
                 .cwiseAbs()
                 .maxCoeff()),
            0.0);
  ASSERT_EQ(((moving_k.points.cast<double>() - 1000.0 * moving.points.cast<double>())
                 .cwiseAbs()
                 .maxCoeff()),
            0.0);

  RegistrationOptions opt;
  RegistrationOptions opt_k = opt;
  opt_k.initial_error_m *= 1000.0;
  opt_k.min_range_m *= 1000.0;
  opt_k.noise_m *= 1000.0;  // 0: relative to the spacing
  opt_k.covariance.max_planar_sigma_m *= 1000.0;
  const Eigen::Isometry3d T_init = Eigen::Isometry3d::Identity();
  const RegistrationResult r = register_maps(fixed, moving, T_init, opt);
  const RegistrationResult k = register_maps(fixed_k, moving_k, T_init, opt_k);
  const double drot =
      rotation_angle(r.T_fixed_moving.linear().transpose() * k.T_fixed_moving.linear());
  const double dtrans =
      (k.T_fixed_moving.translation() / 1000.0 - r.T_fixed_moving.translation()).norm() /
      r.T_fixed_moving.translation().norm();
  double er = 0, et = 0;
  pose_error(r.T_fixed_moving, T_true, er, et);
  std::printf(
      "[ scale ] x1 %d levels %d/%d it, x1000 %d levels %d/%d it; rotation diff %.3g rad, "
      "relative translation diff %.3g (error vs truth %.3g rad, %.3g m)\n",
      r.levels, r.iterations, r.total_iterations, k.levels, k.iterations, k.total_iterations, drot,
      dtrans, er, et);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_TRUE(k.converged) << k.failure;
  EXPECT_EQ(r.levels, k.levels);
  EXPECT_EQ(r.iterations, k.iterations);
  EXPECT_EQ(r.total_iterations, k.total_iterations);
  EXPECT_EQ(r.inliers, k.inliers);
  EXPECT_LT(drot, 1e-9);
  EXPECT_LT(dtrans, 1e-9);
  EXPECT_NEAR(k.rmse_m / 1000.0, r.rmse_m, 1e-9 * r.rmse_m);
  EXPECT_EQ(r.degenerate, k.degenerate);
}

// A noisy scene with per-point sigma, seen from a sensor above it (sigma grows with the range
// from that sensor, and each point's error lies along its ray), the moving map in a frame moved
// by T_true. Expressing either map in another frame, its sensor pose with it (RangeMap::
// T_map_sensor), moves the result with the frames: the weights follow the rays from each
// sensor, not from the maps' origins. Left at the old poses, the rays and the result change.
RangeMap seen_from(const Eigen::Vector3d& sensor, const Eigen::Isometry3d& T_world_map, double dx,
                   std::mt19937_64& rng) {
  const int n = 50;
  RangeMap m;
  m.points.resize(3, n * n);
  m.sigma.resize(static_cast<std::size_t>(n * n));
  const Eigen::Isometry3d T_map_world = T_world_map.inverse();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = dx + (i + 0.5 * uniform01(rng)) * 0.01;
      const double y = (j + 0.5 * uniform01(rng)) * 0.01;
      const Eigen::Vector3d s(x, y, bumpy(x, y));
      const double range = (s - sensor).norm();
      const double sigma = 0.0005 + 0.002 * range * range;
      const Eigen::Vector3d noisy = s + sigma * gaussian(rng) * (s - sensor) / range;
      m.points.col(i * n + j) = (T_map_world * noisy).cast<float>();
      m.sigma[static_cast<std::size_t>(i * n + j)] = static_cast<float>(sigma);
    }
  m.T_map_sensor = T_map_world * Eigen::Translation3d(sensor);
  return m;
}

TEST(RegisterDefault, SensorPoseMovesWithTheFrame) {
  std::mt19937_64 rng(7);
  const Eigen::Isometry3d T_true =
      Eigen::Translation3d(0.03, -0.02, 0.01) *
      Eigen::AngleAxisd(deg_to_rad(3.0), Eigen::Vector3d(0.1, 0.2, 1).normalized());
  // The fixed sensor stands off to one side of the scene, the moving one 3 cm further on.
  const RangeMap fixed = seen_from({-0.4, 0.25, 0.6}, Eigen::Isometry3d::Identity(), 0.0, rng);
  const RangeMap moving = seen_from({-0.37, 0.25, 0.6}, T_true, 0.03, rng);
  // One level (the voxel grids of a pyramid are the frames' own, so its coarse levels differ)
  // from 2 mm and 0.1 deg off, and a stop far tighter than the default's (3e-5 m here), so that
  // the runs in other frames, with other rounding, stop at the same optimum.
  RegistrationOptions o;
  o.max_levels = 0;
  o.stop_factor = 1e-5;
  const Eigen::Isometry3d start =
      T_true * Eigen::Translation3d(0.002, 0.0, -0.001) *
      Eigen::AngleAxisd(deg_to_rad(0.1), Eigen::Vector3d(1, 1, 0).normalized());
  const RegistrationResult r = register_maps(fixed, moving, start, o);
  ASSERT_TRUE(r.converged) << r.failure;
  // Each map in a frame of its own: G for the fixed, H for the moving.
  const Eigen::Isometry3d G =
      Eigen::Translation3d(1.5, -0.7, 0.3) *
      Eigen::AngleAxisd(deg_to_rad(40.0), Eigen::Vector3d(0.3, -0.5, 1).normalized());
  const Eigen::Isometry3d H =
      Eigen::Translation3d(-0.4, 2.0, -0.2) *
      Eigen::AngleAxisd(deg_to_rad(-65.0), Eigen::Vector3d(-0.2, 0.4, 1).normalized());
  const Eigen::Isometry3d expected = G * r.T_fixed_moving * H.inverse();
  const Eigen::Isometry3d init = G * start * H.inverse();
  const RangeMap fixed_g = fixed.transformed(G), moving_h = moving.transformed(H);
  const RegistrationResult k = register_maps(fixed_g, moving_h, init, o);
  // The same maps with the sensor poses of the old frames: rays from the wrong places.
  RangeMap fixed_stale = fixed_g, moving_stale = moving_h;
  fixed_stale.T_map_sensor = fixed.T_map_sensor;
  moving_stale.T_map_sensor = moving.T_map_sensor;
  const RegistrationResult s = register_maps(fixed_stale, moving_stale, init, o);
  double kr = 0, kt = 0, sr = 0, st = 0, er = 0, et = 0;
  pose_error(k.T_fixed_moving, expected, kr, kt);
  pose_error(s.T_fixed_moving, expected, sr, st);
  pose_error(r.T_fixed_moving, T_true, er, et);
  std::printf(
      "[ sensor pose ] error vs truth %.3g rad %.3g m; new frames with their sensor poses "
      "%.3g rad %.3g m, with the old ones %.3g rad %.3g m\n",
      er, et, kr, kt, sr, st);
  EXPECT_TRUE(k.converged) << k.failure;
  // Up to the points' float rounding in the new frames (about 1e-7 m a coordinate).
  EXPECT_LT(kt, 1e-5);
  EXPECT_LT(kr, 1e-5);
  EXPECT_GT(std::max(st, sr), 20 * std::max(kt, kr));  // the test sees where the rays start
}

// ---------------------------------------------------------------------------------------------
// 4. Threads: the result does not depend on them.

TEST(RegisterDefault, ThreadsGiveTheSameResult) {
  const RangeMap& fixed = bun000_3mm();
  const RangeMap& moving = bun045_3mm();
  std::mt19937_64 rng(7);
  const Eigen::Isometry3d T_init =
      perturbed_start(T_bun000_bun045(), centroid(fixed), 5.0, 0.005, rng);
  RegistrationOptions opt;
  opt.threads = 1;
  const RegistrationResult r1 = register_maps(fixed, moving, T_init, opt);
  opt.threads = 2;
  const RegistrationResult r2 = register_maps(fixed, moving, T_init, opt);
  opt.threads = 0;
  const RegistrationResult r0 = register_maps(fixed, moving, T_init, opt);
  EXPECT_TRUE(r1.converged) << r1.failure;
  EXPECT_EQ(max_abs_diff(r1.T_fixed_moving, r2.T_fixed_moving), 0.0);
  EXPECT_EQ(max_abs_diff(r1.T_fixed_moving, r0.T_fixed_moving), 0.0);
  EXPECT_EQ(r1.iterations, r2.iterations);
  EXPECT_EQ(r1.total_iterations, r0.total_iterations);
  EXPECT_EQ(r1.inliers, r2.inliers);
  EXPECT_EQ(r1.inliers, r0.inliers);
  EXPECT_EQ((r1.covariance.xyzrpy - r2.covariance.xyzrpy).cwiseAbs().maxCoeff(), 0.0);
}

// ---------------------------------------------------------------------------------------------
// 5. The range filters: (0, 0, 0) returns and points beyond max_range_m are dropped.

// bun045 onto bun000 at 3 mm from 5 deg + 5 mm off the reference (draws of `seed`).
Eigen::Isometry3d bunny_3mm_start(unsigned seed) {
  std::mt19937_64 rng(seed);
  return perturbed_start(T_bun000_bun045(), centroid(bun000_3mm()), 5.0, 0.005, rng);
}

TEST(RegisterDefault, PointsAtTheSensorOriginAreDropped) {
  const RangeMap& fixed = bun000_3mm();
  const RangeMap& moving = bun045_3mm();
  const Eigen::Isometry3d T_init = bunny_3mm_start(3);
  const RegistrationResult clean = register_maps(fixed, moving, T_init);
  // 5 % extra points at exactly (0, 0, 0), spread through the cloud.
  RangeMap dirty;
  const Eigen::Index n = moving.points.cols(), extra = n / 20;
  dirty.points.resize(3, n + extra);
  Eigen::Index k = 0, z = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    dirty.points.col(k++) = moving.points.col(i);
    if (i % 20 == 0 && z < extra) {
      dirty.points.col(k++).setZero();
      ++z;
    }
  }
  while (z < extra) {
    dirty.points.col(k++).setZero();
    ++z;
  }
  ASSERT_EQ(k, n + extra);
  const RegistrationResult r = register_maps(fixed, dirty, T_init);
  EXPECT_TRUE(clean.converged) << clean.failure;
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_LT(max_abs_diff(r.T_fixed_moving, clean.T_fixed_moving), 1e-12);
  EXPECT_EQ(r.moving_points, clean.moving_points);
  EXPECT_EQ(r.moving_points, moving.size());
  EXPECT_EQ(r.inliers, clean.inliers);
}

TEST(RegisterDefault, PointsBeyondMaxRangeAreDropped) {
  // Far points added to both clouds (a shell 10 m out, farther than any bunny point) change
  // nothing once max_range_m drops them: the same estimate, bit for bit, and the same counts.
  const RangeMap& fixed = bun000_3mm();
  const RangeMap& moving = bun045_3mm();
  const Eigen::Isometry3d T_init = bunny_3mm_start(4);
  const RegistrationResult clean = register_maps(fixed, moving, T_init);
  const auto with_far_points = [](const RangeMap& m) {
    RangeMap out;
    const Eigen::Index n = m.points.cols(), extra = 200;
    out.points.resize(3, n + extra);
    out.points.leftCols(n) = m.points;
    for (Eigen::Index i = 0; i < extra; ++i) {
      const double a = 0.1 * static_cast<double>(i);
      out.points.col(n + i) = Eigen::Vector3f(static_cast<float>(10.0 * std::cos(a)),
                                              static_cast<float>(10.0 * std::sin(a)), 0.5f);
    }
    return out;
  };
  RegistrationOptions o;
  o.max_range_m = 5.0;
  ASSERT_LT(fixed.points.colwise().norm().maxCoeff(), 5.0f);
  const RegistrationResult r =
      register_maps(with_far_points(fixed), with_far_points(moving), T_init, o);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(max_abs_diff(r.T_fixed_moving, clean.T_fixed_moving), 0.0);
  EXPECT_EQ(r.fixed_points, clean.fixed_points);
  EXPECT_EQ(r.moving_points, clean.moving_points);
  // A limit inside every point leaves too few: the usual input error, not a crash.
  o.max_range_m = 1e-3;
  testing::expect_input_error([&] { register_maps(fixed, moving, T_init, o); });
}

TEST(RegisterDefault, DuplicatedPointsRegisterAsTheCleanCloud) {
  // Every fixed point twice (some scan files repeat points): the twins go after the Morton
  // order, so the registration is the clean cloud's bit for bit, where the point spacing used
  // to be 0 (an internal error).
  const RangeMap& fixed = bun000_3mm();
  const RangeMap& moving = bun045_3mm();
  const Eigen::Isometry3d T_init = bunny_3mm_start(5);
  const RegistrationResult clean = register_maps(fixed, moving, T_init);
  RangeMap twice;
  twice.points.resize(3, 2 * fixed.points.cols());
  twice.points << fixed.points, fixed.points;
  const RegistrationResult r = register_maps(twice, moving, T_init);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.fixed_points, clean.fixed_points);
  EXPECT_EQ(r.fixed_duplicate_points, clean.fixed_points);
  EXPECT_EQ(clean.fixed_duplicate_points, 0u);
  EXPECT_EQ(max_abs_diff(r.T_fixed_moving, clean.T_fixed_moving), 0.0);
}

TEST(RegisterDefault, AFarOutlierIsDroppedAndCounted) {
  // One garbage point at 1e20 m in each cloud: dropped as a far outlier (usable_points), so the
  // working frame is the clean clouds' and the estimate is theirs bit for bit. Without it the
  // mean centre sat 2.5e15 m out, where doubles merge the real points.
  const RangeMap& fixed = bun000_3mm();
  const RangeMap& moving = bun045_3mm();
  const Eigen::Isometry3d T_init = bunny_3mm_start(6);
  const RegistrationResult clean = register_maps(fixed, moving, T_init);
  EXPECT_EQ(clean.fixed_far_points, 0u);
  EXPECT_EQ(clean.moving_far_points, 0u);
  const auto with_outlier = [](const RangeMap& m) {
    RangeMap out;
    out.points.resize(3, m.points.cols() + 1);
    out.points << m.points, Eigen::Vector3f(1e20f, -1e20f, 1e20f);
    return out;
  };
  const RegistrationResult r = register_maps(with_outlier(fixed), with_outlier(moving), T_init);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(max_abs_diff(r.T_fixed_moving, clean.T_fixed_moving), 0.0);
  EXPECT_EQ(r.fixed_far_points, 1u);
  EXPECT_EQ(r.moving_far_points, 1u);
  EXPECT_EQ(r.fixed_points, clean.fixed_points);
  RegistrationOptions paper;
  paper.mode = "paper";
  const RegistrationResult p = register_maps(with_outlier(fixed), moving, T_init, paper);
  EXPECT_EQ(p.fixed_far_points, 1u);
  EXPECT_TRUE(p.converged) << p.failure;
}

TEST(RegisterDefault, SparseTerrainCountsTheBoundaryMarginAsOverlap) {
  // 1000 random samples of a rolling terrain (bench_registration's synthetic scaling row, seed
  // 3): their fans lie near an open fan almost everywhere, so the boundary margin leaves fewer
  // pairs in the estimate than the inlier floor (0.1 N = 100), though most points overlap.
  const test::SyntheticPair pair = test::synthetic_pair(1000, 3);
  std::mt19937_64 start_rng(3);
  const Eigen::Isometry3d T_init =
      perturbed_start(pair.T_gt, centroid(pair.fixed), 10.0, 0.01, start_rng);
  const RegistrationResult r = register_maps(pair.fixed, pair.moving, T_init);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_LT(r.inliers, 100u);  // the case this guards: the estimate's own pairs under the floor
  double er = 0, et = 0;
  pose_error(r.T_fixed_moving, pair.T_gt, er, et);
  EXPECT_LT(rad_to_deg(er), 0.2);
  EXPECT_LT(et, 0.002);
}

// ---------------------------------------------------------------------------------------------
// 6. bun045 onto bun000 at 3 mm from 10 deg + 1 cm (a regression guard; bench_registration
//    measures the target).

TEST(RegisterDefault, Bun045OntoBun000At3mm) {
  const RangeMap& fixed = bun000_3mm();
  const RangeMap& moving = bun045_3mm();
  const Eigen::Isometry3d& T_gt = T_bun000_bun045();
  const Eigen::Vector3d pivot = centroid(fixed);
  for (unsigned seed = 1; seed <= 3; ++seed) {
    std::mt19937_64 rng(seed);
    const Eigen::Isometry3d T_init = perturbed_start(T_gt, pivot, 10.0, 0.01, rng);
    const RegistrationResult r = register_maps(fixed, moving, T_init);
    double dr = 0, dt = 0;
    pose_error(r.T_fixed_moving, T_gt, dr, dt);
    std::printf(
        "[ bunny 3 mm ] seed %u: converged %d, %d levels, %d/%d iterations, %.4f deg, "
        "%.4f mm, %zu inliers, %.3f s\n",
        seed, int(r.converged), r.levels, r.iterations, r.total_iterations, rad_to_deg(dr),
        dt * 1e3, r.inliers, r.seconds);
    EXPECT_TRUE(r.converged) << "seed " << seed << ": " << r.failure;
    EXPECT_LT(rad_to_deg(dr), 0.15) << "seed " << seed;
    EXPECT_LT(dt, 0.15e-3) << "seed " << seed;
  }
}

// The full-resolution pair with data/configs/register-scan.yaml's values (robust-scale floor
// 2 mm, gates of 8 voxels): within issue 5's 0.10 deg / 0.1 mm of the reference
// (bench_registration prints both configs). One start: the result hardly depends on it.
/// The full-resolution tests' start: seed 7's 10 deg + 1 cm from the reference.
Eigen::Isometry3d full_resolution_start() {
  std::mt19937_64 rng(7);
  return perturbed_start(T_bun000_bun045(), centroid(bun000()), 10.0, 0.01, rng);
}

TEST(RegisterDefault, ScanConfigPutsFullResolutionBun045WithinTheTarget) {
  const RangeMap& fixed = bun000();
  const RangeMap& moving = bun045();
  const Eigen::Isometry3d& T_gt = T_bun000_bun045();
  const Eigen::Isometry3d T_init = full_resolution_start();
  RegistrationOptions o;
  o.noise_m = 0.002;
  o.gate_factor = 8.0;
  const RegistrationResult r = register_maps(fixed, moving, T_init, o);
  double dr = 0, dt = 0;
  pose_error(r.T_fixed_moving, T_gt, dr, dt);
  std::printf("[ bunny full, scan config ] %.4f deg, %.4f mm, %d/%d iterations, %.3f s\n",
              rad_to_deg(dr), dt * 1e3, r.iterations, r.total_iterations, r.seconds);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_LE(rad_to_deg(dr), 0.10);
  EXPECT_LE(dt, 0.1e-3);
}

// The default options at full resolution: the one-ring boundary margin (boundary_margin) keeps
// the scans' ragged edges out of the estimate; without it the default ends 0.108 mm away.
TEST(RegisterDefault, DefaultOptionsPutFullResolutionBun045WithinTheTarget) {
  const Eigen::Isometry3d& T_gt = T_bun000_bun045();
  const Eigen::Isometry3d T_init = full_resolution_start();
  const RegistrationResult r = register_maps(bun000(), bun045(), T_init);
  RegistrationOptions no_margin;
  no_margin.boundary_margin = false;
  const RegistrationResult r0 = register_maps(bun000(), bun045(), T_init, no_margin);
  double dr = 0, dt = 0, dr0 = 0, dt0 = 0;
  pose_error(r.T_fixed_moving, T_gt, dr, dt);
  pose_error(r0.T_fixed_moving, T_gt, dr0, dt0);
  std::printf(
      "[ bunny full, default ] %.4f deg, %.4f mm, %zu inliers (no margin: %.4f deg, %.4f mm, "
      "%zu inliers)\n",
      rad_to_deg(dr), dt * 1e3, r.inliers, rad_to_deg(dr0), dt0 * 1e3, r0.inliers);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_LE(rad_to_deg(dr), 0.10);
  EXPECT_LE(dt, 0.1e-3);
  EXPECT_LT(r.inliers, r0.inliers);  // the margin's pairs are gone
  EXPECT_GT(dt0, 0.1e-3);            // ... and they are what put the default outside the target
}

// ---------------------------------------------------------------------------------------------
// 7. The covariance against a Monte-Carlo through the whole register_maps (methods.md 2.4).
//
// Fixed: a dense, noise-free egg-crate height field on a tilted plane (normals over a wide cone:
// every direction observable), 1 cm grid. Moving: a fixed jittered sampling of the same surface
// (a different one from the fixed grid), each trial a new Gaussian draw of sigma along the
// surface normal, in a frame moved by T_true; the start is T_true perturbed by 0.5 deg + 5 mm.
// The sample covariance of xyzrpy(T_est) is compared with the mean of result.covariance.xyzrpy.

double crate(double x, double y, Eigen::Vector3d* normal) {
  const double a = 0.05, kx = 2 * kPi / 0.4, ky = 2 * kPi / 0.3;
  if (normal) {
    const double gx = a * kx * std::cos(kx * x) * std::cos(ky * y) + 0.3;
    const double gy = -a * ky * std::sin(kx * x) * std::sin(ky * y) - 0.2;
    *normal = Eigen::Vector3d(-gx, -gy, 1.0).normalized();
  }
  return a * std::sin(kx * x) * std::cos(ky * y) + 0.3 * x - 0.2 * y;
}

struct MonteCarlo {
  Vector6d predicted = Vector6d::Zero();  // mean predicted variance per xyzrpy axis
  Vector6d sample = Vector6d::Zero();     // sample variance per axis
  Vector6d mean_error = Vector6d::Zero();
  int converged = 0, degenerate = 0;
};

MonteCarlo monte_carlo(int trials, double sigma_m, bool along_normal, unsigned seed,
                       const RegistrationOptions& options = {}) {
  const int nf = 60;
  const double step = 0.01;
  RangeMap fixed;
  fixed.points.resize(3, nf * nf);
  for (int i = 0; i < nf; ++i)
    for (int j = 0; j < nf; ++j) {
      const double x = 0.005 + i * step, y = 0.005 + j * step;  // not at the sensor origin
      fixed.points.col(i * nf + j) =
          Eigen::Vector3f(float(x), float(y), float(crate(x, y, nullptr)));
    }
  std::mt19937_64 rng(seed);
  const int nm = 40;  // 1600 moving points over [0.05, 0.55]^2
  std::vector<Eigen::Vector3d> surf, normal;
  for (int i = 0; i < nm; ++i)
    for (int j = 0; j < nm; ++j) {
      const double x = 0.05 + (i + uniform01(rng)) * 0.0125,
                   y = 0.05 + (j + uniform01(rng)) * 0.0125;
      Eigen::Vector3d n;
      const double z = crate(x, y, &n);
      surf.emplace_back(x, y, z);
      normal.push_back(along_normal ? n : Eigen::Vector3d::UnitZ());
    }
  const Eigen::Isometry3d T_true =
      Eigen::Translation3d(0.03, -0.02, 0.01) *
      Eigen::AngleAxisd(deg_to_rad(3.0), Eigen::Vector3d(0.3, 0.2, 1).normalized());
  const Eigen::Isometry3d T_inv = T_true.inverse();
  const Eigen::Vector3d pivot = centroid(fixed);
  const Vector6d x_true = xyzrpy_from_pose(T_true);
  std::vector<Vector6d> err;
  Matrix6d pred = Matrix6d::Zero();
  MonteCarlo mc;
  RangeMap moving;
  moving.points.resize(3, static_cast<Eigen::Index>(surf.size()));
  for (int t = 0; t < trials; ++t) {
    for (std::size_t i = 0; i < surf.size(); ++i)
      moving.points.col(static_cast<Eigen::Index>(i)) =
          (T_inv * (surf[i] + sigma_m * gaussian(rng) * normal[i])).cast<float>();
    const Eigen::Isometry3d T_init = perturbed_start(T_true, pivot, 0.5, 0.005, rng);
    const RegistrationResult r = register_maps(fixed, moving, T_init, options);
    mc.converged += r.converged;
    mc.degenerate += r.degenerate;
    Vector6d d = xyzrpy_from_pose(r.T_fixed_moving) - x_true;
    for (int k = 3; k < 6; ++k) d[k] = wrap_to_pi(d[k]);
    err.push_back(d);
    pred += r.covariance.xyzrpy;
  }
  Vector6d mean = Vector6d::Zero();
  for (const Vector6d& d : err) mean += d;
  mean /= trials;
  Matrix6d S = Matrix6d::Zero();
  for (const Vector6d& d : err) S += (d - mean) * (d - mean).transpose();
  S /= (trials - 1);
  mc.predicted = (pred / trials).diagonal();
  mc.sample = S.diagonal();
  mc.mean_error = mean;
  return mc;
}

void print_monte_carlo(const char* title, const MonteCarlo& mc, int trials) {
  static const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  std::printf("[ monte carlo ] %s, %d trials: converged %d, degenerate %d\n", title, trials,
              mc.converged, mc.degenerate);
  std::printf("  %-6s %12s %12s %8s %12s\n", "axis", "pred sd", "sample sd", "var ratio",
              "mean err");
  for (int k = 0; k < 6; ++k)
    std::printf("  %-6s %12.4g %12.4g %8.3f %12.3g\n", names[k], std::sqrt(mc.predicted[k]),
                std::sqrt(mc.sample[k]), mc.predicted[k] / mc.sample[k], mc.mean_error[k]);
}

void expect_within_20_percent(const MonteCarlo& mc) {
  static const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int k = 0; k < 6; ++k) {
    const double ratio = mc.predicted[k] / mc.sample[k];
    EXPECT_GT(ratio, 0.8) << names[k] << ": predicted / sample variance";
    EXPECT_LT(ratio, 1.2) << names[k] << ": predicted / sample variance";
  }
}

// The statistical error of a sample variance over 200 trials is about 10 % (sqrt(2 / 199)).
TEST(RegisterDefault, CovarianceMatchesMonteCarlo) {
  // The default kernel (Geman-McClure) without sigma: the covariance uses the M-estimator's
  // bread sum (rho + e rho') J^T J and the empirical meat sum rho^2 e^2 J^T J n / (n - 6)
  // (covariance.cpp), which a plain IRLS normal matrix with a rho-weighted s^2 under-read by
  // ~35 % here.
  const int trials = 200;
  const MonteCarlo mc = monte_carlo(trials, 0.002, /*along_normal=*/true, 2026);
  print_monte_carlo("default, sigma 2 mm along the normals", mc, trials);
  EXPECT_EQ(mc.converged, trials);
  EXPECT_EQ(mc.degenerate, 0);
  expect_within_20_percent(mc);
}

TEST(RegisterDefault, CovarianceMatchesMonteCarloWithoutRobustWeights) {
  // The same scene with robust = none: the sandwich is H^-1 s^2 and matches.
  const int trials = 200;
  RegistrationOptions o;
  o.robust = "none";
  const MonteCarlo mc = monte_carlo(trials, 0.002, /*along_normal=*/true, 2026, o);
  print_monte_carlo("robust none, sigma 2 mm along the normals", mc, trials);
  EXPECT_EQ(mc.converged, trials);
  EXPECT_EQ(mc.degenerate, 0);
  expect_within_20_percent(mc);
}

// The measured tables for the report (about 6 s): --gtest_also_run_disabled_tests.
TEST(RegisterDefault, DISABLED_CovarianceMonteCarloTables) {
  const int trials = 200;
  print_monte_carlo("default, sigma 2 mm along the normals", monte_carlo(trials, 0.002, true, 2026),
                    trials);
  print_monte_carlo("default, sigma 2 mm along z", monte_carlo(trials, 0.002, false, 2026), trials);
  RegistrationOptions h;
  h.robust = "huber";
  print_monte_carlo("huber, sigma 2 mm along the normals",
                    monte_carlo(trials, 0.002, true, 2026, h), trials);
}

// ---------------------------------------------------------------------------------------------
// 8. Degeneracy (methods.md 2.4 "Flat terrain").

TEST(RegisterDefault, FlatPlaneIsDegenerateInXYYaw) {
  RangeMap plane = wavy_grid(40, 0.01);
  plane.points.row(2).setZero();
  plane.points.row(0).array() += 0.1f;  // off the sensor origin
  const RangeMap moving = shifted_points(plane, Eigen::Vector3d(0.004, -0.003, 0.005));
  const RegistrationResult r = register_maps(plane, moving, Eigen::Isometry3d::Identity());
  std::printf("[ plane ] converged %d, degenerate %d, weak \"%s\", ratio %.3g\n", int(r.converged),
              int(r.degenerate), r.covariance.weak_directions.c_str(), r.covariance.eigen_ratio);
  ASSERT_TRUE(r.has_covariance);
  EXPECT_TRUE(r.degenerate);
  const std::string weak = " " + r.covariance.weak_directions + " ";
  EXPECT_NE(weak.find(" x "), std::string::npos) << weak;
  EXPECT_NE(weak.find(" y "), std::string::npos) << weak;
  EXPECT_NE(weak.find(" yaw "), std::string::npos) << weak;
  EXPECT_EQ(weak.find(" z "), std::string::npos) << weak;
  // z is observed: the shift along the normal is removed; T stays finite.
  EXPECT_TRUE(r.T_fixed_moving.matrix().allFinite());
  EXPECT_NEAR(r.T_fixed_moving.translation().z(), -0.005, 1e-6);
}

TEST(RegisterDefault, PlaneWithRocksIsNotDegenerate) {
  // A 1 m plane at 1 cm with hemispherical rocks of radius 3, 5 and 8 cm at asymmetric places.
  struct Rock {
    double x, y, r;
  };
  const Rock rocks[] = {{0.22, 0.71, 0.03}, {0.63, 0.28, 0.05}, {0.81, 0.77, 0.08}};
  const auto height = [&](double x, double y) {
    double z = 0.0;
    for (const Rock& k : rocks) {
      const double r2 = (x - k.x) * (x - k.x) + (y - k.y) * (y - k.y);
      if (r2 < k.r * k.r) z = std::max(z, std::sqrt(k.r * k.r - r2));
    }
    return z;
  };
  const int n = 100;
  RangeMap fixed;
  fixed.points.resize(3, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      fixed.points.col(i * n + j) =
          Eigen::Vector3f(float(0.005 + i * 0.01), float(0.005 + j * 0.01),
                          float(height(0.005 + i * 0.01, 0.005 + j * 0.01)));
  const Eigen::Isometry3d T_true = Eigen::Translation3d(0.004, -0.003, 0.002) *
                                   Eigen::AngleAxisd(deg_to_rad(1.0), Eigen::Vector3d::UnitZ());
  const RangeMap moving = fixed.transformed(T_true.inverse());
  const RegistrationResult r = register_maps(fixed, moving, Eigen::Isometry3d::Identity());
  std::printf("[ rocks ] converged %d, degenerate %d, weak \"%s\", ratio %.3g\n", int(r.converged),
              int(r.degenerate), r.covariance.weak_directions.c_str(), r.covariance.eigen_ratio);
  ASSERT_TRUE(r.has_covariance);
  EXPECT_TRUE(r.converged) << r.failure;
  EXPECT_FALSE(r.degenerate) << r.covariance.weak_directions;
  EXPECT_EQ(r.covariance.weak_directions, "");
  double dr = 0, dt = 0;
  pose_error(r.T_fixed_moving, T_true, dr, dt);
  EXPECT_LT(dt, 1e-4);
  EXPECT_LT(dr, deg_to_rad(0.01));
}

// ---------------------------------------------------------------------------------------------
// 9. Bad input.

void expect_message(const InputError& e, const std::string& part) {
  EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
      << "message: " << e.what() << "\nwanted: " << part;
}

TEST(RegisterDefault, BadCloudsAreInputErrors) {
  // Away from the sensor origin (wavy_grid's first point is (0, 0, 0), a dropped return).
  const RangeMap grid = shifted_points(wavy_grid(), Eigen::Vector3d(0.1, 0.2, 0.5));
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  RangeMap empty;
  expect_message(testing::expect_input_error([&] { register_maps(empty, grid, I); }),
                 "usable points in the fixed");
  expect_message(testing::expect_input_error([&] { register_maps(grid, empty, I); }),
                 "usable points in the moving");
  RangeMap nan = grid;
  nan.points.setConstant(std::numeric_limits<float>::quiet_NaN());
  expect_message(testing::expect_input_error([&] { register_maps(grid, nan, I); }),
                 "0 usable points");
  RangeMap few = grid;
  few.points.conservativeResize(3, 99);
  expect_message(testing::expect_input_error([&] { register_maps(few, grid, I); }),
                 "99 usable points");
  // 100 is enough (rows 10-12 of the grid, from 1 um off: an exact vertex match is rejected,
  // see CloudOntoItselfConvergesInOneIteration).
  few.points = grid.points.middleCols(400, 100);
  EXPECT_NO_THROW(register_maps(grid, few, Eigen::Isometry3d(Eigen::Translation3d(1e-6, 0, 0))));
  // 10 m apart: nothing within the top gate.
  const RangeMap far = shifted_points(grid, Eigen::Vector3d(10.0, 0.0, 0.0));
  expect_message(testing::expect_input_error([&] { register_maps(grid, far, I); }),
                 "too few points in overlap");
  Eigen::Isometry3d bad = I;
  bad.translation().x() = kNaN;
  expect_message(testing::expect_input_error([&] { register_maps(grid, grid, bad); }),
                 "non-finite initial");
  bad = I;
  bad.linear()(1, 1) = std::numeric_limits<double>::infinity();
  expect_message(testing::expect_input_error([&] { register_maps(grid, grid, bad); }),
                 "non-finite initial");
}

TEST(RegisterDefault, MapsWhosePointsCoincideAreInputErrorsNamingTheMap) {
  // A map of one point repeated has no surface.
  const RangeMap grid = wavy_grid_off_origin();
  const Eigen::Isometry3d I(Eigen::Translation3d(1e-6, 0, 0));
  RangeMap one_place;
  one_place.points = grid.points.col(500).replicate(1, 1000);
  const auto which = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const MapInputError& e) {
      return std::make_pair(e.map(), std::string(e.what()));
    }
    ADD_FAILURE() << "no MapInputError";
    return std::make_pair(MapInputError::Map::kFixed, std::string());
  };
  // The default mode drops the 999 duplicates; the paper mode sees 1000 points at one place.
  auto [map, what] = which([&] { register_maps(grid, one_place, I); });
  EXPECT_EQ(map, MapInputError::Map::kMoving);
  EXPECT_NE(what.find("1 usable points in the moving map"), std::string::npos) << what;
  EXPECT_NE(what.find("999 exact duplicates dropped"), std::string::npos) << what;
  std::tie(map, what) = which([&] { register_maps(one_place, grid, I); });
  EXPECT_EQ(map, MapInputError::Map::kFixed);
  RegistrationOptions paper;
  paper.mode = "paper";
  std::tie(map, what) = which([&] { register_maps(grid, one_place, I, paper); });
  EXPECT_EQ(map, MapInputError::Map::kMoving);
  EXPECT_NE(what.find("all lie at one place"), std::string::npos) << what;
  // Too few in overlap names the moving map.
  const RangeMap far = shifted_points(grid, Eigen::Vector3d(10.0, 0.0, 0.0));
  std::tie(map, what) = which([&] { register_maps(grid, far, I); });
  EXPECT_EQ(map, MapInputError::Map::kMoving);
}

TEST(RegisterDefault, AVoxelTooSmallForTheMapsExtentIsAnInputError) {
  // 21 bits of voxel index per axis: 1 um voxels over a 10 m map would merge voxels.
  RangeMap wide = wavy_grid_off_origin();
  wide.points.row(0) *= 1000.0f;
  RegistrationOptions o;
  o.voxel_m = 1e-6;
  expect_message(testing::expect_input_error(
                     [&] { register_maps(wide, wide, Eigen::Isometry3d::Identity(), o); }),
                 "over 2^21 voxels");
}

TEST(RegisterDefault, FewPairsInOverlapAreAnInputError) {
  // icp.hpp: fewer than max(6, min(min_inliers, a tenth of the top level's moving points))
  // pairs within the top gate at the start are an InputError.
  const RangeMap grid = wavy_grid_off_origin();
  RangeMap moving;
  moving.points.resize(3, 1620);
  // 20 points on the grid's interior diagonal, the rest 10 m away; from a 1 um start (an exact
  // vertex match is rejected, see CloudOntoItselfConvergesInOneIteration).
  for (int i = 0; i < 20; ++i) moving.points.col(i) = grid.points.col(41 * (i + 10));
  for (int i = 0; i < 1600; ++i)
    moving.points.col(20 + i) = grid.points.col(i) + Eigen::Vector3f(10.0f, 0, 0);
  const Eigen::Isometry3d T(Eigen::Translation3d(1e-6, 0, 0));
  expect_message(testing::expect_input_error([&] { register_maps(grid, moving, T); }),
                 "too few points in overlap");
}

TEST(RegisterDefault, BadOptionsNameTheKey) {
  const RangeMap grid = wavy_grid();
  const auto bad = [&](const char* key, const std::function<void(RegistrationOptions&)>& set) {
    RegistrationOptions o;
    set(o);
    SCOPED_TRACE(key);
    expect_message(testing::expect_input_error(
                       [&] { register_maps(grid, grid, Eigen::Isometry3d::Identity(), o); }),
                   key);
    expect_message(testing::expect_input_error([&] { o.check(); }), key);
  };
  bad("mode", [](RegistrationOptions& o) { o.mode = "fast"; });
  bad("solver", [](RegistrationOptions& o) { o.solver = "gicp"; });
  bad("coarse_solver", [](RegistrationOptions& o) { o.coarse_solver = "lm"; });
  bad("robust", [](RegistrationOptions& o) { o.robust = "welsch"; });
  bad("normals", [](RegistrationOptions& o) { o.normals = "vertex"; });
  bad("gate_factor", [](RegistrationOptions& o) { o.gate_factor = kNaN; });
  bad("stop_factor", [](RegistrationOptions& o) { o.stop_factor = 0.0; });
  bad("stop_factor", [](RegistrationOptions& o) { o.stop_factor = 1.0; });
  bad("voxel_m", [](RegistrationOptions& o) { o.voxel_m = -0.001; });
  bad("max_levels", [](RegistrationOptions& o) { o.max_levels = 17; });
  bad("first_coarse_factor", [](RegistrationOptions& o) { o.first_coarse_factor = 1.0; });
  bad("first_coarse_factor", [](RegistrationOptions& o) { o.first_coarse_factor = kNaN; });
  bad("threads", [](RegistrationOptions& o) { o.threads = -1; });
  bad("min_inliers", [](RegistrationOptions& o) { o.min_inliers = 5; });
  bad("max_range_m", [](RegistrationOptions& o) { o.max_range_m = -1.0; });
  bad("max_range_m", [](RegistrationOptions& o) { o.max_range_m = kNaN; });
  bad("normal_neighbours", [](RegistrationOptions& o) { o.normal_neighbours = 5; });
}

// ---------------------------------------------------------------------------------------------
// 10. No convergence is a status.

TEST(RegisterDefault, MaxIterationsOneFromAnOffsetDoesNotConverge) {
  const RangeMap fixed = bumpy_grid();
  const Eigen::Isometry3d T_true =
      Eigen::Translation3d(0.03, -0.02, 0.01) *
      Eigen::AngleAxisd(deg_to_rad(5.0), Eigen::Vector3d(0.3, -0.4, 1).normalized());
  const RangeMap moving = fixed.transformed(T_true.inverse());
  RegistrationOptions opt;
  opt.max_iterations = 1;
  const RegistrationResult r = register_maps(fixed, moving, Eigen::Isometry3d::Identity(), opt);
  std::printf("[ max_iterations 1 ] converged %d, failure \"%s\"\n", int(r.converged),
              r.failure.c_str());
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.failure.empty());
  EXPECT_EQ(r.iterations, 1);
  EXPECT_TRUE(r.T_fixed_moving.matrix().allFinite());
}

}  // namespace
}  // namespace roverkit::registration
