// Walker, Shao & Volz (1991) against weighted Horn/Kabsch (methods.md 2.2, Test): 50 points
// away from the origin, weights in [0.1, 3], random rotations and ones near 180 degrees, with
// and without noise; E_min against the residual sum; degenerate inputs.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "roverkit/registration/dual_quaternion.hpp"

namespace roverkit::registration {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Problem {
  Eigen::Matrix3Xd x, y;
  Eigen::VectorXd w;
  Eigen::Isometry3d T_true = Eigen::Isometry3d::Identity();
};

Problem make_problem(std::mt19937& rng, const Eigen::Matrix3d& R, double noise) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), uw(0.1, 3.0);
  std::normal_distribution<double> g(0.0, 1.0);
  Problem p;
  const int n = 50;
  p.x.resize(3, n);
  p.y.resize(3, n);
  p.w.resize(n);
  p.T_true.linear() = R;
  p.T_true.translation() = Eigen::Vector3d(0.7, -1.3, 2.1);
  const Eigen::Vector3d centre(3.0, -2.0, 5.0);  // away from the origin
  for (int i = 0; i < n; ++i) {
    p.x.col(i) = centre + Eigen::Vector3d(u(rng), u(rng), u(rng));
    p.y.col(i) = p.T_true * p.x.col(i) + noise * Eigen::Vector3d(g(rng), g(rng), g(rng));
    p.w(i) = uw(rng);
  }
  return p;
}

std::vector<Eigen::Matrix3d> test_rotations(std::mt19937& rng) {
  std::vector<Eigen::Matrix3d> out;
  out.push_back(Eigen::Matrix3d::Identity());
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> ua(0.0, kPi);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    out.push_back(Eigen::AngleAxisd(ua(rng), axis).toRotationMatrix());
  }
  // Near and at 180 degrees, about random and coordinate axes.
  for (const double angle : {kPi, kPi - 1e-6, kPi - 1e-3, kPi - 0.05}) {
    out.push_back(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix());
    const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    out.push_back(Eigen::AngleAxisd(angle, axis).toRotationMatrix());
  }
  return out;
}

double weighted_residual(const Problem& p, const Eigen::Isometry3d& T) {
  double e = 0.0;
  for (Eigen::Index i = 0; i < p.x.cols(); ++i) e += p.w(i) * (T * p.x.col(i) - p.y.col(i)).squaredNorm();
  return e;
}

void check_against_horn(double noise) {
  std::mt19937 rng(noise > 0 ? 7u : 3u);
  const std::vector<Eigen::Matrix3d> rotations = test_rotations(rng);
  double worst = 0.0;
  for (std::size_t k = 0; k < rotations.size(); ++k) {
    const Problem p = make_problem(rng, rotations[k], noise);
    const RigidSolution walker = walker_dual_quaternion(p.x, p.y, p.w);
    const RigidSolution horn = horn_kabsch(p.x, p.y, p.w);
    ASSERT_TRUE(walker.ok) << "case " << k;
    ASSERT_TRUE(horn.ok) << "case " << k;
    const double diff = (walker.T.matrix() - horn.T.matrix()).cwiseAbs().maxCoeff();
    worst = std::max(worst, diff);
    EXPECT_LT(diff, 1e-12) << "case " << k << ", noise " << noise;
    if (noise == 0.0) {
      EXPECT_LT((walker.T.matrix() - p.T_true.matrix()).cwiseAbs().maxCoeff(), 1e-12) << "case " << k;
    }
    // E_min equals the weighted residual sum at the solution.
    EXPECT_NEAR(walker.residual, weighted_residual(p, walker.T), 1e-9) << "case " << k;
    EXPECT_NEAR(horn.residual, weighted_residual(p, horn.T), 1e-12) << "case " << k;
    EXPECT_GT(walker.eigen_gap, 0.0);
  }
  std::printf("[ walker ] noise %.3g: max |T_walker - T_horn| = %.3g over %zu rotations\n", noise,
              worst, rotations.size());
}

TEST(DualQuaternion, EqualsWeightedHornKabschWithoutNoise) { check_against_horn(0.0); }

TEST(DualQuaternion, EqualsWeightedHornKabschWithNoise) { check_against_horn(0.01); }

TEST(DualQuaternion, ResidualIsMinimal) {
  // Perturbing the solution can only raise the weighted residual.
  std::mt19937 rng(11);
  const Problem p = make_problem(rng, Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()).toRotationMatrix(), 0.05);
  const RigidSolution s = walker_dual_quaternion(p.x, p.y, p.w);
  ASSERT_TRUE(s.ok);
  for (int k = 0; k < 6; ++k) {
    Eigen::Isometry3d T = s.T;
    if (k < 3) {
      T.translation()(k) += 1e-4;
    } else {
      T.linear() = Eigen::AngleAxisd(1e-4, Eigen::Vector3d::Unit(k - 3)).toRotationMatrix() * T.linear();
    }
    EXPECT_GT(weighted_residual(p, T), s.residual);
  }
}

TEST(DualQuaternion, UnitWeightsWhenNoneGiven) {
  std::mt19937 rng(5);
  Problem p = make_problem(rng, Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix(), 0.01);
  const RigidSolution a = walker_dual_quaternion(p.x, p.y);
  const RigidSolution b = walker_dual_quaternion(p.x, p.y, Eigen::VectorXd::Ones(p.x.cols()));
  ASSERT_TRUE(a.ok);
  EXPECT_LT((a.T.matrix() - b.T.matrix()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(DualQuaternion, FailsForTooFewPairsAndCollinearPoints) {
  Eigen::Matrix3Xd x(3, 2), y(3, 2);
  x << 0, 1, 0, 0, 0, 0;
  y = x;
  EXPECT_FALSE(walker_dual_quaternion(x, y).ok);
  EXPECT_FALSE(horn_kabsch(x, y).ok);

  // 20 collinear points: rotation about the line is free, lambda_max = lambda_2.
  Eigen::Matrix3Xd xl(3, 20), yl(3, 20);
  for (int i = 0; i < 20; ++i) xl.col(i) = Eigen::Vector3d(1.0, 2.0, 3.0) + i * Eigen::Vector3d(0.3, -0.1, 0.2);
  const Eigen::Isometry3d T(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  for (int i = 0; i < 20; ++i) yl.col(i) = T * xl.col(i);
  const RigidSolution s = walker_dual_quaternion(xl, yl);
  EXPECT_FALSE(s.ok) << "gap " << s.eigen_gap;
  EXPECT_FALSE(horn_kabsch(xl, yl).ok);
}

}  // namespace
}  // namespace roverkit::registration
