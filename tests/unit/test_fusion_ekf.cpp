// The EKF of methods.md §3 (issue 6): noise-free straight line and circle equal the truth (1e-9)
// in every mode, dead reckoning equals fusion::dead_reckoning, covariance growth against a
// Monte-Carlo of the propagation, the clone update's and the augmented propagation's Jacobians
// against numeric differentiation, angle wrapping across +-pi, gating, missing / failed /
// degenerate / inverted rows, slip and track estimation, and each bad input.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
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
#include "roverkit/fusion/ekf.hpp"
#include "roverkit/sim/odometry_scenario.hpp"

namespace roverkit::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;
const WheelGeometry kGeom{0.1, 0.5, 1.45};

/// Odometry rows from wheel increments (dl, dr) per step, and the exact truth along them.
struct Drive {
  std::vector<io::OdometryRow> odometry;
  std::vector<PlanarState> truth;
};
Drive drive(const std::vector<std::pair<double, double>>& increments, const WheelGeometry& g = kGeom) {
  Drive r;
  r.odometry.push_back({0, 0.0, 0.0, 0.0});
  r.truth.push_back({});
  for (const auto& [dl, dr] : increments) {
    const io::OdometryRow& b = r.odometry.back();
    r.odometry.push_back({b.step + 1, b.time_s + 1.0, b.left_rad + dl, b.right_rad + dr});
    r.truth.push_back(propagate_arc(r.truth.back(), dl, dr, g));
  }
  return r;
}

/// The exact planar registration from step j to step k of a run, with covariance.
io::RegistrationRow exact_row(const Drive& run, long long j, long long k, int line = 0) {
  const PlanarState& a = run.truth[static_cast<std::size_t>(j)];
  const PlanarState& b = run.truth[static_cast<std::size_t>(k)];
  const Pose2 d = compose(inverse(Pose2{a.x_m, a.y_m, a.phi_rad}), Pose2{b.x_m, b.y_m, b.phi_rad});
  io::RegistrationRow r;
  r.from = j;
  r.to = k;
  r.delta << d.x, d.y, 0.0, 0.0, 0.0, d.phi;
  r.converged = true;
  r.line = line;
  Vector6d var;
  var << 1e-4, 1e-4, 1e-4, 1.2e-5, 1.2e-5, 1.2e-5;
  r.covariance = Matrix6d(var.asDiagonal());
  return r;
}

std::vector<io::RegistrationRow> rows_every(const Drive& run, int every) {
  std::vector<io::RegistrationRow> rows;
  const long long n = static_cast<long long>(run.truth.size()) - 1;
  int line = 2;
  for (long long j = 0; j + every <= n; j += every) rows.push_back(exact_row(run, j, j + every, line++));
  return rows;
}

void expect_equals_truth(const EkfResult& res, const Drive& run, double tol) {
  ASSERT_EQ(res.steps.size(), run.truth.size());
  for (std::size_t i = 0; i < run.truth.size(); ++i) {
    EXPECT_NEAR(res.steps[i].state.x_m, run.truth[i].x_m, tol) << "step " << i;
    EXPECT_NEAR(res.steps[i].state.y_m, run.truth[i].y_m, tol) << "step " << i;
    EXPECT_NEAR(wrap_to_pi(res.steps[i].state.phi_rad - run.truth[i].phi_rad), 0.0, tol) << "step " << i;
  }
}

const MeasurementMode kModes[] = {MeasurementMode::kNaive, MeasurementMode::kRpe, MeasurementMode::kClone};

TEST(Ekf, NoiseFreeStraightLineEqualsTruthInEveryMode) {
  const Drive run = drive(std::vector<std::pair<double, double>>(200, {0.5, 0.5}));  // alpha 100 rad
  for (const MeasurementMode mode : kModes) {
    for (const bool aug : {false, true}) {
      EkfOptions o;
      o.meas_mode = mode;
      o.estimate_slip_track = aug;
      const EkfResult res = run_ekf(run.odometry, rows_every(run, 10), kGeom, o);
      expect_equals_truth(res, run, 1e-9);
      EXPECT_NEAR(res.steps.back().state.x_m, 10.0, 1e-9) << to_string(mode);
      EXPECT_EQ(res.used, 20u);
      EXPECT_EQ(res.gated, 0u);
      EXPECT_EQ(res.missing, 0u);
    }
  }
}

TEST(Ekf, NoiseFreeCircleEqualsTruthAndCloses) {
  const double u = 0.2;  // dtheta_d / dalpha: radius B_eff / u
  const double alpha = 2.0 * kPi * kGeom.effective_track_m() / (kGeom.wheel_radius_m * u);
  const int n = 500;
  const double a = alpha / n, dd = u * a;
  const Drive run = drive(std::vector<std::pair<double, double>>(n, {a - 0.5 * dd, a + 0.5 * dd}));
  for (const MeasurementMode mode : kModes) {
    EkfOptions o;
    o.meas_mode = mode;
    const EkfResult res = run_ekf(run.odometry, rows_every(run, 7), kGeom, o);
    expect_equals_truth(res, run, 1e-9);
    EXPECT_NEAR(res.steps.back().state.x_m, 0.0, 1e-9);
    EXPECT_NEAR(res.steps.back().state.y_m, 0.0, 1e-9);
    EXPECT_NEAR(res.steps.back().state.phi_rad, 0.0, 1e-9);
  }
}

TEST(Ekf, WithoutRegistrationsItIsDeadReckoning) {
  Drive run = drive({{0.5, 0.5}, {0.3, 0.6}, {-2.0, 2.0}, {-0.4, -0.4}, {1.0, 0.2}});
  const Trajectory dr = dead_reckoning(run.odometry, kGeom);
  const EkfResult res = run_ekf(run.odometry, {}, kGeom, EkfOptions{});
  ASSERT_EQ(res.steps.size(), dr.size());
  for (std::size_t i = 0; i < dr.size(); ++i) {
    const Pose2 p = planar_from_pose(dr.poses[i]);
    EXPECT_NEAR(res.steps[i].state.x_m, p.x, 1e-12);
    EXPECT_NEAR(res.steps[i].state.y_m, p.y, 1e-12);
    EXPECT_NEAR(res.steps[i].state.phi_rad, p.phi, 1e-12);
    EXPECT_DOUBLE_EQ(res.steps[i].alpha_rad, 0.5 * (run.odometry[i].left_rad + run.odometry[i].right_rad));
  }
}

TEST(Ekf, PointTurnsAndReversingNeverShrinkTheCovariance) {
  const Drive run = drive({{-3.0, 3.0}, {0.0, 0.0}, {-1.0, -1.0}, {-1.0, -1.0}});
  const EkfResult res = run_ekf(run.odometry, {}, kGeom, EkfOptions{});
  for (std::size_t i = 1; i < res.steps.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(res.steps[i].covariance(k, k), res.steps[i - 1].covariance(k, k)) << i << " " << k;
    }
    EXPECT_TRUE(res.steps[i].covariance.allFinite());
  }
  EXPECT_GT(res.steps[1].covariance(2, 2), 1e-3);  // the turning term
  EXPECT_EQ(res.steps[2].covariance, res.steps[1].covariance);  // standing still adds nothing
}

/// Box-Muller on mt19937_64 (deterministic across standard libraries).
struct Gauss {
  std::mt19937_64 rng{12345};
  double operator()() {
    const double u1 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
    const double u2 = static_cast<double>(rng() >> 11) / 9007199254740992.0;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
};

TEST(Ekf, CovarianceGrowthMatchesAMonteCarloOfThePropagation) {
  // An arc, a point turn and a straight stretch. The Monte-Carlo integrates the continuous
  // model of §3.3 in micro-steps of 1/10 of a filter sub-step: white position noise
  // Rot diag(q_long, q_lat) Rot^T per rad of alpha and heading noise q_phi per rad of alpha plus
  // q_turn per rad of wheel difference.
  EkfOptions o;
  o.q_long = 4e-4;
  o.q_lat = 1e-4;
  o.q_phi = 2e-4;
  o.q_turn = 1e-3;
  o.slip_bias_sigma = 0.0;  // Q1 alone (SlipBiasVarianceGrowsAsTheIntervalSquared tests the bias)
  std::vector<std::pair<double, double>> inc;
  for (int i = 0; i < 60; ++i) inc.push_back({0.45, 0.55});   // arc, alpha 30
  for (int i = 0; i < 10; ++i) inc.push_back({-0.4, 0.4});    // point turn, 0.64 rad
  for (int i = 0; i < 80; ++i) inc.push_back({0.5, 0.5});     // straight, alpha 40
  const Drive run = drive(inc);
  const EkfResult res = run_ekf(run.odometry, {}, kGeom, o);
  const Eigen::Matrix3d P = res.steps.back().covariance;

  const int runs = 4000, micro = 10;
  Gauss gauss;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Vector3d> finals;
  for (int r = 0; r < runs; ++r) {
    PlanarState s;
    for (const auto& [dl, dr] : inc) {
      for (int m = 0; m < micro; ++m) {
        const double l = dl / micro, rr = dr / micro;
        s = propagate_arc(s, l, rr, kGeom);
        const double a = std::abs(0.5 * (l + rr)), d = std::abs(rr - l);
        const double along = std::sqrt(o.q_long * a) * gauss(), across = std::sqrt(o.q_lat * a) * gauss();
        s.x_m += std::cos(s.phi_rad) * along - std::sin(s.phi_rad) * across;
        s.y_m += std::sin(s.phi_rad) * along + std::cos(s.phi_rad) * across;
        s.phi_rad = wrap_to_pi(s.phi_rad + std::sqrt(o.q_phi * a + o.q_turn * d) * gauss());
      }
    }
    finals.emplace_back(s.x_m, s.y_m, s.phi_rad);
    mean += finals.back();
  }
  mean /= runs;
  for (const auto& f : finals) second += (f - mean) * (f - mean).transpose();
  const Eigen::Matrix3d C = second / (runs - 1);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(P(k, k) / C(k, k), 1.0, 0.10) << "diagonal " << k << ": P " << P(k, k) << " MC " << C(k, k);
  }
  // Correlations agree too (absolute, they are O(1)).
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      EXPECT_NEAR(P(i, j) / std::sqrt(P(i, i) * P(j, j)), C(i, j) / std::sqrt(C(i, i) * C(j, j)), 0.05)
          << i << "," << j;
    }
  }
  // The mean is near the noise-free propagation; not to the MC's standard error, since heading
  // noise shrinks it (E cos(phi + e) = cos(phi) exp(-var/2)), which the EKF does not model.
  EXPECT_LT(std::hypot(mean(0) - res.steps.back().state.x_m, mean(1) - res.steps.back().state.y_m),
            0.1 * std::sqrt(P(0, 0) + P(1, 1)));
}

TEST(Ekf, LateralGrowthFromHeadingNoiseIsRSqrtQPhiAlphaCubedOverThree) {
  // methods.md §3.7: heading noise only, straight along x: sqrt(P_YY) = R sqrt(q_phi alpha^3 / 3).
  EkfOptions o;
  o.q_long = o.q_lat = o.q_turn = 0.0;
  o.q_phi = 1e-4;
  o.initial_variance = 0.0;
  const Drive run = drive(std::vector<std::pair<double, double>>(200, {0.5, 0.5}));
  const EkfResult res = run_ekf(run.odometry, {}, kGeom, o);
  const double alpha = 100.0;
  const double expected = kGeom.wheel_radius_m * std::sqrt(o.q_phi * alpha * alpha * alpha / 3.0);
  EXPECT_NEAR(std::sqrt(res.steps.back().covariance(1, 1)) / expected, 1.0, 0.02);
}

Eigen::Matrix3d numeric_jacobian(const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& f,
                                 const Eigen::Vector3d& x) {
  Eigen::Matrix3d J;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d a = x, b = x;
    a(k) += h;
    b(k) -= h;
    Eigen::Vector3d d = f(a) - f(b);
    d(2) = wrap_to_pi(d(2));
    J.col(k) = d / (2.0 * h);
  }
  return J;
}

TEST(Ekf, CloneMeasurementJacobiansMatchNumericDifferentiation) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-20.0, 20.0), ang(-kPi, kPi);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> cases = {
      {{1.0, 2.0, kPi - 1e-3}, {0.5, 1.0, -kPi + 1e-3}},  // across +-pi
      {{0.0, 0.0, kPi / 2}, {0.0, 0.0, 0.0}},             // 90 deg: frames
  };
  for (int i = 0; i < 20; ++i) {
    cases.push_back({{pos(rng), pos(rng), ang(rng)}, {pos(rng), pos(rng), ang(rng)}});
  }
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& [x, xc] = cases[i];
    Eigen::Matrix3d Hx, Hc;
    relative_pose(x, xc, &Hx, &Hc);
    const Eigen::Matrix3d Nx = numeric_jacobian([&](const Eigen::Vector3d& v) { return relative_pose(v, xc); }, x);
    const Eigen::Matrix3d Nc = numeric_jacobian([&](const Eigen::Vector3d& v) { return relative_pose(x, v); }, xc);
    EXPECT_LT((Hx - Nx).cwiseAbs().maxCoeff(), 1e-6) << "case " << i;
    EXPECT_LT((Hc - Nc).cwiseAbs().maxCoeff(), 1e-6) << "case " << i;
    Eigen::Matrix3d J;
    const Eigen::Vector3d d = relative_pose(x, xc);
    compose_planar(xc, d, &J);
    const Eigen::Matrix3d Nj = numeric_jacobian([&](const Eigen::Vector3d& v) { return compose_planar(v, d); }, xc);
    EXPECT_LT((J - Nj).cwiseAbs().maxCoeff(), 1e-6) << "case " << i;
    // compose and relative are inverse operations.
    const Eigen::Vector3d back = compose_planar(xc, d);
    EXPECT_NEAR((back.head<2>() - x.head<2>()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(wrap_to_pi(back(2) - x(2)), 0.0, 1e-12);
  }
}

TEST(Ekf, AugmentedPropagationJacobianMatchesNumericDifferentiation) {
  const std::vector<std::pair<double, double>> incs = {
      {0.5, 0.5}, {0.3, 0.7}, {-1.5, 1.5}, {-0.6, -0.4}, {2.0, 0.4}, {1e-9, -1e-9}};
  Eigen::Matrix<double, 5, 1> x;
  x << 1.0, -2.0, 3.1, 0.85, 0.7;
  for (const auto& [dl, dr] : incs) {
    Eigen::Matrix<double, 5, 5> Phi;
    const auto y = propagate_augmented(x, dl, dr, kGeom, 0.5, &Phi);
    // k_s = 1, k_b = 1 / chi is the plain exact arc.
    Eigen::Matrix<double, 5, 1> nominal;
    nominal << x(0), x(1), x(2), 1.0, 1.0 / kGeom.track_factor;
    const auto yn = propagate_augmented(nominal, dl, dr, kGeom);
    const PlanarState p = propagate_arc({x(0), x(1), x(2)}, dl, dr, kGeom);
    EXPECT_NEAR(yn(0), p.x_m, 1e-12);
    EXPECT_NEAR(yn(1), p.y_m, 1e-12);
    EXPECT_NEAR(wrap_to_pi(yn(2) - p.phi_rad), 0.0, 1e-12);
    for (int k = 0; k < 5; ++k) {
      const double h = 1e-6;
      auto a = x, b = x;
      a(k) += h;
      b(k) -= h;
      Eigen::Matrix<double, 5, 1> d = propagate_augmented(a, dl, dr, kGeom) - propagate_augmented(b, dl, dr, kGeom);
      d(2) = wrap_to_pi(d(2));
      const Eigen::Matrix<double, 5, 1> col = d / (2.0 * h);
      EXPECT_LT((Phi.col(k) - col).cwiseAbs().maxCoeff(), 1e-6) << "increment " << dl << "," << dr << " column " << k;
    }
    EXPECT_NEAR(y(3), x(3), 0.0);
  }
}

TEST(Ekf, HeadingWrapsAcrossPiInStateInnovationAndUpdate) {
  // Odometry turns pi - 0.01 (a point turn); registration says pi + 0.01. The fused heading is
  // near -pi + 0.01, never gated (an unwrapped innovation would be ~ -2 pi).
  const double turn = kPi - 0.01;
  const double diff = turn * kGeom.effective_track_m() / kGeom.wheel_radius_m;
  const Drive run = drive({{-0.5 * diff, 0.5 * diff}});
  io::RegistrationRow r = exact_row(run, 0, 1);
  r.delta(5) = wrap_to_pi(kPi + 0.01);
  for (const MeasurementMode mode : kModes) {
    EkfOptions o;
    o.meas_mode = mode;
    const EkfResult res = run_ekf(run.odometry, {r}, kGeom, o);
    EXPECT_EQ(res.gated, 0u) << to_string(mode);
    const double phi = res.steps.back().state.phi_rad;
    EXPECT_NEAR(phi, -kPi + 0.01, 2e-3) << to_string(mode);
    EXPECT_GT(phi, -kPi);
    EXPECT_LE(phi, kPi);
  }
}

TEST(Ekf, GatingRejectsAGrossOutlier) {
  const Drive run = drive(std::vector<std::pair<double, double>>(100, {0.5, 0.5}));
  std::vector<io::RegistrationRow> rows = rows_every(run, 10);
  rows[4].delta(0) += 2.0;  // 2 m off
  for (const MeasurementMode mode : kModes) {
    EkfOptions o;
    o.meas_mode = mode;
    const EkfResult res = run_ekf(run.odometry, rows, kGeom, o);
    EXPECT_EQ(res.gated, 1u) << to_string(mode);
    EXPECT_EQ(res.used, rows.size() - 1);
    ASSERT_EQ(res.events.size(), 1u);
    EXPECT_EQ(res.events[0].kind, EkfEvent::Kind::kGated);
    EXPECT_EQ(res.events[0].line, rows[4].line);
    EXPECT_EQ(res.events[0].step, 50);
    EXPECT_GT(res.events[0].chi2, o.gate_chi2);
    expect_equals_truth(res, run, 1e-9);
  }
  EkfOptions wide;
  wide.gate_chi2 = 1e12;
  EXPECT_EQ(run_ekf(run.odometry, rows, kGeom, wide).gated, 0u);
}

TEST(Ekf, MissingFailedAndDegenerateRowsJustPropagate) {
  const Drive run = drive(std::vector<std::pair<double, double>>(50, {0.5, 0.52}));
  std::vector<io::RegistrationRow> rows = {exact_row(run, 0, 10, 2), exact_row(run, 10, 20, 3),
                                           exact_row(run, 30, 40, 4), exact_row(run, 40, 45, 5),
                                           exact_row(run, 45, 50, 6)};
  rows[3].converged = false;
  rows[4].degenerate = true;     // flat terrain: x, y and yaw all weak
  (*rows[4].covariance)(0, 0) = (*rows[4].covariance)(1, 1) = 1.0;
  (*rows[4].covariance)(5, 5) = 0.1;
  rows[4].delta(0) += 5.0;  // would be gated if it were used
  const EkfResult res = run_ekf(run.odometry, rows, kGeom, EkfOptions{});
  EXPECT_EQ(res.used, 3u);
  EXPECT_EQ(res.missing, 1u);  // step 30: an image that no row ends at
  EXPECT_EQ(res.not_converged, 1u);
  EXPECT_EQ(res.degenerate, 1u);
  EXPECT_EQ(res.partial, 0u);
  EXPECT_EQ(res.gated, 0u);
  ASSERT_EQ(res.events.size(), 3u);
  EXPECT_EQ(res.events[0].kind, EkfEvent::Kind::kMissing);
  EXPECT_EQ(res.events[0].step, 30);
  expect_equals_truth(res, run, 1e-9);
  // The propagation between 20 and 30 grows the covariance; the update at 40 shrinks it.
  EXPECT_GT(res.steps[30].covariance(2, 2), res.steps[20].covariance(2, 2));
  EXPECT_LT(res.steps[40].covariance.trace(), res.steps[39].covariance.trace());
}

TEST(Ekf, RowsEndingAtOneStepEnterByCovarianceIntersection) {
  // Rows 0 -> 10, 10 -> 20 and 0 -> 20 (register --pairs-back 2): two rows end at step 20. By
  // default each enters with twice its covariance (covariance intersection): the heading variance
  // stays above the one the filter claims when it takes them as independent, and above half the
  // one the consecutive rows alone leave. Every mean stays on the exact truth.
  const Drive run = drive(std::vector<std::pair<double, double>>(20, {0.5, 0.53}));
  const std::vector<io::RegistrationRow> chain = {exact_row(run, 0, 10, 2),
                                                  exact_row(run, 10, 20, 3)};
  std::vector<io::RegistrationRow> both = chain;
  both.push_back(exact_row(run, 0, 20, 4));
  EkfOptions independent;
  independent.intersect_shared_rows = false;
  const EkfResult alone = run_ekf(run.odometry, chain, kGeom, EkfOptions{});
  const EkfResult shared = run_ekf(run.odometry, both, kGeom, EkfOptions{});
  const EkfResult naive = run_ekf(run.odometry, both, kGeom, independent);
  for (const EkfResult* r : {&alone, &shared, &naive}) expect_equals_truth(*r, run, 1e-9);
  EXPECT_EQ(shared.used, 3u);
  const double var_alone = alone.steps[20].covariance(2, 2),
               var_shared = shared.steps[20].covariance(2, 2),
               var_naive = naive.steps[20].covariance(2, 2);
  EXPECT_LT(var_naive, var_shared);
  EXPECT_GT(var_shared, 0.5 * var_alone);  // two halved rows, not two full ones
  // The step before the shared one is untouched by the intersection.
  EXPECT_DOUBLE_EQ(shared.steps[10].covariance(2, 2), alone.steps[10].covariance(2, 2));
  // A row that did not converge shares nothing: the other enters whole.
  both[2].converged = false;
  EXPECT_DOUBLE_EQ(run_ekf(run.odometry, both, kGeom, EkfOptions{}).steps[20].covariance(2, 2),
                   var_alone);
}

TEST(Ekf, ADegenerateRowIsUsedOnlyInItsObservableDirections) {
  // A corridor along x: registration fixes y and yaw but not x. The row's x is 3 m off (and
  // would be gated); its y is 0.2 m off, which the filter takes.
  const Drive run = drive(std::vector<std::pair<double, double>>(20, {0.5, 0.5}));
  io::RegistrationRow r = exact_row(run, 0, 20);
  r.degenerate = true;
  (*r.covariance)(0, 0) = 4.0;  // sigma_x 2 m
  r.delta(0) += 3.0;
  r.delta(1) += 0.2;
  EkfOptions o;
  o.q_lat = 0.1;  // odometry knows little about y here, so the update moves it
  const EkfResult res = run_ekf(run.odometry, {r}, kGeom, o);
  EXPECT_EQ(res.used, 1u);
  EXPECT_EQ(res.partial, 1u);
  EXPECT_EQ(res.gated, 0u);
  EXPECT_NEAR(res.steps.back().state.x_m, 1.0, 1e-6);   // odometry's x, untouched
  EXPECT_NEAR(res.steps.back().state.y_m, 0.2, 0.01);   // registration's y
  // Without a covariance there is nothing to say which directions are weak: skipped.
  r.covariance.reset();
  const EkfResult skipped = run_ekf(run.odometry, {r}, kGeom, o);
  EXPECT_EQ(skipped.degenerate, 1u);
  EXPECT_EQ(skipped.used, 0u);
  // And when asked not to, degenerate rows are skipped.
  r = exact_row(run, 0, 20);
  r.degenerate = true;
  o.use_degenerate_observable = false;
  EXPECT_EQ(run_ekf(run.odometry, {r}, kGeom, o).degenerate, 1u);
}

// On tilted ground (roll and pitch changing along the way) the planar part of a row measures yaw
// about the tilted rover axis; level_registration takes it in the level frame of the earlier step.
// Point turns of 9 deg (world yaw, ZYX) with tilts of up to 6 deg, exact 6-DOF rows at tiny
// covariance: leveled, the EKF ends at the true world yaw; with the planar parts it does not.
TEST(Ekf, LevelledRowsMeasureWorldYawOnTiltedGround) {
  const int n = 20;
  const double turn = kPi / 20.0;  // 9 deg a step
  const double diff = turn * kGeom.effective_track_m() / kGeom.wheel_radius_m;
  std::vector<std::pair<double, double>> inc(n, {-0.5 * diff, 0.5 * diff});
  const Drive run = drive(inc);
  std::vector<Eigen::Isometry3d> T(n + 1, Eigen::Isometry3d::Identity());
  for (int k = 1; k <= n; ++k) {
    const double roll = deg_to_rad(6.0) * std::sin(0.7 * k),
                 pitch = deg_to_rad(5.0) * std::sin(0.45 * k + 1.0);
    T[k].linear() = (Eigen::AngleAxisd(turn * k, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  }
  std::vector<io::RegistrationRow> rows;
  for (int k = 1; k <= n; ++k) {
    io::RegistrationRow r;
    r.from = k - 1;
    r.to = k;
    r.delta = xyzrpy_from_pose(T[k - 1].inverse() * T[k]);
    r.converged = true;
    r.line = k + 1;
    r.covariance = Matrix6d(Vector6d::Constant(1e-12).asDiagonal());
    rows.push_back(r);
  }
  EkfOptions o;
  const EkfResult levelled = run_ekf(run.odometry, rows, kGeom, o);
  o.level_registration = false;
  const EkfResult planar = run_ekf(run.odometry, rows, kGeom, o);
  const double truth = wrap_to_pi(turn * n);
  std::printf("[ tilted turns ] final yaw error: levelled %.2e deg, planar parts %.3f deg\n",
              rad_to_deg(wrap_to_pi(levelled.steps.back().state.phi_rad - truth)),
              rad_to_deg(wrap_to_pi(planar.steps.back().state.phi_rad - truth)));
  EXPECT_NEAR(wrap_to_pi(levelled.steps.back().state.phi_rad - truth), 0.0, 1e-6);
  EXPECT_GT(std::abs(wrap_to_pi(planar.steps.back().state.phi_rad - truth)), deg_to_rad(0.1));
  EXPECT_EQ(levelled.used, static_cast<std::size_t>(n));
}

TEST(Ekf, AnInvertedRowCountsLikeTheForwardOne) {
  const Drive run = drive(std::vector<std::pair<double, double>>(30, {0.5, 0.6}));
  // A noisy forward row and the same measurement written backwards.
  io::RegistrationRow fwd = exact_row(run, 0, 30);
  fwd.delta(0) += 0.02;
  fwd.delta(5) += 0.003;
  io::RegistrationRow back = fwd;
  std::swap(back.from, back.to);
  const Pose2 inv = inverse(Pose2{fwd.delta(0), fwd.delta(1), fwd.delta(5)});
  back.delta << inv.x, inv.y, 0.0, 0.0, 0.0, inv.phi;
  // Its covariance transformed with the inverse's Jacobian (numerically, to test the code's).
  const Eigen::Vector3d d(fwd.delta(0), fwd.delta(1), fwd.delta(5));
  const Eigen::Matrix3d J = numeric_jacobian(
      [](const Eigen::Vector3d& v) {
        const Pose2 p = inverse(Pose2{v(0), v(1), v(2)});
        return Eigen::Vector3d(p.x, p.y, p.phi);
      },
      d);
  const Eigen::Matrix3d Rf = planar_delta_covariance(fwd, EkfOptions{});
  const Eigen::Matrix3d Rb = J * Rf * J.transpose();
  Matrix6d cov = Matrix6d::Identity() * 1e-4;
  const int idx[3] = {0, 1, 5};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cov(idx[i], idx[j]) = Rb(i, j);
  back.covariance = cov;
  const EkfResult a = run_ekf(run.odometry, {fwd}, kGeom, EkfOptions{});
  const EkfResult b = run_ekf(run.odometry, {back}, kGeom, EkfOptions{});
  EXPECT_EQ(b.used, 1u);
  EXPECT_NEAR(a.steps.back().state.x_m, b.steps.back().state.x_m, 1e-8);
  EXPECT_NEAR(a.steps.back().state.y_m, b.steps.back().state.y_m, 1e-8);
  EXPECT_NEAR(a.steps.back().state.phi_rad, b.steps.back().state.phi_rad, 1e-8);
  EXPECT_LT((a.steps.back().covariance - b.steps.back().covariance).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Ekf, RowsWithoutCovarianceUseTheOptionsSigmas) {
  io::RegistrationRow r;
  r.delta << 1.0, 0.0, 0.0, 0.0, 0.0, 0.1;
  EkfOptions o;
  o.registration_sigma_xy_m = 0.02;
  o.registration_sigma_yaw_rad = 0.01;
  const Eigen::Matrix3d R = planar_delta_covariance(r, o);
  EXPECT_DOUBLE_EQ(R(0, 0), 4e-4);
  EXPECT_DOUBLE_EQ(R(1, 1), 4e-4);
  EXPECT_DOUBLE_EQ(R(2, 2), 1e-4);
  EXPECT_DOUBLE_EQ(R(0, 2), 0.0);
  Matrix6d c = Matrix6d::Identity();
  c(0, 5) = c(5, 0) = 0.5;
  c(2, 2) = 9.0;  // z is not part of the planar block
  r.covariance = c;
  const Eigen::Matrix3d Rc = planar_delta_covariance(r, o);
  EXPECT_DOUBLE_EQ(Rc(0, 2), 0.5);
  EXPECT_DOUBLE_EQ(Rc(2, 2), 1.0);
}

TEST(Ekf, SlipAndTrackAreEstimatedOnline) {
  // True slip 10 % (k_s 0.9) and true chi 1.45, filter told chi 1.0: the augmented filter learns
  // both from exact registrations of a drive with turns.
  const WheelGeometry truth_geometry{0.09, 0.5, 1.45 * 0.9};  // k_s R, B, k_s / k_b
  std::vector<std::pair<double, double>> inc;
  for (int seg = 0; seg < 10; ++seg) {
    for (int i = 0; i < 40; ++i) inc.push_back({0.5, 0.5});
    for (int i = 0; i < 10; ++i) inc.push_back({seg % 2 ? 0.4 : -0.4, seg % 2 ? -0.4 : 0.4});
  }
  const Drive run = drive(inc, truth_geometry);
  EkfOptions o;
  o.estimate_slip_track = true;
  o.q_long = 1e-4;  // the default's along-track noise stands for unmodelled (piecewise) slip
  const WheelGeometry nominal{0.1, 0.5, 1.0};
  const EkfResult res = run_ekf(run.odometry, rows_every(run, 10), nominal, o);
  EXPECT_EQ(res.gated, 0u);
  EXPECT_NEAR(res.slip_track(0), 0.9, 0.01);
  EXPECT_LT(res.slip_track_covariance(0, 0), 4e-4);  // learnt: sigma 0.2 -> ~0.01
  EXPECT_NEAR(res.slip_track(1), 1.0 / 1.45, 0.01);
  EXPECT_LT(std::hypot(res.steps.back().state.x_m - run.truth.back().x_m,
                       res.steps.back().state.y_m - run.truth.back().y_m), 0.01);
}

/// Increments of a 90 deg point turn (commanded with kGeom) in 0.1 rad steps, sign +1 left.
void point_turn(std::vector<std::pair<double, double>>& inc, double sign) {
  const double diff = sign * (kPi / 2.0) * kGeom.effective_track_m() / kGeom.wheel_radius_m;
  const int n = static_cast<int>(std::ceil(0.5 * std::abs(diff) / 0.1));
  for (int i = 0; i < n; ++i) inc.push_back({-0.5 * diff / n, 0.5 * diff / n});
}

TEST(Ekf, IteratedUpdateEqualsTheEkfWhenTheModelIsLinear) {
  // No heading noise and a known heading: propagation and h are linear in the positions, so the
  // iterated update (methods.md §3.4 relinearised) must stop at the EKF's answer.
  const Drive run = drive(std::vector<std::pair<double, double>>(60, {0.5, 0.5}));
  std::vector<io::RegistrationRow> rows = rows_every(run, 20);
  rows[1].delta(0) += 0.03;  // residuals for the updates to act on
  rows[2].delta(1) -= 0.02;
  EkfOptions ekf;
  ekf.update_iterations = 1;
  ekf.q_phi = ekf.q_turn = 0.0;
  ekf.initial_variance = 1e-16;  // the heading's linearisation error scales with its variance
  EkfOptions iekf = ekf;
  iekf.update_iterations = 10;
  const EkfResult a = run_ekf(run.odometry, rows, kGeom, ekf);
  const EkfResult b = run_ekf(run.odometry, rows, kGeom, iekf);
  ASSERT_EQ(a.used, 3u);
  ASSERT_EQ(b.used, 3u);
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_NEAR(a.steps[i].state.x_m, b.steps[i].state.x_m, 1e-9) << "step " << i;
    EXPECT_NEAR(a.steps[i].state.y_m, b.steps[i].state.y_m, 1e-9) << "step " << i;
    EXPECT_NEAR(a.steps[i].state.phi_rad, b.steps[i].state.phi_rad, 1e-9) << "step " << i;
    EXPECT_LT((a.steps[i].covariance - b.steps[i].covariance).cwiseAbs().maxCoeff(),
              1e-9 * a.steps[i].covariance.cwiseAbs().maxCoeff() + 1e-15)
        << "step " << i;
  }
  EXPECT_GT(std::abs(a.steps.back().state.x_m - run.truth.back().x_m),
            1e-3);  // the residuals acted
}

TEST(Ekf, IteratedUpdateAcceptsACorrectRowAfterTurnsWithAWrongTrackFactor) {
  // Truth chi 1.45, filter told 1.0: two left point turns come out 2 x 45 % too large (81 deg),
  // then 3 m straight. The EKF's linearisation at the predicted state cannot explain the exact
  // row and gates it; relinearising the propagation (k_b, the turns, the drive) accepts it
  // and lands on the truth.
  std::vector<std::pair<double, double>> inc;
  point_turn(inc, 1.0);
  point_turn(inc, 1.0);
  for (int i = 0; i < 60; ++i) inc.push_back({0.5, 0.5});
  const Drive run = drive(inc);
  const long long k = static_cast<long long>(inc.size());
  const std::vector<io::RegistrationRow> rows = {exact_row(run, 0, k)};
  const WheelGeometry nominal{0.1, 0.5, 1.0};
  EkfOptions ekf;
  ekf.update_iterations = 1;
  ekf.estimate_slip_track = true;
  EkfOptions iekf = ekf;
  iekf.update_iterations = 10;
  const EkfResult a = run_ekf(run.odometry, rows, nominal, ekf);
  const EkfResult b = run_ekf(run.odometry, rows, nominal, iekf);
  EXPECT_EQ(a.gated, 1u);
  ASSERT_EQ(b.used, 1u);
  const PlanarState& e = b.steps.back().state;
  EXPECT_LT(std::hypot(e.x_m - run.truth.back().x_m, e.y_m - run.truth.back().y_m), 0.02);
  EXPECT_LT(std::abs(wrap_to_pi(e.phi_rad - run.truth.back().phi_rad)), 0.005);
  EXPECT_NEAR(b.slip_track(1), 1.0 / 1.45, 0.02);  // one row: k_b carries the turn
}

TEST(Ekf, SlipBiasVarianceGrowsAsTheIntervalSquared) {
  // slip_bias_sigma alone (every other noise 0): a straight drive's along-track variance is
  // (sigma d)^2, a point turn's heading variance (sigma pi/2)^2 (a bias, not a random walk).
  EkfOptions o;
  o.q_long = o.q_lat = o.q_phi = o.q_turn = o.initial_variance = 0.0;
  o.slip_bias_sigma = 0.1;
  const Drive run = drive(std::vector<std::pair<double, double>>(100, {0.5, 0.5}));  // 5 m
  const EkfResult res = run_ekf(run.odometry, {}, kGeom, o);
  EXPECT_NEAR(res.steps[50].covariance(0, 0), std::pow(0.1 * 2.5, 2), 1e-9);
  EXPECT_NEAR(res.steps[100].covariance(0, 0), std::pow(0.1 * 5.0, 2), 1e-9);
  EXPECT_NEAR(res.steps[100].covariance(1, 1), 0.0, 1e-9);
  std::vector<std::pair<double, double>> inc;
  point_turn(inc, 1.0);
  const Drive turn = drive(inc);
  const EkfResult t = run_ekf(turn.odometry, {}, kGeom, o);
  EXPECT_NEAR(t.steps.back().covariance(2, 2), std::pow(0.1 * kPi / 2.0, 2), 1e-9);
  // With slip/track estimation k_s, k_b model the slip instead: no such term.
  o.estimate_slip_track = true;
  o.sigma_slip0 = o.sigma_track0 = o.q_slip = o.q_track = 0.0;
  EXPECT_NEAR(run_ekf(run.odometry, {}, kGeom, o).steps[100].covariance(0, 0), 0.0, 1e-9);
}

TEST(Ekf, IteratedUpdateEstimatesTheIntervalsSlip) {
  // True slip 20 % on both wheels (turns 72 deg for 90 commanded), filter without slip/track:
  // three right point turns and 3 m straight. With the interval's slip a variable of the
  // iterated update, the exact row is accepted and the state lands on the truth.
  const WheelGeometry slipping{0.08, 0.5, 1.45};  // (1 - s) R: both wheels' ground rotation
  std::vector<std::pair<double, double>> inc;
  for (int i = 0; i < 3; ++i) point_turn(inc, -1.0);
  for (int i = 0; i < 60; ++i) inc.push_back({0.5, 0.5});
  const Drive run = drive(inc, slipping);
  const std::vector<io::RegistrationRow> rows = {
      exact_row(run, 0, static_cast<long long>(inc.size()))};
  EkfOptions ekf;
  ekf.update_iterations = 1;
  ekf.slip_bias_sigma = 0.14;
  EkfOptions iekf = ekf;
  iekf.update_iterations = 10;
  const EkfResult a = run_ekf(run.odometry, rows, kGeom, ekf);
  const EkfResult b = run_ekf(run.odometry, rows, kGeom, iekf);
  ASSERT_EQ(b.used, 1u);
  const PlanarState& e = b.steps.back().state;
  const PlanarState& ea = a.steps.back().state;
  const double err_b = std::hypot(e.x_m - run.truth.back().x_m, e.y_m - run.truth.back().y_m);
  const double err_a = std::hypot(ea.x_m - run.truth.back().x_m, ea.y_m - run.truth.back().y_m);
  EXPECT_LT(err_b, 0.02);
  EXPECT_LT(std::abs(wrap_to_pi(e.phi_rad - run.truth.back().phi_rad)), 0.005);
  EXPECT_GT(err_a, 5.0 * err_b);  // the EKF, gated or not, does worse
}

TEST(Ekf, UpdateIterationsMustBePositive) {
  EkfOptions o;
  o.update_iterations = 0;
  const InputError e = testing::expect_input_error([&] { o.check(); });
  EXPECT_EQ(std::string(e.what()).rfind("update_iterations", 0), 0u) << e.what();
}

// ---- bad input ----

TEST(EkfBadInput, OdometryStepsOutOfOrderOrRepeated) {
  Drive run = drive({{0.5, 0.5}, {0.5, 0.5}, {0.5, 0.5}});
  auto repeated = run.odometry;
  repeated[2].step = 1;
  InputError e = testing::expect_input_error([&] { run_ekf(repeated, {}, kGeom, {}, "odo.csv"); });
  EXPECT_NE(std::string(e.what()).find("row 3 (step 1)"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("out of order or repeated"), std::string::npos);
  EXPECT_EQ(e.file(), "odo.csv");
  auto backwards = run.odometry;
  backwards[3].step = 0;
  testing::expect_input_error([&] { run_ekf(backwards, {}, kGeom, {}); });
}

TEST(EkfBadInput, NonFiniteOdometryAndRegistration) {
  const Drive run = drive({{0.5, 0.5}, {0.5, 0.5}});
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    auto odo = run.odometry;
    odo[1].left_rad = bad;
    InputError e = testing::expect_input_error([&] { run_ekf(odo, {}, kGeom, {}); });
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    io::RegistrationRow r = exact_row(run, 0, 2, 7);
    r.delta(5) = bad;
    e = testing::expect_input_error([&] { run_ekf(run.odometry, {r}, kGeom, {}, "o", "reg.csv"); });
    EXPECT_EQ(e.file(), "reg.csv");
    EXPECT_EQ(e.line(), 7);
    r = exact_row(run, 0, 2, 8);
    (*r.covariance)(1, 1) = bad;
    e = testing::expect_input_error([&] { run_ekf(run.odometry, {r}, kGeom, {}); });
    EXPECT_EQ(e.line(), 8);
  }
}

TEST(EkfBadInput, WheelRotationsThatOverflowTheStateAreAComputationError) {
  // Finite but absurd (a wheel turning 1e300 rad): the state overflows; the filter says where
  // instead of writing inf and NaN into the trajectory and its covariance.
  const Drive run = drive({{0.5, 0.5}, {0.5, 0.5}});
  auto odo = run.odometry;
  odo[1].left_rad = 1e300;
  odo[2].left_rad = 1e300;
  try {
    run_ekf(odo, {}, kGeom, {}, "odometry.csv");
    ADD_FAILURE() << "no ComputationError";
  } catch (const ComputationError& e) {
    EXPECT_EQ(e.file(), "odometry.csv");
    EXPECT_NE(std::string(e.what()).find("no longer finite"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("odometry row 2"), std::string::npos) << e.what();
  }
}

TEST(EkfBadInput, RegistrationRowsThatDoNotReferToOdometrySteps) {
  const Drive run = drive({{0.5, 0.5}, {0.5, 0.5}});
  io::RegistrationRow r = exact_row(run, 0, 2, 5);
  r.to = 9;
  InputError e = testing::expect_input_error([&] { run_ekf(run.odometry, {r}, kGeom, {}, "o", "reg.csv"); });
  EXPECT_NE(std::string(e.what()).find("step 9 is not an odometry step"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), 5);
  r.to = 0;  // from == to
  e = testing::expect_input_error([&] { run_ekf(run.odometry, {r}, kGeom, {}); });
  EXPECT_NE(std::string(e.what()).find("from == to"), std::string::npos) << e.what();
  const io::RegistrationRow a = exact_row(run, 0, 2, 3);
  io::RegistrationRow b = exact_row(run, 2, 0, 4);
  e = testing::expect_input_error([&] { run_ekf(run.odometry, {a, b}, kGeom, {}); });
  EXPECT_NE(std::string(e.what()).find("already measured on line 3"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), 4);
}

TEST(EkfBadInput, CovarianceNotPositiveDefinite) {
  const Drive run = drive({{0.5, 0.5}, {0.5, 0.5}});
  io::RegistrationRow r = exact_row(run, 0, 2, 6);
  (*r.covariance)(5, 5) = -1e-6;
  InputError e = testing::expect_input_error([&] { run_ekf(run.odometry, {r}, kGeom, {}); });
  EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), 6);
  r = exact_row(run, 0, 2, 6);
  (*r.covariance)(0, 1) = (*r.covariance)(1, 0) = 1e-3;  // |corr| > 1
  testing::expect_input_error([&] { run_ekf(run.odometry, {r}, kGeom, {}); });
}

TEST(EkfBadInput, OptionsNameTheKey) {
  const std::vector<std::pair<const char*, double EkfOptions::*>> keys = {
      {"q_long", &EkfOptions::q_long},
      {"q_lat", &EkfOptions::q_lat},
      {"q_phi", &EkfOptions::q_phi},
      {"q_turn", &EkfOptions::q_turn},
      {"initial_variance", &EkfOptions::initial_variance},
      {"max_substep_rad", &EkfOptions::max_substep_rad},
      {"registration_sigma_xy_m", &EkfOptions::registration_sigma_xy_m},
      {"registration_sigma_yaw_rad", &EkfOptions::registration_sigma_yaw_rad},
      {"q_slip", &EkfOptions::q_slip},
      {"q_track", &EkfOptions::q_track},
      {"sigma_slip0", &EkfOptions::sigma_slip0},
      {"sigma_track0", &EkfOptions::sigma_track0},
      {"observable_sigma_xy_m", &EkfOptions::observable_sigma_xy_m},
      {"observable_sigma_yaw_rad", &EkfOptions::observable_sigma_yaw_rad},
      {"iteration_tolerance", &EkfOptions::iteration_tolerance},
      {"slip_bias_sigma", &EkfOptions::slip_bias_sigma},
  };
  EkfOptions{}.check();
  EkfOptions wide;
  wide.gate_chi2 = 1e9;  // a gate off: no cap on it
  EXPECT_NO_THROW(wide.check());
  for (const double bad : {-1.0, std::numeric_limits<double>::quiet_NaN()}) {
    wide.gate_chi2 = bad;
    EXPECT_THROW(wide.check(), InputError);
  }
  for (const auto& [key, field] : keys) {
    // 1e300: finite, but its square overflows the covariance (audit, 18 Dec 2026).
    for (const double bad : {-1.0, std::numeric_limits<double>::quiet_NaN(), 1e300}) {
      EkfOptions o;
      o.*field = bad;
      const InputError e = testing::expect_input_error([&] { o.check(); });
      EXPECT_EQ(std::string(e.what()).rfind(key, 0), 0u) << e.what();
    }
  }
  EkfOptions o;
  o.q_long = -1.0;
  const Drive run = drive({{0.5, 0.5}});
  testing::expect_input_error([&] { run_ekf(run.odometry, {}, kGeom, o); });
  EXPECT_EQ(parse_measurement_mode("rpe"), MeasurementMode::kRpe);
  const InputError e = testing::expect_input_error([] { parse_measurement_mode("kalman"); });
  EXPECT_NE(std::string(e.what()).find("meas_mode"), std::string::npos);
}

TEST(Ekf, CloneIsConsistentAndNaiveIsNot) {
  // methods.md §3.7 "Consistency", on 30 runs of S2 with registration every 5 m (the harness,
  // tests/bench/bench_fusion_scenarios, runs 50 of each scenario): clone's ANEES near 3,
  // naive's far above 100.
  double clone_sum = 0.0, naive_sum = 0.0;
  int count = 0;
  for (int run = 0; run < 30; ++run) {
    sim::OdometryScenarioOptions so;
    so.seed = 500 + static_cast<std::uint64_t>(run);
    const sim::OdometryScenario s = sim::make_odometry_scenario(so);
    EkfOptions clone, naive;
    naive.meas_mode = MeasurementMode::kNaive;
    const EkfResult a = run_ekf(s.odometry, s.registrations, kGeom, clone);
    const EkfResult b = run_ekf(s.odometry, s.registrations, kGeom, naive);
    for (const auto& r : s.registrations) {
      const auto k = static_cast<std::size_t>(r.to);
      auto nees = [&](const EkfStep& e) {
        const Eigen::Vector3d err(s.truth[k].x_m - e.state.x_m, s.truth[k].y_m - e.state.y_m,
                                  wrap_to_pi(s.truth[k].phi_rad - e.state.phi_rad));
        return err.dot(e.covariance.ldlt().solve(err));
      };
      clone_sum += nees(a.steps[k]);
      naive_sum += nees(b.steps[k]);
      ++count;
    }
  }
  EXPECT_GT(clone_sum / count, 2.3);
  EXPECT_LT(clone_sum / count, 3.9);
  EXPECT_GT(naive_sum / count, 100.0);
}

// ---- the scenario generator ----

TEST(OdometryScenario, IsDeterministicAndDrivesTheDistance) {
  sim::OdometryScenarioOptions o;
  o.seed = 3;
  const sim::OdometryScenario a = sim::make_odometry_scenario(o), b = sim::make_odometry_scenario(o);
  ASSERT_EQ(a.odometry.size(), b.odometry.size());
  EXPECT_EQ(a.odometry.back().left_rad, b.odometry.back().left_rad);
  EXPECT_EQ(a.registrations.back().delta, b.registrations.back().delta);
  EXPECT_GE(a.distance_m, 100.0);
  EXPECT_LT(a.distance_m, 100.1);
  EXPECT_EQ(a.truth.size(), a.odometry.size());
  // Registrations every ~5 m of commanded travel, chained image to image.
  EXPECT_GE(a.registrations.size(), 18u);
  for (std::size_t i = 1; i < a.registrations.size(); ++i) {
    EXPECT_EQ(a.registrations[i].from, a.registrations[i - 1].to);
  }
  // Without noise and slip, the registration equals the truth and the filter is exact.
  o.slip_max = 0.0;
  o.wheel_noise = 0.0;
  o.registration_sigma_xy_m = o.registration_sigma_yaw_rad = 0.0;
  const sim::OdometryScenario c = sim::make_odometry_scenario(o);
  const EkfResult res = run_ekf(c.odometry, {}, WheelGeometry{0.1, 0.5, 1.45}, EkfOptions{});
  EXPECT_NEAR(res.steps.back().state.x_m, c.truth.back().x_m, 1e-9);
  EXPECT_NEAR(res.steps.back().state.y_m, c.truth.back().y_m, 1e-9);
  sim::OdometryScenarioOptions bad;
  bad.slip_max = 1.5;
  testing::expect_input_error([&] { bad.check(); });
}

TEST(OdometryScenario, ImageAtEndAddsOneRowAtTheLastStepAndChangesNothingElse) {
  for (const auto path : {sim::ScenarioPath::kStraightish, sim::ScenarioPath::kMeander}) {
    sim::OdometryScenarioOptions o;
    o.path = path;
    o.seed = 7;
    const sim::OdometryScenario with = sim::make_odometry_scenario(o);
    o.image_at_end = false;
    const sim::OdometryScenario without = sim::make_odometry_scenario(o);
    // The same odometry and truth; the run rarely stops at an image.
    ASSERT_EQ(with.odometry.size(), without.odometry.size());
    EXPECT_EQ(with.odometry.back().left_rad, without.odometry.back().left_rad);
    EXPECT_EQ(with.truth.back().x_m, without.truth.back().x_m);
    ASSERT_FALSE(without.registrations.empty());
    ASSERT_NE(without.registrations.back().to, without.odometry.back().step);
    ASSERT_EQ(with.registrations.size(), without.registrations.size() + 1);
    for (std::size_t i = 0; i < without.registrations.size(); ++i) {
      EXPECT_EQ(with.registrations[i].delta, without.registrations[i].delta);
    }
    // The last row chains on from the last image to the last step.
    const io::RegistrationRow& last = with.registrations.back();
    EXPECT_EQ(last.from, without.registrations.back().to);
    EXPECT_EQ(last.to, with.odometry.back().step);
  }
}

}  // namespace
}  // namespace roverkit::fusion
