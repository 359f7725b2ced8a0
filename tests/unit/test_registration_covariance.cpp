// Covariance and degeneracy of a point-to-surface registration (methods.md 2.4): the sandwich
// against H^-1, a Monte-Carlo of the linearised point-to-plane solve (known and unknown sigma),
// the xyzrpy Jacobian G, a plane, a plane with one rock, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/registration/covariance.hpp"

namespace roverkit::registration {
namespace {

constexpr double kPi = 3.14159265358979323846;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// A height field z = f(x, y) on an n x n grid centred on the origin with the given spacing [m];
// `height` returns z and fills the gradient (dz/dx, dz/dy). Pairs are noise-free (p = c).
using HeightField = std::function<double(double, double, double&, double&)>;

std::vector<PairTerm> grid_pairs(int n, double spacing_m, const HeightField& height,
                                 double sigma2 = 1e-6) {
  std::vector<PairTerm> pairs;
  const double half = 0.5 * (n - 1) * spacing_m;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = i * spacing_m - half, y = j * spacing_m - half;
      double gx = 0.0, gy = 0.0;
      const double z = height(x, y, gx, gy);
      PairTerm pt;
      pt.c = Eigen::Vector3d(x, y, z);
      pt.p = pt.c;
      pt.n = Eigen::Vector3d(-gx, -gy, 1.0).normalized();
      pt.sigma2 = sigma2;
      pairs.push_back(pt);
    }
  return pairs;
}

// Well conditioned: a sinusoid on a tilted plane, 30 x 30 over 0.87 m [m].
double wavy(double x, double y, double& gx, double& gy) {
  const double a = 0.05, kx = 2 * kPi * 1.3, ky = 2 * kPi * 0.9;
  gx = a * kx * std::cos(kx * x) * std::cos(ky * y) + 0.2;
  gy = -a * ky * std::sin(kx * x) * std::sin(ky * y) + 0.1;
  return a * std::sin(kx * x) * std::cos(ky * y) + 0.2 * x + 0.1 * y;
}
std::vector<PairTerm> wavy_pairs(double sigma2 = 1e-6) {
  return grid_pairs(30, 0.03, wavy, sigma2);
}

double flat(double, double, double& gx, double& gy) {
  gx = gy = 0.0;
  return 0.0;
}

// The plane z = 0 with a hemispherical rock of radius R at (x0, y0) [m].
HeightField plane_with_rock(double x0, double y0, double R) {
  return [=](double x, double y, double& gx, double& gy) {
    const double dx = x - x0, dy = y - y0, r2 = dx * dx + dy * dy;
    if (r2 >= R * R) {
      gx = gy = 0.0;
      return 0.0;
    }
    const double z = std::sqrt(R * R - r2);
    gx = -dx / z;  // normal (dx, dy, z) / R
    gy = -dy / z;
    return z;
  };
}

Vector6d jacobian_row(const PairTerm& pt, const Eigen::Vector3d& c_bar) {
  Vector6d J;
  J.head<3>() = pt.n;
  J.tail<3>() = (pt.p - c_bar).cross(pt.n);
  return J;
}

Eigen::Vector3d centroid_of(const std::vector<PairTerm>& pairs) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const PairTerm& pt : pairs) c += pt.c;
  return c / static_cast<double>(pairs.size());
}

// T(xi) = Tr(c_bar + dt) Rot(exp omega) Tr(-c_bar) T_fixed_moving (methods.md 2.4).
Eigen::Isometry3d perturbed(const Vector6d& xi, const Eigen::Vector3d& c_bar,
                            const Eigen::Isometry3d& T_fixed_moving) {
  const Eigen::Vector3d omega = xi.tail<3>();
  const double angle = omega.norm();
  const Eigen::Matrix3d R = angle > 0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix()
                                      : Eigen::Matrix3d::Identity();
  Eigen::Isometry3d T_delta = Eigen::Isometry3d::Identity();
  T_delta.linear() = R;
  T_delta.translation() = c_bar + xi.head<3>() - R * c_bar;
  return T_delta * T_fixed_moving;
}

Vector6d xyzrpy_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  Vector6d d = xyzrpy_from_pose(a) - xyzrpy_from_pose(b);
  for (int k = 3; k < 6; ++k) d[k] = wrap_to_pi(d[k]);
  return d;
}

// Linearised point-to-plane least squares for xi: min sum w (J xi + e)^2, a 6x6 normal solve.
Vector6d solve_xi(const std::vector<PairTerm>& pairs, const std::vector<double>& w,
                  const Eigen::Vector3d& c_bar) {
  Matrix6d A = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Vector6d J = jacobian_row(pairs[i], c_bar);
    const double e = pairs[i].n.dot(pairs[i].p - pairs[i].c);
    A += w[i] * J * J.transpose();
    b -= w[i] * e * J;
  }
  return A.ldlt().solve(b);
}

Matrix6d sample_covariance(const std::vector<Vector6d>& xs) {
  Vector6d mean = Vector6d::Zero();
  for (const Vector6d& x : xs) mean += x;
  mean /= static_cast<double>(xs.size());
  Matrix6d C = Matrix6d::Zero();
  for (const Vector6d& x : xs) C += (x - mean) * (x - mean).transpose();
  return C / static_cast<double>(xs.size() - 1);
}

double min_eigenvalue(const Matrix6d& C) {  // as registration.csv's reader tests SPD
  return Eigen::SelfAdjointEigenSolver<Matrix6d>(C, Eigen::EigenvaluesOnly).eigenvalues()[0];
}

void expect_diagonal_within(const Matrix6d& predicted, const Matrix6d& sample, double rel,
                            const char* what) {
  for (int k = 0; k < 6; ++k) {
    std::printf("  %s[%d]: predicted sigma %.4g, sample %.4g (variance ratio %.3f)\n", what, k,
                std::sqrt(predicted(k, k)), std::sqrt(sample(k, k)),
                sample(k, k) / predicted(k, k));
    EXPECT_NEAR(sample(k, k) / predicted(k, k), 1.0, rel) << what << " diagonal " << k;
  }
}

TEST(RegistrationCovariance, SandwichIsScaledHInverseWithoutRobustWeights) {
  std::vector<PairTerm> pairs = wavy_pairs(4e-6);
  const Eigen::Vector3d c_bar = centroid_of(pairs);
  Matrix6d H = Matrix6d::Zero();
  for (const PairTerm& pt : pairs)
    H += jacobian_row(pt, c_bar) * jacobian_row(pt, c_bar).transpose() / 4e-6;
  CovarianceOptions opt;
  opt.covariance_scale = 2.5;
  const RegistrationCovariance cov =
      registration_covariance(pairs, Eigen::Isometry3d::Identity(), opt);
  const Matrix6d expected = 2.5 * H.inverse();
  EXPECT_LT((cov.xi - expected).norm(), 1e-9 * expected.norm());
  EXPECT_LT((cov.centroid - c_bar).norm(), 1e-12);
  EXPECT_TRUE(std::isnan(cov.residual_variance_m2));

  // With robust weights and varying sigma it is the sandwich, no longer H^-1.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.2, 1.0);
  Matrix6d Hw = Matrix6d::Zero(), Mw = Matrix6d::Zero();
  for (PairTerm& pt : pairs) {
    pt.rho = uni(rng);
    pt.sigma2 = 1e-6 * (1.0 + 3.0 * uni(rng));
    const Vector6d J = jacobian_row(pt, c_bar);
    const double w = pt.rho / pt.sigma2;
    Hw += w * J * J.transpose();
    Mw += w * w * pt.sigma2 * J * J.transpose();
  }
  const RegistrationCovariance robust =
      registration_covariance(pairs, Eigen::Isometry3d::Identity());
  const Matrix6d sandwich = Hw.inverse() * Mw * Hw.inverse();
  EXPECT_LT((robust.xi - sandwich).norm(), 1e-9 * sandwich.norm());
  EXPECT_GT((robust.xi - Hw.inverse()).norm(), 0.1 * sandwich.norm());
}

// Gaussian noise sigma_i along the normals on the moving points, fixed robust weights rho_i;
// 500 exact linearised solves against the predicted Sigma_xi and its xyzrpy form.
TEST(RegistrationCovariance, MonteCarloMatchesKnownSigmaSandwich) {
  const std::vector<PairTerm> truth = wavy_pairs();
  std::vector<PairTerm> pairs = truth;
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> w(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const double sigma_m = 0.0005 + 0.0015 * uni(rng);  // 0.5 to 2 mm
    pairs[i].sigma2 = sigma_m * sigma_m;
    pairs[i].rho = 0.3 + 0.7 * uni(rng);
    w[i] = pairs[i].rho / pairs[i].sigma2;
  }
  // yaw just under pi: the samples and G both cross the wrap.
  const Eigen::Isometry3d T_fixed_moving =
      pose_from_xyzrpy((Vector6d() << 0.4, -0.3, 0.1, 0.05, -0.04, kPi - 0.0005).finished());
  const RegistrationCovariance cov = registration_covariance(pairs, T_fixed_moving);
  EXPECT_FALSE(cov.degenerate);

  const Eigen::Vector3d c_bar = centroid_of(pairs);
  std::vector<Vector6d> xis, xyzrpys;
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<PairTerm> noisy = pairs;
    for (std::size_t i = 0; i < noisy.size(); ++i)
      noisy[i].p = truth[i].c + std::sqrt(pairs[i].sigma2) * normal(rng) * truth[i].n;
    const Vector6d xi = solve_xi(noisy, w, c_bar);
    xis.push_back(xi);
    xyzrpys.push_back(xyzrpy_difference(perturbed(xi, c_bar, T_fixed_moving), T_fixed_moving));
  }
  std::printf("known sigma, rho in [0.3, 1], 900 pairs, 500 trials:\n");
  expect_diagonal_within(cov.xi, sample_covariance(xis), 0.2, "xi");
  expect_diagonal_within(cov.xyzrpy, sample_covariance(xyzrpys), 0.2, "xyzrpy");
  EXPECT_GT(min_eigenvalue(cov.xyzrpy), 0.0);
}

// sigma2 NaN: constant sigma = 1 mm, rho in [0.3, 1]; each trial's pairs at its own solution.
TEST(RegistrationCovariance, MonteCarloMatchesResidualVariance) {
  const std::vector<PairTerm> truth = wavy_pairs();
  const double sigma_m = 0.001;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> rho(truth.size());
  for (double& r : rho) r = 0.3 + 0.7 * uni(rng);
  const Eigen::Vector3d c_bar = centroid_of(truth);
  const Eigen::Isometry3d T_fixed_moving = Eigen::Isometry3d::Identity();

  std::vector<Vector6d> xis;
  Matrix6d predicted_sum = Matrix6d::Zero();
  double s2_sum = 0.0, s2_min = 1e300, s2_max = 0.0;
  const int trials = 500;
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<PairTerm> noisy = truth;
    for (std::size_t i = 0; i < noisy.size(); ++i) {
      noisy[i].p = truth[i].c + sigma_m * normal(rng) * truth[i].n;
      noisy[i].rho = rho[i];
      noisy[i].sigma2 = kNaN;
    }
    const Vector6d xi = solve_xi(noisy, rho, c_bar);
    xis.push_back(xi);
    for (PairTerm& pt : noisy)  // the pairs at the final (linearised) estimate
      pt.p += xi.head<3>() + xi.tail<3>().cross(pt.p - c_bar);
    const RegistrationCovariance cov = registration_covariance(noisy, T_fixed_moving);
    predicted_sum += cov.xi;
    s2_sum += cov.residual_variance_m2;
    s2_min = std::min(s2_min, cov.residual_variance_m2);
    s2_max = std::max(s2_max, cov.residual_variance_m2);
  }
  const double s2_mean = s2_sum / trials;
  std::printf("unknown sigma: s^2 / sigma^2 mean %.4f, range [%.3f, %.3f]\n", s2_mean / 1e-6,
              s2_min / 1e-6, s2_max / 1e-6);
  EXPECT_NEAR(s2_mean / (sigma_m * sigma_m), 1.0, 0.05);
  EXPECT_NEAR(s2_min / (sigma_m * sigma_m), 1.0, 0.2);
  EXPECT_NEAR(s2_max / (sigma_m * sigma_m), 1.0, 0.2);
  expect_diagonal_within(predicted_sum / trials, sample_covariance(xis), 0.2, "xi");
}

// G = I when c_bar = 0 and T = identity; G = [I, -[t - c_bar]x; 0, Rz(psi)^T] when T has no roll
// or pitch (the translation block from R(omega)(t - c_bar), the rotation block from
// Rz(psi) exp(eta) ~ Rz(psi + eta_z) Ry(eta_y) Rx(eta_x)), including yaw at +-pi.
TEST(RegistrationCovariance, XyzrpyJacobianMatchesAnalyticForm) {
  std::vector<PairTerm> pairs = wavy_pairs();
  const Eigen::Vector3d shift = centroid_of(pairs);
  for (PairTerm& pt : pairs) {
    pt.c -= shift;
    pt.p -= shift;
  }
  const RegistrationCovariance at_origin =
      registration_covariance(pairs, Eigen::Isometry3d::Identity());
  EXPECT_LT(at_origin.centroid.norm(), 1e-12);
  EXPECT_LT((at_origin.xyzrpy - at_origin.xi).norm(), 1e-8 * at_origin.xi.norm());

  for (PairTerm& pt : pairs) {  // c_bar away from the origin
    pt.c += Eigen::Vector3d(3.0, -2.0, 0.5);
    pt.p += Eigen::Vector3d(3.0, -2.0, 0.5);
  }
  for (const double psi : {0.7, -2.0, kPi - 1e-9, -kPi + 1e-9, kPi}) {
    const Eigen::Vector3d t(10.0, 4.0, -1.0);
    const Eigen::Isometry3d T = pose_from_xyzrpy((Vector6d() << t, 0.0, 0.0, psi).finished());
    const RegistrationCovariance cov = registration_covariance(pairs, T);
    const Eigen::Vector3d arm = t - cov.centroid;
    Eigen::Matrix3d skew;
    skew << 0, -arm.z(), arm.y(), arm.z(), 0, -arm.x(), -arm.y(), arm.x(), 0;
    Matrix6d G = Matrix6d::Identity();
    G.topRightCorner<3, 3>() = -skew;
    G.bottomRightCorner<3, 3>() =
        Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose();
    const Matrix6d expected = G * cov.xi * G.transpose();
    EXPECT_LT((cov.xyzrpy - expected).norm(), 1e-6 * expected.norm()) << "psi " << psi;
  }
}

TEST(RegistrationCovariance, FlatPlaneLeavesXYYawFree) {
  const std::vector<PairTerm> pairs = grid_pairs(51, 0.02, flat);
  for (const Vector6d& pose :
       {Vector6d::Zero().eval(), (Vector6d() << 2.0, -1.0, 0.3, 0.1, -0.05, 1.0).finished()}) {
    const RegistrationCovariance cov = registration_covariance(pairs, pose_from_xyzrpy(pose));
    EXPECT_TRUE(cov.degenerate);
    EXPECT_LT(cov.eigen_ratio, 1e-10);
    EXPECT_EQ(cov.weak_directions, "x y yaw");
    EXPECT_GT(cov.xyzrpy(0, 0), 1.0);  // [m^2]
    EXPECT_GT(cov.xyzrpy(1, 1), 1.0);
    EXPECT_GT(cov.xyzrpy(5, 5), 1.0);  // [rad^2]
    // z 1-sigma ~ 1 mm / sqrt(2601) = 2e-5 m about c_bar, 1.5e-4 m with the 2 m lever arm of the
    // second pose times its 7e-5 rad roll and pitch sigma.
    EXPECT_LT(cov.xyzrpy(2, 2), 1e-6);
    EXPECT_LT(cov.xyzrpy(3, 3), 1e-6);
    EXPECT_LT(cov.xyzrpy(4, 4), 1e-6);
    EXPECT_GT(min_eigenvalue(cov.xi), 0.0);
    EXPECT_GT(min_eigenvalue(cov.xyzrpy), 0.0);
  }
}

// A hemispherical rock of radius 0.2 m (10 spacings) on the plane. Its normals are radial about
// the rock's vertical axis, so they fix x and y but yaw about that axis stays exactly free.
TEST(RegistrationCovariance, PlaneWithRockLeavesYawAboutTheRockFree) {
  {  // Rock at the patch centre, which is the origin of the moving frame: yaw alone is free.
    const RegistrationCovariance cov = registration_covariance(
        grid_pairs(51, 0.02, plane_with_rock(0.0, 0.0, 0.2)), Eigen::Isometry3d::Identity());
    std::printf(
        "rock at centre: ratio %.3g, weak '%s', sigma x %.3g m y %.3g m yaw %.3g rad, "
        "eigenvalues %.3g %.3g %.3g %.3g %.3g %.3g\n",
        cov.eigen_ratio, cov.weak_directions.c_str(), std::sqrt(cov.xyzrpy(0, 0)),
        std::sqrt(cov.xyzrpy(1, 1)), std::sqrt(cov.xyzrpy(5, 5)), cov.eigenvalues[0],
        cov.eigenvalues[1], cov.eigenvalues[2], cov.eigenvalues[3], cov.eigenvalues[4],
        cov.eigenvalues[5]);
    EXPECT_TRUE(cov.degenerate);
    EXPECT_LT(cov.eigen_ratio, 1e-10);
    EXPECT_GT(cov.eigenvalues[1], 1e-3 * cov.eigenvalues[5]);  // one weak direction only
    EXPECT_EQ(cov.weak_directions, "yaw");
    EXPECT_LT(std::sqrt(cov.xyzrpy(0, 0)), 0.001);  // [m]
    EXPECT_LT(std::sqrt(cov.xyzrpy(1, 1)), 0.001);
    EXPECT_GT(cov.xyzrpy(5, 5), 1.0);
    EXPECT_GT(min_eigenvalue(cov.xyzrpy), 0.0);
  }
  {  // Rock at (0.25, 0): yaw about the rock swings the moving origin along y.
    const RegistrationCovariance cov = registration_covariance(
        grid_pairs(51, 0.02, plane_with_rock(0.25, 0.0, 0.2)), Eigen::Isometry3d::Identity());
    std::printf("rock at (0.25, 0): ratio %.3g, weak '%s', sigma x %.3g m y %.3g m yaw %.3g rad\n",
                cov.eigen_ratio, cov.weak_directions.c_str(), std::sqrt(cov.xyzrpy(0, 0)),
                std::sqrt(cov.xyzrpy(1, 1)), std::sqrt(cov.xyzrpy(5, 5)));
    EXPECT_TRUE(cov.degenerate);
    EXPECT_EQ(cov.weak_directions, "y yaw");
    EXPECT_LT(std::sqrt(cov.xyzrpy(0, 0)), 0.001);
    EXPECT_GT(cov.xyzrpy(1, 1), 1.0);
    EXPECT_GT(cov.xyzrpy(5, 5), 1.0);
    // The free motion is yaw about the rock's axis: y = -0.25 m * yaw in xyzrpy.
    EXPECT_NEAR(cov.xyzrpy(1, 5) / cov.xyzrpy(5, 5), -0.25, 1e-6);
  }
}

TEST(RegistrationCovariance, WellConditionedSurfaceIsNotDegenerate) {
  const RegistrationCovariance cov =
      registration_covariance(wavy_pairs(), Eigen::Isometry3d::Identity());
  std::printf("wavy: ratio %.3g\n", cov.eigen_ratio);
  EXPECT_FALSE(cov.degenerate);
  EXPECT_GT(cov.eigen_ratio, 1e-2);
  EXPECT_EQ(cov.weak_directions, "");
  EXPECT_GT(min_eigenvalue(cov.xyzrpy), 0.0);

  // The same surface with 0.3 m noise: observable, but over the planar 1-sigma limits.
  const RegistrationCovariance noisy =
      registration_covariance(wavy_pairs(0.09), Eigen::Isometry3d::Identity());
  EXPECT_TRUE(noisy.degenerate);
  EXPECT_EQ(noisy.weak_directions, "");
  EXPECT_NEAR(noisy.eigen_ratio, cov.eigen_ratio, 1e-9);
}

TEST(RegistrationCovariance, BadInputThrowsInputError) {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  std::vector<PairTerm> pairs = wavy_pairs();
  const std::vector<PairTerm> six(pairs.begin(), pairs.begin() + 6);
  testing::expect_input_error([&] { registration_covariance(six, I); });
  std::vector<PairTerm> seven(pairs.begin(), pairs.begin() + 7);
  EXPECT_NO_THROW(registration_covariance(seven, I));
  seven[3].rho = 0.0;  // six pairs left that count
  testing::expect_input_error([&] { registration_covariance(seven, I); });

  const auto with = [&](const std::function<void(PairTerm&)>& edit) {
    std::vector<PairTerm> copy = pairs;
    edit(copy[17]);
    return copy;
  };
  int bad_case = 0;
  for (const auto& bad :
       {with([](PairTerm& p) { p.p.x() = kNaN; }),
        with([](PairTerm& p) { p.c.z() = std::numeric_limits<double>::infinity(); }),
        with([](PairTerm& p) { p.n.y() = kNaN; }), with([](PairTerm& p) { p.n.setZero(); }),
        with([](PairTerm& p) { p.rho = -1.0; }), with([](PairTerm& p) { p.rho = kNaN; }),
        with([](PairTerm& p) { p.sigma2 = 0.0; }), with([](PairTerm& p) { p.sigma2 = -1e-6; }),
        with([](PairTerm& p) { p.sigma2 = kNaN; })}) {  // mixed NaN / finite
    SCOPED_TRACE("bad pair case " + std::to_string(bad_case++));
    testing::expect_input_error([&] { registration_covariance(bad, I); });
  }
  Eigen::Isometry3d T_nan = I;
  T_nan.translation().x() = kNaN;
  testing::expect_input_error([&] { registration_covariance(pairs, T_nan); });
  std::vector<PairTerm> same = pairs;
  for (PairTerm& pt : same) pt.c = pairs[0].c;
  testing::expect_input_error([&] { registration_covariance(same, I); });

  const auto key_named = [&](const char* key, const std::function<void(CovarianceOptions&)>& edit) {
    SCOPED_TRACE(key);
    CovarianceOptions opt;
    edit(opt);
    const InputError e =
        testing::expect_input_error([&] { registration_covariance(pairs, I, opt); });
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  };
  key_named("covariance_scale", [](CovarianceOptions& o) { o.covariance_scale = -1.0; });
  key_named("covariance_scale", [](CovarianceOptions& o) { o.covariance_scale = kNaN; });
  key_named("covariance_scale", [](CovarianceOptions& o) { o.covariance_scale = 0.0; });
  key_named("degeneracy_ratio", [](CovarianceOptions& o) { o.degeneracy_ratio = 0.0; });
  key_named("degeneracy_ratio", [](CovarianceOptions& o) { o.degeneracy_ratio = 1.0; });
  key_named("degeneracy_ratio", [](CovarianceOptions& o) { o.degeneracy_ratio = kNaN; });
  key_named("max_planar_sigma_m", [](CovarianceOptions& o) { o.max_planar_sigma_m = 0.0; });
  key_named("max_planar_sigma_m", [](CovarianceOptions& o) { o.max_planar_sigma_m = kNaN; });
  key_named("max_planar_sigma_deg", [](CovarianceOptions& o) { o.max_planar_sigma_deg = -1.0; });
  key_named("weak_direction_variance",
            [](CovarianceOptions& o) { o.weak_direction_variance = 0.0; });
  EXPECT_NO_THROW(CovarianceOptions{}.check());
}

}  // namespace
}  // namespace roverkit::registration
