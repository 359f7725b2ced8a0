// The CAHV model (camera/cahv_model.hpp), its pinhole conversions, the CAHV fit
// (camera/cahv_fit.hpp) and two-camera triangulation (camera/stereo_triangulation.hpp), on
// synthetic models. The real PDS models are in test_camera_pds.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/camera/cahv_fit.hpp"
#include "roverkit/camera/cahv_model.hpp"
#include "roverkit/camera/pinhole_model.hpp"
#include "roverkit/camera/stereo_triangulation.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"

namespace {

using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using roverkit::ComputationError;
using roverkit::InputError;
using roverkit::camera::cahv_from_pinhole;
using roverkit::camera::CahvFitOptions;
using roverkit::camera::CahvModel;
using roverkit::camera::dlt_cahv;
using roverkit::camera::fit_cahv;
using roverkit::camera::pinhole_from_cahv;
using roverkit::camera::PinholeModel;
using roverkit::camera::triangulate;
using roverkit::camera::TriangulationOptions;
using roverkit::testing::expect_error;
using roverkit::testing::expect_input_error;

Isometry3d random_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(3.0 * u(rng), Vector3d(u(rng), u(rng), u(rng)).normalized())
                   .toRotationMatrix();
  T.translation() = Vector3d(u(rng), u(rng), u(rng));
  return T;
}

// A random CAHV in a random frame: focal 300..1500 px, principal point near the centre, and
// (when skew_rad != 0) image axes that are skew_rad off perpendicular.
CahvModel random_cahv(std::mt19937_64& rng, double skew_rad = 0.0, int w = 1024, int h = 768) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Isometry3d T = random_pose(rng);
  const Vector3d x = T.linear().col(0), y = T.linear().col(1), a = T.linear().col(2);
  const double hs = 900 + 600 * u(rng), vs = hs * (1 + 0.01 * u(rng));
  const double hc = (w - 1) / 2.0 + 30 * u(rng), vc = (h - 1) / 2.0 + 30 * u(rng);
  const Vector3d Hp = x;
  const Vector3d Vp = std::cos(skew_rad) * y + std::sin(skew_rad) * x;
  return CahvModel(w, h, T.translation(), a, hs * Hp + hc * a, vs * Vp + vc * a);
}

std::vector<Vector2d> pixel_grid(int w, int h, int n = 21) {
  std::vector<Vector2d> px;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) px.emplace_back(-0.5 + w * i / (n - 1.0), -0.5 + h * j / (n - 1.0));
  }
  return px;
}

double rel(const Vector3d& a, const Vector3d& b) { return (a - b).norm() / b.norm(); }

// ----------------------------------------------------------------------------- the model

TEST(CahvModel, ProjectsAsMethods51) {
  // A camera at C looking along +x of the frame, image x along -y, image y along -z.
  const Vector3d C(0.5, 0.1, 1.2), A(1, 0, 0);
  const CahvModel m(1024, 1024, C, A, Vector3d(511.5, -1200, 0), Vector3d(500, 0, -1190));
  EXPECT_EQ(m.kind(), "cahv");
  EXPECT_EQ(m.hc(), 511.5);
  EXPECT_EQ(m.vc(), 500.0);
  EXPECT_EQ(m.hs(), 1200.0);
  EXPECT_EQ(m.vs(), 1190.0);
  EXPECT_TRUE(m.H_prime().isApprox(Vector3d(0, -1, 0)));
  EXPECT_TRUE(m.V_prime().isApprox(Vector3d(0, 0, -1)));
  EXPECT_EQ(m.axes_cosine(), 0.0);
  const Vector3d P = C + Vector3d(3.0, 0.3, -0.2);
  Vector2d px;
  Eigen::Matrix<double, 2, 3> J;
  ASSERT_TRUE(m.project_point(P, px, &J));
  EXPECT_NEAR(px.x(), 511.5 + 1200 * (-0.3 / 3.0), 1e-12);
  EXPECT_NEAR(px.y(), 500.0 + 1190 * (0.2 / 3.0), 1e-12);
  // Behind the camera, on its plane, non-finite: no pixel.
  EXPECT_FALSE(m.project_point(C - Vector3d(1, 0, 0), px));
  EXPECT_FALSE(m.project_point(C + Vector3d(0, 1, 0), px));
  EXPECT_FALSE(m.project_point(Vector3d(std::nan(""), 0, 0), px));
  // The optical frame: origin C, z = A, x right (= H'), y down (= V').
  const Isometry3d& T = m.T_frame_camera();
  EXPECT_TRUE(T.translation().isApprox(C));
  EXPECT_TRUE(T.linear().isApprox((Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished()));
}

TEST(CahvModel, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20; ++i) {
    const CahvModel m = random_cahv(rng, 0.01 * i);
    const Vector3d P = m.ray_in_frame(Vector2d(100 + 40 * i, 600 - 20 * i)).direction * 2.5 + m.C();
    Eigen::Matrix<double, 2, 3> J;
    Vector2d px;
    ASSERT_TRUE(m.project_point(P, px, &J));
    for (int k = 0; k < 3; ++k) {
      Vector3d e = Vector3d::Zero();
      e(k) = 1e-6;
      Vector2d a, b;
      ASSERT_TRUE(m.project_point(P + e, a));
      ASSERT_TRUE(m.project_point(P - e, b));
      EXPECT_LT(((a - b) / 2e-6 - J.col(k)).norm(), 1e-6 * J.norm()) << "case " << i;
    }
    EXPECT_TRUE(m.jacobian(P).isApprox(J));
  }
}

TEST(CahvModel, RoundTripIsExactInBothFrames) {
  std::mt19937_64 rng(11);
  double worst_frame = 0.0, worst_camera = 0.0, worst_frames_agree = 0.0;
  for (int i = 0; i < 20; ++i) {
    const CahvModel m = random_cahv(rng, i % 2 ? 0.003 : 0.0);
    const Isometry3d& T = m.T_frame_camera();
    EXPECT_LT((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
    EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-15);
    for (const Vector2d& px : pixel_grid(m.width(), m.height())) {
      const auto fr = m.ray_in_frame(px);
      EXPECT_NEAR(fr.direction.norm(), 1.0, 1e-15);
      EXPECT_GT(fr.direction.dot(m.A()), 0.0);
      Vector2d back;
      ASSERT_TRUE(m.project_point(fr.origin + 3.7 * fr.direction, back));
      worst_frame = std::max(worst_frame, (back - px).norm());
      // The CameraModel interface, in the optical frame.
      const Vector3d r = m.ray(px);
      EXPECT_GT(r.z(), 0.0);
      ASSERT_TRUE(m.project(5.0 * r, back));
      worst_camera = std::max(worst_camera, (back - px).norm());
      worst_frames_agree = std::max(worst_frames_agree, (T.linear() * r - fr.direction).norm());
      Vector2d via_frame;
      ASSERT_TRUE(m.project_point(T * (2.0 * r), via_frame));
      EXPECT_LT((via_frame - px).norm(), 1e-9);
    }
  }
  std::cout << "[          ] CAHV round trip: frame " << worst_frame << " px, camera frame "
            << worst_camera << " px; |T ray - ray_in_frame| " << worst_frames_agree << "\n";
  EXPECT_LT(worst_frame, 1e-9);
  EXPECT_LT(worst_camera, 1e-9);
  EXPECT_LT(worst_frames_agree, 1e-13);
}

TEST(CahvModel, NormalizedKeepsTheProjection) {
  std::mt19937_64 rng(3);
  const CahvModel m0 = random_cahv(rng);
  const double s = 1.0 + 2e-5;  // as far from unit as a rounded label's A
  const CahvModel m(m0.width(), m0.height(), m0.C(), s * m0.A(), s * m0.H(), s * m0.V());
  const CahvModel n = m.normalized();
  EXPECT_NEAR(n.A().norm(), 1.0, 1e-15);
  for (const Vector2d& px : pixel_grid(m.width(), m.height(), 5)) {
    const Vector3d P = m.ray_in_frame(px).direction * 2.0 + m.C();
    Vector2d a, b;
    ASSERT_TRUE(m.project_point(P, a));
    ASSERT_TRUE(n.project_point(P, b));
    EXPECT_LT((a - b).norm(), 1e-9);
    EXPECT_LT((a - px).norm(), 1e-9);
  }
  // The §5.1 intrinsics on the stored A differ by |A|^2 (as JPL's cmod has them).
  EXPECT_NEAR(m.hc() / n.hc(), s * s, 1e-12);
  EXPECT_NEAR(n.hs(), m0.hs(), 1e-9);
}

TEST(CahvModel, RejectsBadParameters) {
  const Vector3d C(0, 0, 0), A(0, 0, 1), H(1000, 0, 500), V(0, 1000, 400);
  const struct {
    const char* what;
    int w, h;
    Vector3d C, A, H, V;
    const char* message;
  } cases[] = {
      {"zero width", 0, 10, C, A, H, V, "image size"},
      {"zero A", 10, 10, C, Vector3d::Zero(), H, V, "zero length"},
      {"long A", 10, 10, C, Vector3d(0, 0, 1.01), H, V, "unit vector"},
      {"NaN C", 10, 10, Vector3d(std::nan(""), 0, 0), A, H, V, "not finite"},
      {"H along A", 10, 10, C, A, Vector3d(0, 0, 500), V, "parallel to A"},
      {"V along A", 10, 10, C, A, H, Vector3d(0, 0, -3), "parallel to A"},
      {"H' along V'", 10, 10, C, A, H, Vector3d(2000, 0, 10), "parallel"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const InputError e = expect_input_error([&] { CahvModel(c.w, c.h, c.C, c.A, c.H, c.V); });
    EXPECT_NE(e.message().find(c.message), std::string::npos) << e.message();
  }
  const CahvModel m(10, 10, C, A, H, V);
  expect_error<ComputationError>([&] { m.ray(Vector2d(std::nan(""), 1)); });
}

// --------------------------------------------------------------------- pinhole <-> CAHV

TEST(CahvPinhole, RoundTripTo1e12) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const PinholeModel p(1280, 960, 800 + 300 * u(rng), 800 + 300 * u(rng), 640 + 50 * u(rng),
                         480 + 50 * u(rng));
    const Isometry3d T = random_pose(rng);
    const CahvModel cahv = cahv_from_pinhole(p, T);
    // methods.md §5.3: fx = hs, fy = vs, cx = hc, cy = vc.
    EXPECT_NEAR(cahv.hs(), p.fx(), 1e-12 * p.fx());
    EXPECT_NEAR(cahv.vc(), p.cy(), 1e-12 * p.fy());
    const auto back = pinhole_from_cahv(cahv);
    EXPECT_NEAR(back.pinhole.fx(), p.fx(), 1e-12 * p.fx()) << "case " << i;
    EXPECT_NEAR(back.pinhole.fy(), p.fy(), 1e-12 * p.fy());
    EXPECT_NEAR(back.pinhole.cx(), p.cx(), 1e-12 * p.fx());
    EXPECT_NEAR(back.pinhole.cy(), p.cy(), 1e-12 * p.fy());
    EXPECT_LT((back.T_frame_camera.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(std::abs(back.skew_px), 1e-9);
    // The same pixels for the same points.
    for (const Vector2d& px : pixel_grid(p.width(), p.height(), 6)) {
      const Vector3d P = T * (p.ray(px) * 2.5);
      Vector2d a;
      ASSERT_TRUE(cahv.project_point(P, a));
      EXPECT_LT((a - px).norm(), 1e-9);
    }
  }
}

TEST(CahvPinhole, SkewAndDistortionAreRefused) {
  std::mt19937_64 rng(9);
  const CahvModel skewed = random_cahv(rng, 1e-3);  // 1 mrad off perpendicular: ~0.5 px
  const InputError e = expect_input_error([&] { pinhole_from_cahv(skewed); });
  EXPECT_NE(e.message().find("not perpendicular"), std::string::npos) << e.message();
  const auto loose = pinhole_from_cahv(skewed, 1.0);
  EXPECT_GT(loose.max_skew_error_px, 0.1);
  EXPECT_LT(loose.max_skew_error_px, 1.0);
  EXPECT_NEAR(loose.skew_px, skewed.vs() * std::sin(1e-3), 1e-6 * skewed.vs());
  const PinholeModel distorted(640, 480, 500, 500, 320, 240, {-0.1, 0, 0, 0});
  expect_input_error([&] { cahv_from_pinhole(distorted, Isometry3d::Identity()); });
}

// ------------------------------------------------------------------------------- fitting

// n points spread over the image at depths 1..5 m.
void samples(const CahvModel& m, int n, std::mt19937_64& rng, std::vector<Vector3d>& points,
             std::vector<Vector2d>& pixels) {
  std::uniform_real_distribution<double> uu(0.0, m.width() - 1.0), uv(0.0, m.height() - 1.0),
      depth(1.0, 5.0);
  points.clear();
  pixels.clear();
  for (int k = 0; k < n; ++k) {
    const Vector2d px(uu(rng), uv(rng));
    points.push_back(m.C() + depth(rng) * m.ray_in_frame(px).direction);
    pixels.push_back(px);
  }
}

TEST(CahvFit, DltRecoversARandomCahvFrom20ExactPoints) {
  std::mt19937_64 rng(21);
  double worst = 0.0;
  for (int i = 0; i < 50; ++i) {
    const CahvModel truth = random_cahv(rng, 0.02 * (i % 3));
    std::vector<Vector3d> P;
    std::vector<Vector2d> px;
    samples(truth, 20, rng, P, px);
    const CahvModel m = dlt_cahv(P, px, truth.width(), truth.height());
    const double err = std::max({(m.C() - truth.C()).norm(), rel(m.A(), truth.A()),
                                 rel(m.H(), truth.H()), rel(m.V(), truth.V())});
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-9) << "case " << i;
  }
  std::cout << "[          ] DLT from 20 exact points: worst relative parameter error " << worst
            << "\n";
}

TEST(CahvFit, NoisyRmsIsAtTheNoiseLevel) {
  std::mt19937_64 rng(33);
  const double sigma = 0.5;  // RMS of the noise vector [px]
  std::normal_distribution<double> noise(0.0, sigma / std::sqrt(2.0));
  for (int i = 0; i < 10; ++i) {
    const CahvModel truth = random_cahv(rng);
    std::vector<Vector3d> P;
    std::vector<Vector2d> px;
    samples(truth, 100, rng, P, px);
    double added = 0.0;
    for (Vector2d& p : px) {
      const Vector2d n(noise(rng), noise(rng));
      p += n;
      added += n.squaredNorm();
    }
    added = std::sqrt(added / static_cast<double>(px.size()));
    const auto fit = fit_cahv(P, px, truth.width(), truth.height());
    EXPECT_TRUE(fit.converged) << "case " << i;
    EXPECT_LE(fit.rms_px, 1.05 * sigma) << "case " << i;
    EXPECT_LE(fit.rms_px, added) << "case " << i;  // LM never does worse than the truth
    EXPECT_GT(fit.rms_px, 0.8 * added) << "case " << i;
    EXPECT_LE(fit.rms_px, fit.initial_rms_px);
    EXPECT_NEAR(fit.model.A().norm(), 1.0, 1e-12);
    if (i == 0) {
      std::cout << "[          ] noisy fit (sigma " << sigma << " px, 100 samples): DLT "
                << fit.initial_rms_px << " px -> LM " << fit.rms_px << " px in " << fit.iterations
                << " iterations (noise " << added << " px)\n";
    }
  }
}

TEST(CahvFit, WarmStartAndWeights) {
  std::mt19937_64 rng(41);
  const CahvModel truth = random_cahv(rng);
  std::vector<Vector3d> P;
  std::vector<Vector2d> px;
  samples(truth, 30, rng, P, px);
  // A start 1 cm and a few pixels off converges to the exact model.
  const CahvModel start(truth.width(), truth.height(), truth.C() + Vector3d(0.01, -0.005, 0.0),
                        truth.A(), truth.H() + Vector3d(3, -2, 1), truth.V());
  CahvFitOptions o;
  o.initial = start;
  o.weights.assign(P.size(), 2.0);
  o.weights[0] = 20.0;
  const auto fit = fit_cahv(P, px, truth.width(), truth.height(), o);
  EXPECT_TRUE(fit.converged);
  EXPECT_GT(fit.initial_rms_px, 1.0);
  EXPECT_LT(fit.rms_px, 1e-8);
  EXPECT_LT((fit.model.C() - truth.C()).norm(), 1e-9);
  // A strong prior at the start holds the model there.
  o.prior = start;
  o.prior_information = Eigen::Matrix<double, 12, 12>::Identity() * 1e12;
  const auto held = fit_cahv(P, px, truth.width(), truth.height(), o);
  EXPECT_LT((held.model.C() - start.C()).norm(), 1e-4);
}

TEST(CahvFit, BadSamples) {
  std::mt19937_64 rng(43);
  const CahvModel truth = random_cahv(rng);
  std::vector<Vector3d> P;
  std::vector<Vector2d> px;
  samples(truth, 5, rng, P, px);
  expect_input_error([&] { fit_cahv(P, px, 1024, 768); });  // too few
  samples(truth, 10, rng, P, px);
  px.pop_back();
  expect_input_error([&] { dlt_cahv(P, px, 1024, 768); });  // sizes differ
  samples(truth, 10, rng, P, px);
  CahvFitOptions o;
  o.weights.assign(10, 1.0);
  o.weights[3] = -1.0;
  expect_input_error([&] { fit_cahv(P, px, 1024, 768, o); });
  // Coplanar points: no unique camera.
  for (Vector3d& p : P) p.z() = 1.0;
  expect_error<ComputationError>([&] { dlt_cahv(P, px, 1024, 768); });
}

// ------------------------------------------------------------------------ triangulation

// Two cameras 0.2 m apart along the rover's y, both looking along +x, slightly toed in.
struct Pair {
  CahvModel left, right;
};
Pair cahv_pair() {
  const auto make = [](double y, double toe) {
    const Vector3d a(std::cos(toe), std::sin(toe), 0.0);
    const Vector3d x = -Vector3d(0, 0, 1).cross(a);  // image right: the rover's -y side
    const Vector3d yv(0, 0, -1);                     // image down
    return CahvModel(1024, 1024, Vector3d(0.5, y, 1.2), a, 1200 * x + 511.5 * a,
                     1200 * yv + 511.5 * a);
  };
  return {make(0.1, -0.02), make(-0.1, 0.02)};
}

TEST(Triangulation, RecoversExactPointsAndIsGenericOverModels) {
  const Pair p = cahv_pair();
  for (const Vector3d& P :
       {Vector3d(3.5, 0.0, 0.2), Vector3d(2.0, 0.4, 0.0), Vector3d(8.0, -1.0, 1.5)}) {
    Vector2d l, r;
    ASSERT_TRUE(p.left.project_point(P, l));
    ASSERT_TRUE(p.right.project_point(P, r));
    const auto t =
        triangulate(p.left, p.left.T_frame_camera(), l, p.right, p.right.T_frame_camera(), r);
    ASSERT_TRUE(t.valid);
    EXPECT_TRUE(t.consistent);
    EXPECT_LT((t.point - P).norm(), 1e-9) << P.transpose();
    EXPECT_LT(t.miss_distance_m, 1e-9);
    EXPECT_LT(t.residual_left_px.norm(), 1e-6);
    // The same cameras as pinholes: the same point.
    const auto pl = pinhole_from_cahv(p.left), pr = pinhole_from_cahv(p.right);
    const auto tp = triangulate(pl.pinhole, pl.T_frame_camera, l, pr.pinhole, pr.T_frame_camera, r);
    ASSERT_TRUE(tp.valid);
    EXPECT_LT((tp.point - P).norm(), 1e-9);
  }
  // Offset pixels: the rays miss, the point is inconsistent at 0.3 px.
  Vector2d l, r;
  ASSERT_TRUE(p.left.project_point(Vector3d(3, 0, 0.5), l));
  ASSERT_TRUE(p.right.project_point(Vector3d(3, 0, 0.5), r));
  const auto t = triangulate(p.left, p.left.T_frame_camera(), l + Vector2d(0, 3.0), p.right,
                             p.right.T_frame_camera(), r);
  ASSERT_TRUE(t.valid);
  EXPECT_GT(t.miss_distance_m, 1e-3);
  EXPECT_FALSE(t.consistent);
  // The same pixel in two identical cameras: parallel rays, no point.
  const auto same =
      triangulate(p.left, p.left.T_frame_camera(), l, p.left, p.left.T_frame_camera(), l);
  EXPECT_FALSE(same.valid);
  EXPECT_TRUE(std::isnan(same.point.x()));
  TriangulationOptions bad;
  bad.pixel_sigma_px = 0.0;
  expect_input_error([&] {
    triangulate(p.left, p.left.T_frame_camera(), l, p.right, p.right.T_frame_camera(), r, bad);
  });
}

TEST(Triangulation, CovarianceMatchesMonteCarlo) {
  const Pair p = cahv_pair();
  const Vector3d P(3.0, 0.1, 0.3);
  Vector2d l, r;
  ASSERT_TRUE(p.left.project_point(P, l));
  ASSERT_TRUE(p.right.project_point(P, r));
  TriangulationOptions o;
  o.pixel_sigma_px = 0.3;
  const auto nominal =
      triangulate(p.left, p.left.T_frame_camera(), l, p.right, p.right.T_frame_camera(), r, o);
  ASSERT_TRUE(nominal.valid);
  std::mt19937_64 rng(99);
  std::normal_distribution<double> n(0.0, o.pixel_sigma_px);
  const int trials = 4000;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Vector3d mean = Vector3d::Zero();
  std::vector<Vector3d> pts;
  for (int i = 0; i < trials; ++i) {
    const auto t = triangulate(p.left, p.left.T_frame_camera(), l + Vector2d(n(rng), n(rng)),
                               p.right, p.right.T_frame_camera(), r + Vector2d(n(rng), n(rng)), o);
    ASSERT_TRUE(t.valid);
    pts.push_back(t.point);
    mean += t.point;
  }
  mean /= trials;
  for (const Vector3d& q : pts) S += (q - mean) * (q - mean).transpose();
  S /= trials - 1;
  std::cout << "[          ] triangulation at 2.5 m, b = 0.2 m, 0.3 px: predicted sigma "
            << nominal.covariance.diagonal().cwiseSqrt().transpose() << " m, Monte-Carlo "
            << S.diagonal().cwiseSqrt().transpose() << " m\n";
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(S(k, k) / nominal.covariance(k, k), 1.0, 0.10) << "axis " << k;
  }
  // Depth sigma ~ Z^2 sigma_d / (f b) (methods.md §5.5): Z = 2.5 m from the cameras, f 1200 px,
  // b 0.2 m, sigma_d = sqrt(2) * 0.3 px.
  const double rule = 2.5 * 2.5 * std::sqrt(2.0) * 0.3 / (1200 * 0.2);
  EXPECT_NEAR(std::sqrt(nominal.covariance(0, 0)), rule, 0.05 * rule);
}

}  // namespace
