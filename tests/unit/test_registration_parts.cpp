// The parts of the default registration mode (methods.md 2.3-2.4): robust kernels and their
// scale, voxel centroids and the Morton order, the Gauss-Newton point-to-plane step and the
// perturbation it returns.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/registration/point_to_plane.hpp"
#include "roverkit/registration/robust_kernel.hpp"
#include "roverkit/registration/voxel_pyramid.hpp"
#include "roverkit/sim/seeded_random.hpp"

namespace roverkit::registration {
namespace {

// ---------------------------------------------------------------------------------------------
// Robust kernels.

TEST(RegistrationPartsRobust, ValueAtZeroAtScaleAndFarOut) {
  const double c = 0.004, far = 100.0 * c;
  for (const RobustKernel k : {RobustKernel::kNone, RobustKernel::kHuber, RobustKernel::kCauchy,
                               RobustKernel::kTukey, RobustKernel::kGemanMcClure}) {
    SCOPED_TRACE(to_string(k));
    EXPECT_EQ(robust_weight(k, 0.0, c), 1.0);
  }
  // At e = c (either sign).
  for (const double e : {c, -c}) {
    EXPECT_EQ(robust_weight(RobustKernel::kNone, e, c), 1.0);
    EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::kHuber, e, c), 1.0);
    EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::kCauchy, e, c), 0.5);
    EXPECT_EQ(robust_weight(RobustKernel::kTukey, e, c), 0.0);
    EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::kGemanMcClure, e, c), 0.25);
  }
  // Half the scale.
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::kTukey, 0.5 * c, c), 0.5625);       // (1 - 1/4)^2
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::kGemanMcClure, 0.5 * c, c), 0.64);  // (1/1.25)^2
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::kCauchy, 0.5 * c, c), 0.8);
  // Far out: 100 c.
  EXPECT_EQ(robust_weight(RobustKernel::kNone, far, c), 1.0);
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::kHuber, -far, c), 0.01);
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::kCauchy, far, c), 1.0 / 10001.0);
  EXPECT_EQ(robust_weight(RobustKernel::kTukey, far, c), 0.0);
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::kGemanMcClure, far, c), 1.0 / (10001.0 * 10001.0));
  // robust_weights applies robust_weight to each residual for the non-rank kernels.
  const std::vector<double> e = {0.0, c, -2 * c, 0.3 * c};
  std::vector<double> w = {7.0};  // overwritten and resized
  robust_weights(RobustKernel::kGemanMcClure, e, c, w);
  ASSERT_EQ(w.size(), e.size());
  for (std::size_t i = 0; i < e.size(); ++i)
    EXPECT_EQ(w[i], robust_weight(RobustKernel::kGemanMcClure, e[i], c));
}

TEST(RegistrationPartsRobust, TrimmedKeepsTheSmallest75Percent) {
  // 100 distinct residuals, shuffled, alternating signs: the 75 smallest |e| get 1.
  std::vector<double> e(100);
  for (int i = 0; i < 100; ++i)
    e[static_cast<std::size_t>(i)] = (i % 2 ? -1.0 : 1.0) * 1e-3 * (i + 1);
  std::mt19937 rng(5);
  std::shuffle(e.begin(), e.end(), rng);
  std::vector<double> w;
  robust_weights(RobustKernel::kTrimmed, e, 1.0, w);
  ASSERT_EQ(w.size(), e.size());
  int kept = 0;
  double largest_kept = 0.0, smallest_dropped = 1e9;
  for (std::size_t i = 0; i < e.size(); ++i) {
    EXPECT_TRUE(w[i] == 0.0 || w[i] == 1.0);
    if (w[i] == 1.0) {
      ++kept;
      largest_kept = std::max(largest_kept, std::abs(e[i]));
    } else {
      smallest_dropped = std::min(smallest_dropped, std::abs(e[i]));
    }
  }
  EXPECT_LT(largest_kept, smallest_dropped);  // a threshold on |e|, whatever the count
  EXPECT_GE(kept, 75);
  EXPECT_LE(kept, 76);
  // robust_weight itself gives 1 for trimmed: its weight is a rank, decided by robust_weights.
  EXPECT_EQ(robust_weight(RobustKernel::kTrimmed, 1e6, 1.0), 1.0);
}

TEST(RegistrationPartsRobust, TrimmedKeepsExactly75Percent) {
  // floor(3n/4) kept, at least one.
  for (const int n : {4, 8, 100}) {
    std::vector<double> e(static_cast<std::size_t>(n));
    std::iota(e.begin(), e.end(), 1.0);
    std::vector<double> w;
    robust_weights(RobustKernel::kTrimmed, e, 1.0, w);
    EXPECT_EQ(std::count(w.begin(), w.end(), 1.0), 3 * n / 4) << "n = " << n;
  }
}

TEST(RegistrationPartsRobust, ScaleIsThreeRobustSigmasWithAFloor) {
  // |e| = 1..5 mm: MAD about zero = 3 mm.
  const std::vector<double> e = {-0.001, 0.002, -0.003, 0.004, 0.005};
  EXPECT_DOUBLE_EQ(robust_scale(e, 0.0), 3.0 * 1.4826 * 0.003);
  EXPECT_DOUBLE_EQ(robust_scale(e, 1e-4), 3.0 * 1.4826 * 0.003);
  // The floor wins over a smaller MAD scale.
  EXPECT_EQ(robust_scale(e, 0.05), 0.05);
  EXPECT_EQ(robust_scale(std::vector<double>(50, 0.0), 2e-4), 2e-4);
  // No residuals: the floor.
  EXPECT_EQ(robust_scale({}, 3e-4), 3e-4);
  // An outlier does not move it (the median does not see it).
  std::vector<double> with_outlier = e;
  with_outlier.push_back(10.0);
  with_outlier.push_back(-0.0025);
  // |e| sorted: 1, 2, 2.5, 3, 4, 5, 10000 mm: median 3 mm.
  EXPECT_DOUBLE_EQ(robust_scale(with_outlier, 0.0), 3.0 * 1.4826 * 0.003);
  // Gaussian residuals: c is about 3 sigma.
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 0.002);
  std::vector<double> gauss(20001);
  for (double& v : gauss) v = g(rng);
  EXPECT_NEAR(robust_scale(gauss, 0.0), 3 * 0.002, 0.03 * 0.006);
}

TEST(RegistrationPartsRobust, ParseEveryNameAndABadOne) {
  const std::vector<std::string>& names = robust_kernel_names();
  ASSERT_EQ(names.size(), 6u);
  const RobustKernel kernels[] = {RobustKernel::kNone,         RobustKernel::kHuber,
                                  RobustKernel::kCauchy,       RobustKernel::kTukey,
                                  RobustKernel::kGemanMcClure, RobustKernel::kTrimmed};
  for (const RobustKernel k : kernels) {
    const std::string name = to_string(k);
    EXPECT_EQ(parse_robust_kernel(name), k) << name;
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  }
  for (const std::string& name : names) EXPECT_EQ(to_string(parse_robust_kernel(name)), name);
  for (const std::string bad : {"welsch", "", "Huber", "geman-mcclure", "none "}) {
    const InputError e = testing::expect_input_error([&] { parse_robust_kernel(bad); });
    const std::string what = e.what();
    EXPECT_NE(what.find("robust"), std::string::npos) << what;
    EXPECT_NE(what.find("\"" + bad + "\""), std::string::npos) << what;
    EXPECT_NE(what.find("geman_mcclure"), std::string::npos) << what;
  }
}

// ---------------------------------------------------------------------------------------------
// Voxel centroids.

TEST(RegistrationPartsVoxel, CentroidMeanSigmaOrderAndCount) {
  // Voxel 1 cm; the cloud's minimum is the grid origin, (0, 0, 0) here.
  const double v = 0.01;
  SigmaCloud c;
  std::vector<Eigen::Vector3d> pts = {
      {0.000, 0.000, 0.000},  // voxel (0,0,0)
      {0.0252, 0.0011, 0.0031}, {0.0281, 0.0093, 0.0052},
      {0.0207, 0.0044, 0.0099},                            // voxel (2,0,0)
      {0.0035, 0.0335, 0.0015}, {0.0061, 0.0381, 0.0085},  // voxel (0,3,0)
      {0.0045, 0.0005, 0.0412},                            // voxel (0,0,4)
  };
  const std::vector<double> sig = {0.001, 0.002, 0.004, 0.006, 0.003, 0.005, 0.007};
  // Shuffled input order: the output is in the voxels' Morton order (bits x y z from bit 0).
  const std::vector<int> order = {3, 5, 0, 6, 1, 4, 2};
  c.points.resize(3, 7);
  for (int i = 0; i < 7; ++i) {
    c.points.col(i) = pts[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
    c.sigma.push_back(sig[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])]);
  }
  const SigmaCloud out = voxel_centroids(c, v);
  ASSERT_EQ(out.size(), 4);
  ASSERT_EQ(out.sigma.size(), 4u);
  const Eigen::Vector3d cl = (pts[1] + pts[2] + pts[3]) / 3.0;
  const Eigen::Vector3d c3 = (pts[4] + pts[5]) / 2.0;
  // Morton codes: (0,0,0) 0, (2,0,0) 8, (0,3,0) 18, (0,0,4) 256.
  EXPECT_LT((out.points.col(0) - pts[0]).norm(), 1e-15);
  EXPECT_LT((out.points.col(1) - cl).norm(), 1e-15);
  EXPECT_LT((out.points.col(2) - c3).norm(), 1e-15);
  EXPECT_LT((out.points.col(3) - pts[6]).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(out.sigma[0], 0.001);
  EXPECT_DOUBLE_EQ(out.sigma[1], 0.004);  // mean of 2, 4, 6 mm
  EXPECT_DOUBLE_EQ(out.sigma[2], 0.004);  // mean of 3 and 5 mm, not / sqrt(2)
  EXPECT_DOUBLE_EQ(out.sigma[3], 0.007);

  // Deterministic: any input order gives the same output, bit for bit.
  SigmaCloud d;
  d.points.resize(3, 7);
  for (int i = 0; i < 7; ++i) {
    d.points.col(i) = pts[static_cast<std::size_t>(i)];
    d.sigma.push_back(sig[static_cast<std::size_t>(i)]);
  }
  const SigmaCloud out2 = voxel_centroids(d, v);
  ASSERT_EQ(out2.size(), out.size());
  // Within a voxel the sum order may differ with the input order: equal to round-off.
  EXPECT_LT((out2.points - out.points).cwiseAbs().maxCoeff(), 1e-17);
  EXPECT_EQ(voxel_centroids(d, v).points, out2.points);
  // Without sigma: none out. Empty in: empty out.
  d.sigma.clear();
  EXPECT_TRUE(voxel_centroids(d, v).sigma.empty());
  EXPECT_EQ(voxel_centroids(SigmaCloud{}, v).size(), 0);
}

// The Morton order of a cloud large enough for the radix sort (over 512 points), against the
// plain definition: each point's cell key, sorted with std::sort on (key, index). Clumps of
// points share cells, so equal keys must keep their input order.
TEST(RegistrationPartsVoxel, MortonOrderMatchesASortOnKeyAndIndex) {
  std::mt19937_64 rng(11);
  SigmaCloud c;
  const int n = 5000;
  c.points.resize(3, n);
  for (int i = 0; i < n; ++i) {
    // Half the points on a coarse lattice (many share a cell), half anywhere in 2 x 1 x 0.5 m.
    const bool lattice = i % 2 == 0;
    for (int a = 0; a < 3; ++a) {
      const double u = sim::uniform01(rng) * (a == 0 ? 2.0 : a == 1 ? 1.0 : 0.5);
      c.points(a, i) = lattice ? std::floor(u * 8.0) / 8.0 : u;
    }
    c.sigma.push_back(0.001 * (1 + i % 7));
  }
  // The reference: spatially_ordered's grid (1024 cells over the largest extent).
  const Eigen::Vector3d lo = c.points.rowwise().minCoeff();
  const double inv = 1.0 / ((c.points.rowwise().maxCoeff() - lo).maxCoeff() / 1024.0);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  for (int i = 0; i < n; ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const auto q = static_cast<std::uint64_t>(
          std::min(std::max(std::floor((c.points(a, i) - lo[a]) * inv), 0.0), 2097151.0));
      for (int b = 0; b < 21; ++b) key |= ((q >> b) & 1ULL) << (3 * b + a);
    }
    keyed.emplace_back(key, static_cast<std::uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  const SigmaCloud out = spatially_ordered(c);
  ASSERT_EQ(out.size(), n);
  ASSERT_EQ(out.sigma.size(), static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const Eigen::Index i = keyed[static_cast<std::size_t>(k)].second;
    ASSERT_EQ(out.points.col(k), c.points.col(i)) << "position " << k;
    ASSERT_EQ(out.sigma[static_cast<std::size_t>(k)], c.sigma[static_cast<std::size_t>(i)]);
  }
}

TEST(RegistrationPartsVoxel, CountOnAJitteredGrid) {
  // A 20 x 20 x 1 grid at 1 cm, jittered by under 2 mm about the cell centres: a 2 cm voxel
  // holds 2 x 2 points, so 100 voxels of 4 points each, at the means of their points.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jit(-0.002, 0.002);
  SigmaCloud c;
  c.points.resize(3, 400);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      c.points.col(i * 20 + j) =
          Eigen::Vector3d(0.005 + 0.01 * i + jit(rng), 0.005 + 0.01 * j + jit(rng), jit(rng));
  // The lower corner of the grid at (0, 0, min z): pin it with a point.
  c.points.col(0) = Eigen::Vector3d(0.0, 0.0, c.points.row(2).minCoeff());
  const SigmaCloud out = voxel_centroids(c, 0.02);
  EXPECT_EQ(out.size(), 100);
  EXPECT_TRUE(out.sigma.empty());
  // The mean of the centroids equals the mean of the points (every voxel holds 4).
  EXPECT_LT((out.points.rowwise().mean() - c.points.rowwise().mean()).norm(), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// The point-to-plane step and perturbation_about.

struct Surface {
  std::vector<Eigen::Vector3d> c, n;
};

// A wavy surface z = 0.05 sin(2 pi 1.3 x) cos(2 pi 0.9 y) + 0.2 x + 0.1 y on a 30 x 30 grid
// (3 cm) centred at (0.4, -0.2, 0.1), with its analytic unit normals [m].
Surface wavy_surface(bool flat = false) {
  Surface s;
  const double a = flat ? 0.0 : 0.05, kx = 2 * 3.14159265358979323846 * 1.3,
               ky = 2 * 3.14159265358979323846 * 0.9;
  const double sx = flat ? 0.0 : 0.2, sy = flat ? 0.0 : 0.1;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) {
      const double x = (i - 14.5) * 0.03, y = (j - 14.5) * 0.03;
      const double gx = a * kx * std::cos(kx * x) * std::cos(ky * y) + sx;
      const double gy = -a * ky * std::sin(kx * x) * std::sin(ky * y) + sy;
      const double z = a * std::sin(kx * x) * std::cos(ky * y) + sx * x + sy * y;
      s.c.push_back(Eigen::Vector3d(x + 0.4, y - 0.2, z + 0.1));
      s.n.push_back(Eigen::Vector3d(-gx, -gy, 1.0).normalized());
    }
  return s;
}

Eigen::Vector3d mean_of(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& p : v) m += p;
  return m / static_cast<double>(v.size());
}

double rms_about(const std::vector<Eigen::Vector3d>& v, const Eigen::Vector3d& c) {
  double s = 0.0;
  for (const auto& p : v) s += (p - c).squaredNorm();
  return std::sqrt(s / static_cast<double>(v.size()));
}

// Exact pairs: p_i = D^-1 c_i, so the step that maps p onto c is D.
std::vector<PairTerm> exact_pairs(const Surface& s, const Eigen::Isometry3d& D) {
  std::vector<PairTerm> pairs;
  const Eigen::Isometry3d Di = D.inverse();
  for (std::size_t i = 0; i < s.c.size(); ++i) {
    PairTerm t;
    t.c = s.c[i];
    t.n = s.n[i];
    t.p = Di * s.c[i];
    pairs.push_back(t);
  }
  return pairs;
}

// The error of an increment against D as a 6-vector norm (translation [m], rotation [rad]).
double step_error(const Eigen::Isometry3d& T, const Eigen::Isometry3d& D) {
  const Eigen::Isometry3d E = T * D.inverse();
  return std::max((E.translation()).norm(), rotation_angle(E.linear()));
}

TEST(RegistrationPartsPlaneStep, OneStepIsFirstOrderIteratingIsExact) {
  const Surface s = wavy_surface();
  const Eigen::Vector3d centre = mean_of(s.c);
  const double L = rms_about(s.c, centre);
  const std::vector<double> w(s.c.size(), 1.0);
  Vector6d xi_dir;
  xi_dir << 0.6, -0.3, 0.5, 0.4, -0.7, 0.9;  // (m, rad) per unit epsilon
  double err_prev = 0.0;
  for (const double eps : {1e-2, 1e-3}) {
    const Eigen::Isometry3d D = perturbation_about(eps * xi_dir, centre);
    const std::vector<PairTerm> pairs = exact_pairs(s, D);
    const PlaneStep step = point_to_plane_step(pairs, w, centre, L, 1e-6);
    ASSERT_TRUE(step.ok);
    EXPECT_EQ(step.weak_directions, 0);
    const double err = step_error(step.T, D);
    // First order: the error is O(eps^2), far under eps itself.
    EXPECT_LT(err, 2.0 * eps * eps) << "eps " << eps;
    if (err_prev > 0.0) {
      EXPECT_LT(err, err_prev / 30.0);
    }  // x10 smaller eps: ~x100 smaller error
    err_prev = err;
    // The step's T is perturbation_about of its xi.
    EXPECT_LT(
        (step.T.matrix() - perturbation_about(step.xi, centre).matrix()).cwiseAbs().maxCoeff(),
        1e-15);
  }
  // Iterating (pairs re-mapped by each step, the targets and normals fixed) recovers D to 1e-9.
  const Eigen::Isometry3d D = perturbation_about(1e-2 * xi_dir, centre);
  std::vector<PairTerm> pairs = exact_pairs(s, D);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int it = 0; it < 8; ++it) {
    const PlaneStep step = point_to_plane_step(pairs, w, centre, L, 1e-6);
    ASSERT_TRUE(step.ok);
    T = step.T * T;
    for (PairTerm& q : pairs) q.p = step.T * q.p;
  }
  EXPECT_LT(step_error(T, D), 1e-9);
}

TEST(RegistrationPartsPlaneStep, PlaneLeavesXYYawAlone) {
  const Surface s = wavy_surface(/*flat=*/true);
  const Eigen::Vector3d centre = mean_of(s.c);
  const double L = rms_about(s.c, centre);
  Vector6d xi;
  xi << 0.004, -0.003, 0.002, 0.01, -0.02, 0.03;
  const Eigen::Isometry3d D = perturbation_about(xi, centre);
  const std::vector<PairTerm> pairs = exact_pairs(s, D);
  const PlaneStep step =
      point_to_plane_step(pairs, std::vector<double>(pairs.size(), 1.0), centre, L, 1e-6);
  ASSERT_TRUE(step.ok);
  EXPECT_EQ(step.weak_directions, 3);
  EXPECT_NEAR(step.xi[0], 0.0, 1e-12);
  EXPECT_NEAR(step.xi[1], 0.0, 1e-12);
  EXPECT_NEAR(step.xi[5], 0.0, 1e-12);
  // z, roll and pitch are observed: recovered to first order.
  EXPECT_NEAR(step.xi[2], xi[2], 1e-3);
  EXPECT_NEAR(step.xi[3], xi[3], 2e-3);
  EXPECT_NEAR(step.xi[4], xi[4], 2e-3);
}

TEST(RegistrationPartsPlaneStep, TooFewPairsOrZeroWeightsAreNotOk) {
  const Surface s = wavy_surface();
  const Eigen::Vector3d centre = mean_of(s.c);
  std::vector<PairTerm> pairs =
      exact_pairs(s, Eigen::Isometry3d(Eigen::Translation3d(0.001, 0, 0)));
  std::vector<PairTerm> five(pairs.begin(), pairs.begin() + 5);
  EXPECT_FALSE(point_to_plane_step(five, std::vector<double>(5, 1.0), centre, 0.3, 1e-6).ok);
  EXPECT_FALSE(
      point_to_plane_step(pairs, std::vector<double>(pairs.size(), 0.0), centre, 0.3, 1e-6).ok);
  EXPECT_FALSE(point_to_plane_step(pairs, std::vector<double>(3, 1.0), centre, 0.3, 1e-6)
                   .ok);  // size mismatch
}

TEST(RegistrationPartsPerturbation, MatchesTranslateRotateTranslateBack) {
  const Eigen::Vector3d centre(1.5, -2.0, 0.7);
  Vector6d xi;
  xi << 0.03, -0.02, 0.05, 0.2, -0.1, 0.3;
  const Eigen::Vector3d omega = xi.tail<3>();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
  const Eigen::Isometry3d expected = Eigen::Translation3d(centre + xi.head<3>()) *
                                     Eigen::Isometry3d(R) * Eigen::Translation3d(-centre);
  const Eigen::Isometry3d T = perturbation_about(xi, centre);
  EXPECT_LT((T.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-14);
  // The centre moves by dt only.
  EXPECT_LT((T * centre - (centre + xi.head<3>())).norm(), 1e-14);
  // xi = 0: the identity; pure translation: a translation.
  EXPECT_EQ(perturbation_about(Vector6d::Zero(), centre).matrix(), Eigen::Matrix4d::Identity());
  Vector6d t = Vector6d::Zero();
  t.head<3>() = Eigen::Vector3d(0.1, 0.2, 0.3);
  const Eigen::Isometry3d Tt = perturbation_about(t, centre);
  EXPECT_LT((Tt.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((Tt.translation() - t.head<3>()).norm(), 1e-15);
}

}  // namespace
}  // namespace roverkit::registration
