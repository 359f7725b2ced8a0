// The paper's hybrid ICP/IPM (methods.md 2.1): surface fans on a plane; the stop rule (a cloud
// onto itself, a known offset, zero thresholds); the Stanford bunny (bun000 onto a moved copy
// of itself, and bun045 onto bun000 from a perturbed ground truth); bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/registration/icp.hpp"
#include "roverkit/registration/surface_fans.hpp"
#include "roverkit_test_config.hpp"
#include "expect_error.hpp"
#include "registration_fixtures.hpp"

namespace roverkit::registration {
namespace {

const std::string kBunny = std::string(ROVERKIT_SHARED_DATA_DIR) + "/bunny/";

void pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double& rot_deg,
                double& trans_m) {
  rot_deg = rad_to_deg(rotation_angle(a.linear().transpose() * b.linear()));
  trans_m = (a.translation() - b.translation()).norm();
}

using test::wavy_grid;

using test::bun000;
using test::shifted_points;

TEST(SurfaceFans, PlaneGivesFacesAndProjections) {
  RangeMap flat = wavy_grid(20, 0.01);
  flat.points.row(2).setZero();
  const Eigen::Matrix3Xd pts = flat.points.cast<double>();
  const SurfaceFans fans(pts);
  EXPECT_EQ(fans.size(), 400u);
  EXPECT_NEAR(fans.median_spacing_m(), 0.01, 1e-6);
  EXPECT_GT(fans.face_count(), 400u * 4);
  // An interior point has a closed fan; a query above the plane projects onto it.
  EXPECT_GE(fans.fan(10 * 20 + 10).size(), 4u);
  const SurfaceMatch m = fans.closest(Eigen::Vector3d(0.1033, 0.0871, 0.002));
  EXPECT_TRUE(m.on_face);
  EXPECT_NEAR(m.distance_m, 0.002, 1e-6);
  EXPECT_NEAR(m.point.x(), 0.1033, 1e-6);
  EXPECT_NEAR(m.point.y(), 0.0871, 1e-6);
  EXPECT_NEAR(std::abs(m.normal.z()), 1.0, 1e-9);
}

// boundary_margin's test: a point on the grid's edge has an open fan, the row inside it has an
// open-fan neighbour, and the points from the second row in are clear of the boundary.
TEST(SurfaceFans, NearOpenFanMarksTheBoundaryAndTheRingInsideIt) {
  RangeMap flat = wavy_grid(20, 0.01);
  flat.points.row(2).setZero();
  const SurfaceFans fans(flat.points.cast<double>());
  const auto at = [](int i, int j) { return static_cast<std::size_t>(i * 20 + j); };
  EXPECT_TRUE(fans.near_open_fan(at(0, 0)));
  EXPECT_TRUE(fans.near_open_fan(at(0, 10)));
  EXPECT_TRUE(fans.near_open_fan(at(1, 10)));
  EXPECT_TRUE(fans.near_open_fan(at(10, 18)));
  EXPECT_FALSE(fans.near_open_fan(at(2, 10)));
  EXPECT_FALSE(fans.near_open_fan(at(10, 10)));
  EXPECT_FALSE(fans.near_open_fan(at(10, 17)));
}

// The fans are built in contiguous chunks, one per thread, joined in point order: the same
// faces, normals and boundary flags whatever the thread count (a 70 x 70 wavy grid: 4900
// points, so that 3 threads each get a chunk).
TEST(SurfaceFans, ThreadsBuildTheSameFans) {
  const Eigen::Matrix3Xd pts = wavy_grid(70, 0.01).points.cast<double>();
  SurfaceFanOptions one;
  one.normal_neighbours = 10;
  SurfaceFanOptions three = one;
  three.threads = 3;
  const SurfaceFans a(pts, one), b(pts, three);
  ASSERT_EQ(a.face_count(), b.face_count());
  EXPECT_GT(a.face_count(), 4900u * 4);
  EXPECT_EQ(a.median_spacing_m(), b.median_spacing_m());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.fan(i), b.fan(i)) << "point " << i;
    ASSERT_EQ(a.near_open_fan(i), b.near_open_fan(i)) << "point " << i;
    ASSERT_EQ(a.normals().col(static_cast<Eigen::Index>(i)),
              b.normals().col(static_cast<Eigen::Index>(i)))
        << "point " << i;
  }
  SurfaceFanOptions bad;
  bad.threads = -1;
  EXPECT_THROW(SurfaceFans(pts, bad), InputError);
}

TEST(SurfaceFans, IsolatedPointsHaveNoFaces) {
  // Seven points on a line far apart plus a cluster: collinear fans are slivers (IPM case).
  Eigen::Matrix3Xd pts(3, 8);
  for (int i = 0; i < 8; ++i) pts.col(i) = Eigen::Vector3d(i * 0.1, 0, 0);
  const SurfaceFans fans(pts);
  EXPECT_EQ(fans.face_count(), 0u);
  const SurfaceMatch m = fans.closest(Eigen::Vector3d(0.31, 0.05, 0));
  EXPECT_FALSE(m.on_face);
  EXPECT_EQ(m.nearest, 3u);
  EXPECT_LT((m.point - pts.col(3)).norm(), 1e-15);
}

TEST(RegisterPaper, CloudOntoItselfConvergesAtOnce) {
  // Off the origin: a point at exactly (0, 0, 0) is an invalid return to the minimum-range filter.
  const RangeMap grid = shifted_points(wavy_grid(), Eigen::Vector3d(0.5, 0.5, 0.0));
  const RegistrationResult r = register_paper(grid, grid, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(r.inliers, grid.size());
  EXPECT_LT((r.T_fixed_moving.matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(r.rmse_m, 1e-7);
}

TEST(RegisterPaper, FarFromTheOriginWorksAboutTheFixedCentroid) {
  // 10 km away: uncentred sums would lose the digits; about the fixed centroid they do not.
  const RangeMap grid = shifted_points(wavy_grid(), Eigen::Vector3d(1e4, -2e4, 300.0));
  const RegistrationResult r = register_paper(grid, grid, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_LT((r.T_fixed_moving.matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(RegisterPaper, KnownSmallOffsetConverges) {
  const RangeMap fixed = wavy_grid();
  const Eigen::Isometry3d T_true = Eigen::Translation3d(0.003, -0.002, 0.001) *
                                   Eigen::AngleAxisd(deg_to_rad(2.0), Eigen::Vector3d(0.2, 0.3, 1).normalized());
  const RangeMap moving = fixed.transformed(T_true.inverse());
  RegistrationOptions opt;
  opt.max_iterations = 200;
  opt.stop_rotation_deg = 1e-3;
  opt.stop_translation_m = 1e-6;
  const RegistrationResult r = register_paper(fixed, moving, Eigen::Isometry3d::Identity(), opt);
  double dr = 0, dt = 0;
  pose_error(r.T_fixed_moving, T_true, dr, dt);
  std::printf("[ grid ] 2 deg / 3.7 mm: %d iterations, %.4g deg, %.4g mm, rmse %.3g mm, %.3f s\n",
              r.iterations, dr, dt * 1e3, r.rmse_m * 1e3, r.seconds);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 1);
  EXPECT_LT(dr, 0.05);
  EXPECT_LT(dt, 1e-4);

  // Zero thresholds: the stop rule never holds, so the loop runs to max_iterations.
  opt.max_iterations = 7;
  opt.stop_rotation_deg = 0.0;
  opt.stop_translation_m = 0.0;
  const RegistrationResult z = register_paper(fixed, moving, Eigen::Isometry3d::Identity(), opt);
  EXPECT_FALSE(z.converged);
  EXPECT_EQ(z.iterations, 7);
}

TEST(RegisterPaper, RelativeStopIsScaleFree) {
  const RangeMap fixed = wavy_grid();
  const Eigen::Isometry3d T_true = Eigen::Translation3d(0.002, 0.001, 0.0) *
                                   Eigen::AngleAxisd(deg_to_rad(1.0), Eigen::Vector3d::UnitZ());
  const RangeMap moving = fixed.transformed(T_true.inverse());
  RegistrationOptions opt;
  opt.relative_stop = true;
  opt.max_iterations = 200;
  const RegistrationResult r = register_paper(fixed, moving, Eigen::Isometry3d::Identity(), opt);
  // x1000: same iterations, translation x1000.
  RangeMap fixed_k = fixed, moving_k = moving;
  fixed_k.points *= 1000.0f;
  moving_k.points *= 1000.0f;
  fixed_k.T_map_sensor.translation() *= 1000.0;  // the sensors too
  moving_k.T_map_sensor.translation() *= 1000.0;
  opt.gate_m *= 1000.0;
  const RegistrationResult k = register_paper(fixed_k, moving_k, Eigen::Isometry3d::Identity(), opt);
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(k.converged);
  EXPECT_EQ(r.iterations, k.iterations);
  EXPECT_NEAR(rotation_angle(r.T_fixed_moving.linear().transpose() * k.T_fixed_moving.linear()), 0.0, 1e-5);
  EXPECT_LT((k.T_fixed_moving.translation() / 1000.0 - r.T_fixed_moving.translation()).norm(), 1e-6);
}

TEST(RegisterPaper, BunnyOntoAMovedCopyOfItself) {
  const RangeMap& fixed = bun000();
  ASSERT_GT(fixed.size(), 40000u);
  const Eigen::Isometry3d T_true = Eigen::Translation3d(Eigen::Vector3d(3, -2, 3).normalized() * 0.005) *
                                   Eigen::AngleAxisd(deg_to_rad(5.0), Eigen::Vector3d(1, 2, 3).normalized());
  const RangeMap moving = fixed.transformed(T_true.inverse());
  // The paper's thresholds (0.01 deg, 0.1 mm per step) stop the linear slide along the surface
  // early; tighter ones (0.001 deg, 1 um) reach the goal.
  for (const bool tight : {false, true}) {
    RegistrationOptions opt;
    opt.max_iterations = 200;
    if (tight) {
      opt.stop_rotation_deg = 1e-3;
      opt.stop_translation_m = 1e-6;
    }
    const RegistrationResult r = register_paper(fixed, moving, Eigen::Isometry3d::Identity(), opt);
    double dr = 0, dt = 0;
    pose_error(r.T_fixed_moving, T_true, dr, dt);
    std::printf("[ bunny ] bun000 onto itself moved 5 deg / 5 mm, stop %g deg / %g mm: converged %d, "
                "%d iterations, %.4g deg, %.4g mm, rmse %.3g mm, %zu inliers, %.2f s\n",
                opt.stop_rotation_deg, opt.stop_translation_m * 1e3, int(r.converged), r.iterations,
                dr, dt * 1e3, r.rmse_m * 1e3, r.inliers, r.seconds);
    EXPECT_TRUE(r.converged);
    if (tight) {
      EXPECT_LT(dr, 0.05);
      EXPECT_LT(dt, 1e-4);
    } else {
      EXPECT_LT(dr, 0.2);
      EXPECT_LT(dt, 1e-3);
    }
  }
}


TEST(RegisterPaper, Bun045OntoBun000FromAPerturbedGroundTruth) {
  const RangeMap& fixed = bun000();
  const RangeMap& moving = test::bun045();
  const Eigen::Isometry3d T_gt = test::T_bun000_bun045();
  // The GT from bun.conf: p000 = R(q)^T p045 + t, q read as (x, y, z, w).
  const Eigen::Quaterniond q(0.955586, 0.00548449, -0.294635, -0.0038555);  // (w, x, y, z)
  const Eigen::Matrix3d R_conf = q.normalized().toRotationMatrix().transpose();
  EXPECT_LT(rad_to_deg(rotation_angle(R_conf.transpose() * T_gt.linear())), 1e-4);

  const Eigen::Isometry3d perturb = Eigen::Translation3d(Eigen::Vector3d(1, -1, 1).normalized() * 0.01) *
                                    Eigen::AngleAxisd(deg_to_rad(5.0), Eigen::Vector3d(-2, 1, 1).normalized());
  const Eigen::Isometry3d T_init = perturb * T_gt;
  double dr0 = 0, dt0 = 0;
  pose_error(T_init, T_gt, dr0, dt0);
  {
    // The paper's loop once, with the default 50 mm gate (partial overlap biases it).
    const RegistrationResult once = register_paper(fixed, moving, T_init, RegistrationOptions());
    double dr = 0, dt = 0;
    pose_error(once.T_fixed_moving, T_gt, dr, dt);
    std::printf("[ bunny ] bun045 -> bun000, default gate 50 mm: converged %d, %d iterations, "
                "%.4g deg, %.4g mm, rmse %.3g mm, %.2f s\n",
                int(once.converged), once.iterations, dr, dt * 1e3, once.rmse_m * 1e3, once.seconds);
  }
  // Coarse to fine gates (the paper's loop at each): 20 mm, then 5 mm, then 2 mm.
  Eigen::Isometry3d T = T_init;
  int iterations = 0;
  double seconds = 0.0;
  RegistrationResult r;
  // The last stage again with tight thresholds (0.001 deg, 1 um), as the slide is slow.
  const double gates[] = {0.02, 0.005, 0.002, 0.002};
  for (int stage = 0; stage < 4; ++stage) {
    const double gate = gates[stage];
    RegistrationOptions opt;
    opt.gate_m = gate;
    opt.max_iterations = 200;
    if (stage == 3) {
      opt.stop_rotation_deg = 1e-3;
      opt.stop_translation_m = 1e-6;
    }
    r = register_paper(fixed, moving, T, opt);
    T = r.T_fixed_moving;
    iterations += r.iterations;
    seconds += r.seconds;
    double dr = 0, dt = 0;
    pose_error(T, T_gt, dr, dt);
    std::printf("[ bunny ] bun045 -> bun000, gate %4.1f mm: converged %d, %3d iterations, "
                "%.4g deg, %.4g mm, rmse %.3g mm, %zu inliers, %.2f s\n",
                gate * 1e3, int(r.converged), r.iterations, dr, dt * 1e3, r.rmse_m * 1e3,
                r.inliers, r.seconds);
  }
  double dr = 0, dt = 0;
  pose_error(T, T_gt, dr, dt);
  std::printf("[ bunny ] bun045 -> bun000 from %.3g deg / %.3g mm: %.4g deg / %.4g mm after %d "
              "iterations, %.2f s\n", dr0, dt0 * 1e3, dr, dt * 1e3, iterations, seconds);
  EXPECT_LT(dr, 1.0);
}

TEST(RegisterPaper, FewerThan100FinitePointsIsAnInputError) {
  RangeMap small = wavy_grid(10, 0.01);  // 100 points
  const float nan = std::numeric_limits<float>::quiet_NaN();
  small.points.col(3).setConstant(nan);  // 99 finite
  const RangeMap good = wavy_grid();
  testing::expect_input_error([&] { register_paper(small, good, Eigen::Isometry3d::Identity()); });
  testing::expect_input_error([&] { register_paper(good, small, Eigen::Isometry3d::Identity()); });
  // NaN points are dropped, not fatal, when enough remain.
  RangeMap holes = good;
  for (Eigen::Index i = 0; i < holes.points.cols(); i += 10) holes.points(1, i) = nan;
  const RegistrationResult r = register_paper(good, holes, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.inliers, good.size() - good.size() / 10);
}

TEST(RegisterPaper, OptionsAreChecked) {
  const RangeMap g = wavy_grid();
  RegistrationOptions opt;
  opt.gate_m = std::numeric_limits<double>::quiet_NaN();
  testing::expect_input_error([&] { register_paper(g, g, Eigen::Isometry3d::Identity(), opt); });
  opt = {};
  opt.mode = "robust";
  testing::expect_input_error([&] { register_paper(g, g, Eigen::Isometry3d::Identity(), opt); });
}

TEST(RegisterPaper, TooFewPairsIsNotConverged) {
  const RangeMap g = wavy_grid();
  const RangeMap far = shifted_points(g, Eigen::Vector3d(0, 0, 1.0));
  const RegistrationResult r = register_paper(g, far, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.inliers, 0u);
  EXPECT_EQ(r.iterations, 0);
}

}  // namespace
}  // namespace roverkit::registration
