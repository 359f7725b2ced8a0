// The pinhole camera with OpenCV distortion (camera/pinhole_model.hpp): validation, the
// project/ray round trip, agreement with OpenCV, and the valid field (r_max).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <random>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/camera/pinhole_model.hpp"
#include "roverkit/core/error.hpp"

namespace {

using roverkit::ComputationError;
using roverkit::InputError;
using roverkit::camera::CameraModel;
using roverkit::camera::PinholeModel;
using roverkit::testing::expect_error;
using roverkit::testing::expect_input_error;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The hazcam pair of data/rigs/hazcam.yaml (test_camera_rig.cpp reads the file itself).
PinholeModel hazcam_left() {
  return PinholeModel(640, 480, 260, 260, 319.5, 239.5, {-0.12, 0.008, 0, 0, 0});
}
PinholeModel hazcam_right() {
  return PinholeModel(640, 480, 261, 260.6, 321, 238, {-0.121, 0.0082, 0, 0, 0});
}
// OpenCV's rational model, all eight coefficients, tangential terms included.
PinholeModel rational() {
  return PinholeModel(640, 480, 300, 302, 322.3, 236.8,
                      {0.3, -0.05, 0.001, -0.0005, 0.01, 0.45, 0.02, 0.002});
}
// Five coefficients with clearly non-zero tangential terms.
PinholeModel tangential() {
  return PinholeModel(640, 480, 400, 405, 318.2, 243.1, {-0.2, 0.03, 0.002, -0.0015, -0.001});
}
// Moderate distortion (a normal-angle lens), where OpenCV's 5-iteration undistortion is good.
PinholeModel moderate() {
  return PinholeModel(640, 480, 520, 518, 321.4, 238.7, {-0.08, 0.02, 0.0005, -0.0003});
}

struct Named {
  std::string name;
  PinholeModel model;
};
std::vector<Named> all_models() {
  return {{"hazcam_left", hazcam_left()},
          {"hazcam_right", hazcam_right()},
          {"rational", rational()},
          {"tangential", tangential()},
          {"moderate", moderate()},
          {"no_distortion", PinholeModel(320, 240, 200, 210, 160.5, 119.2)}};
}

cv::Mat cv_k(const PinholeModel& m) {
  cv::Mat K(3, 3, CV_64F);
  const Eigen::Matrix3d k = m.K();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K.at<double>(r, c) = k(r, c);
  return K;
}
cv::Mat cv_dist(const PinholeModel& m) {
  if (m.distortion().empty()) return cv::Mat();
  return cv::Mat(m.distortion(), true).reshape(1, 1);
}

// Pixels on a grid over the whole image, corners and outer edges (-0.5, size - 0.5) included.
std::vector<Eigen::Vector2d> image_grid(const CameraModel& m, int step) {
  std::vector<Eigen::Vector2d> px;
  std::vector<double> us, vs;
  for (int u = 0; u < m.width(); u += step) us.push_back(u);
  for (int v = 0; v < m.height(); v += step) vs.push_back(v);
  for (const double e : {-0.5, m.width() - 0.5, m.width() - 1.0}) us.push_back(e);
  for (const double e : {-0.5, m.height() - 0.5, m.height() - 1.0}) vs.push_back(e);
  for (const double u : us)
    for (const double v : vs) px.emplace_back(u, v);
  return px;
}

// --------------------------------------------------------------------------- construction

TEST(PinholeModel, AccessorsKeepWhatWasGiven) {
  const PinholeModel m = rational();
  EXPECT_EQ(m.kind(), "pinhole");
  EXPECT_EQ(m.width(), 640);
  EXPECT_EQ(m.height(), 480);
  EXPECT_EQ(m.fx(), 300.0);
  EXPECT_EQ(m.fy(), 302.0);
  EXPECT_EQ(m.cx(), 322.3);
  EXPECT_EQ(m.cy(), 236.8);
  Eigen::Matrix3d K;
  K << 300, 0, 322.3, 0, 302, 236.8, 0, 0, 1;
  EXPECT_EQ(m.K(), K);
  EXPECT_EQ(m.distortion(),
            (std::vector<double>{0.3, -0.05, 0.001, -0.0005, 0.01, 0.45, 0.02, 0.002}));
  // Fewer coefficients are padded with zeros in OpenCV's order k1 k2 p1 p2 k3 k4 k5 k6.
  const PinholeModel four(10, 10, 5, 5, 4.5, 4.5, {0.1, 0.2, 0.3, 0.4});
  EXPECT_EQ(four.distortion().size(), 4u);
  const std::array<double, 8> padded{0.1, 0.2, 0.3, 0.4, 0, 0, 0, 0};
  EXPECT_EQ(four.coefficients(), padded);
  // The K constructor is the same model.
  const PinholeModel from_k(640, 480, K, m.distortion());
  EXPECT_EQ(from_k.K(), m.K());
  EXPECT_EQ(from_k.r_max(), m.r_max());
}

TEST(PinholeModel, ConstructorRejectsBadParameters) {
  EXPECT_NE(expect_input_error([] { PinholeModel(0, 480, 260, 260, 319.5, 239.5); })
                .message()
                .find("image size"),
            std::string::npos);
  expect_input_error([] { PinholeModel(640, -1, 260, 260, 319.5, 239.5); });
  EXPECT_NE(
      expect_input_error([] { PinholeModel(640, 480, 0, 260, 319.5, 239.5); }).message().find("fx"),
      std::string::npos);
  expect_input_error([] { PinholeModel(640, 480, 260, -5, 319.5, 239.5); });
  expect_input_error([] { PinholeModel(640, 480, kNaN, 260, 319.5, 239.5); });
  expect_input_error([] { PinholeModel(640, 480, 260, 260, kNaN, 239.5); });
  expect_input_error(
      [] { PinholeModel(640, 480, 260, 260, 319.5, std::numeric_limits<double>::infinity()); });
  for (const std::size_t n : {1u, 2u, 3u, 6u, 7u, 9u, 12u, 14u}) {
    SCOPED_TRACE(n);
    const InputError e = expect_input_error(
        [n] { PinholeModel(640, 480, 260, 260, 319.5, 239.5, std::vector<double>(n, 0.0)); });
    EXPECT_NE(e.message().find("0, 4, 5 or 8"), std::string::npos) << e.message();
  }
  expect_input_error([] { PinholeModel(640, 480, 260, 260, 319.5, 239.5, {0.1, kNaN, 0, 0}); });
  Eigen::Matrix3d K;
  K << 260, 0.5, 319.5, 0, 260, 239.5, 0, 0, 1;  // skew
  EXPECT_NE(expect_input_error([&] { PinholeModel(640, 480, K); }).message().find("skew"),
            std::string::npos);
  K << 260, 0, 319.5, 0, 260, 239.5, 0, 0, 2;  // bottom row
  expect_input_error([&] { PinholeModel(640, 480, K); });
}

TEST(PinholeModel, InImageIsTheOuterEdgeOfTheBorderPixels) {
  const PinholeModel m = hazcam_left();
  EXPECT_TRUE(m.in_image({0, 0}));
  EXPECT_TRUE(m.in_image({-0.5, -0.5}));
  EXPECT_TRUE(m.in_image({639.4999, 479.4999}));
  EXPECT_FALSE(m.in_image({639.5, 100}));
  EXPECT_FALSE(m.in_image({100, 479.5}));
  EXPECT_FALSE(m.in_image({-0.5000001, 100}));
  EXPECT_FALSE(m.in_image({100, -0.5000001}));
  EXPECT_FALSE(m.in_image({kNaN, 100}));
}

TEST(PinholeModel, CloneIsAnEqualDeepCopy) {
  const PinholeModel m = tangential();
  const std::unique_ptr<CameraModel> c = m.clone();
  ASSERT_NE(dynamic_cast<const PinholeModel*>(c.get()), nullptr);
  EXPECT_EQ(c->kind(), "pinhole");
  const Eigen::Vector3d p(0.3, -0.2, 1.5);
  Eigen::Vector2d a, b;
  ASSERT_TRUE(m.project(p, a));
  ASSERT_TRUE(c->project(p, b));
  EXPECT_EQ(a, b);
  EXPECT_EQ(m.ray({12.5, 400.25}), c->ray({12.5, 400.25}));
}

// ------------------------------------------------------------------------------ round trips

TEST(PinholeModel, PixelRayPixelRoundTripOverTheWholeImage) {
  for (const Named& n : all_models()) {
    SCOPED_TRACE(n.name);
    const PinholeModel& m = n.model;
    double worst_px = 0.0;
    for (const Eigen::Vector2d& px : image_grid(m, 4)) {
      const Eigen::Vector3d r = m.ray(px);
      ASSERT_NEAR(r.norm(), 1.0, 1e-15);
      ASSERT_GT(r.z(), 0.0);
      Eigen::Vector2d back;
      ASSERT_TRUE(m.project(r, back)) << px.transpose();
      worst_px = std::max(worst_px, (back - px).norm());
      // Any point on the ray lands on the same pixel.
      ASSERT_TRUE(m.project(7.3 * r, back));
      worst_px = std::max(worst_px, (back - px).norm());
    }
    EXPECT_LT(worst_px, 1e-9);
    std::cout << "[          ] " << n.name << ": worst pixel round trip " << worst_px << " px\n";
  }
}

TEST(PinholeModel, PointPixelRayRoundTripGivesTheDirection) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (const Named& n : all_models()) {
    SCOPED_TRACE(n.name);
    const PinholeModel& m = n.model;
    int in_image = 0;
    double worst = 0.0;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d p(2.0 * uni(rng), 1.5 * uni(rng), 1.0 + 0.9 * uni(rng));
      Eigen::Vector2d px;
      if (!m.project(p, px) || !m.in_image(px)) continue;
      ++in_image;
      worst = std::max(worst, (m.ray(px) - p.normalized()).norm());
    }
    EXPECT_GT(in_image, 200);
    EXPECT_LT(worst, 1e-11);  // radians
  }
}

TEST(PinholeModel, JacobianMatchesFiniteDifferences) {
  for (const Named& n : all_models()) {
    SCOPED_TRACE(n.name);
    for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.3, -0.4), Eigen::Vector2d(-0.9, 0.2),
                                     Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.1, 0.7)}) {
      Eigen::Matrix2d J;
      n.model.distort(x, &J);
      const double h = 1e-6;
      for (int c = 0; c < 2; ++c) {
        Eigen::Vector2d dx = Eigen::Vector2d::Zero();
        dx(c) = h;
        const Eigen::Vector2d numeric =
            (n.model.distort(x + dx) - n.model.distort(x - dx)) / (2 * h);
        EXPECT_LT((J.col(c) - numeric).norm(), 1e-8) << "column " << c;
      }
    }
  }
}

// ------------------------------------------------------------------------ OpenCV agreement

TEST(PinholeModel, ProjectAgreesWithCvProjectPoints) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (const Named& n : all_models()) {
    SCOPED_TRACE(n.name);
    const PinholeModel& m = n.model;
    std::vector<cv::Point3d> points;
    std::vector<Eigen::Vector2d> ours;
    while (points.size() < 1000) {
      const double z = 0.2 + 10.0 * (0.5 + 0.5 * uni(rng));
      const Eigen::Vector3d p(1.6 * z * uni(rng), 1.2 * z * uni(rng), z);
      Eigen::Vector2d px;
      if (!m.project(p, px)) continue;
      points.emplace_back(p.x(), p.y(), p.z());
      ours.push_back(px);
    }
    std::vector<cv::Point2d> theirs;
    cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv_k(m), cv_dist(m), theirs);
    ASSERT_EQ(theirs.size(), ours.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < ours.size(); ++i) {
      worst = std::max(worst, std::hypot(ours[i].x() - theirs[i].x, ours[i].y() - theirs[i].y));
    }
    EXPECT_LT(worst, 1e-9);
    std::cout << "[          ] " << n.name << ": worst difference to cv::projectPoints " << worst
              << " px\n";
  }
}

TEST(PinholeModel, RayAgreesWithCvUndistortPoints) {
  std::mt19937 rng(3);
  const PinholeModel m = moderate();
  std::vector<cv::Point2d> pixels;
  for (const Eigen::Vector2d& px : image_grid(m, 16)) pixels.emplace_back(px.x(), px.y());
  std::vector<cv::Point2d> fixed_five, converged;
  // OpenCV's default: 5 fixed-point iterations, so only roughly converged...
  cv::undistortPoints(pixels, fixed_five, cv_k(m), cv_dist(m));
  // ...and iterated to convergence.
  cv::undistortPoints(
      pixels, converged, cv_k(m), cv_dist(m), cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-300));
  double worst_five = 0.0, worst_converged = 0.0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector3d r = m.ray({pixels[i].x, pixels[i].y});
    const double x = r.x() / r.z(), y = r.y() / r.z();
    worst_five = std::max(worst_five, std::hypot(x - fixed_five[i].x, y - fixed_five[i].y));
    worst_converged = std::max(worst_converged, std::hypot(x - converged[i].x, y - converged[i].y));
  }
  std::cout << "[          ] ray vs cv::undistortPoints: " << worst_five << " (5 iterations), "
            << worst_converged << " (converged), normalized units\n";
  EXPECT_LT(worst_five, 1e-6);
  EXPECT_LT(worst_converged, 1e-12);
}

// ------------------------------------------------------------------------------ valid field

TEST(PinholeModel, RMaxIsWhereTheRadialMapStopsBeingMonotonic) {
  // r (1 + k1 r^2) has slope 1 + 3 k1 r^2: zero at r = 1 / sqrt(-3 k1).
  const PinholeModel barrel(640, 480, 300, 300, 319.5, 239.5, {-0.3, 0, 0, 0});
  const double r_max = 1.0 / std::sqrt(0.9);
  EXPECT_NEAR(barrel.r_max(), r_max, 1e-12);
  EXPECT_NEAR(barrel.distorted_r_max(), r_max * (1 - 0.3 * r_max * r_max), 1e-12);
  // k1 k2 with a real root of 1 + 3 k1 s + 5 k2 s^2: the smaller one.
  const double k1 = -0.4, k2 = 0.02;
  const double s0 = (-3 * k1 - std::sqrt(9 * k1 * k1 - 20 * k2)) / (10 * k2);
  const PinholeModel two(640, 480, 300, 300, 319.5, 239.5, {k1, k2, 0, 0});
  EXPECT_NEAR(two.r_max(), std::sqrt(s0), 1e-12);
  // Rational: the denominator 1 + k4 s reaches 0 at s = 1/0.5 before the slope does.
  const PinholeModel pole(640, 480, 300, 300, 319.5, 239.5, {0, 0, 0, 0, 0, -0.5, 0, 0});
  EXPECT_NEAR(pole.r_max(), std::sqrt(2.0), 1e-9);
  // Monotonic everywhere (the hazcams, no distortion, pincushion): the cap.
  EXPECT_EQ(hazcam_left().r_max(), PinholeModel::kRMaxCap);
  EXPECT_EQ(hazcam_right().r_max(), PinholeModel::kRMaxCap);
  EXPECT_EQ(PinholeModel(64, 48, 50, 50, 31.5, 23.5).r_max(), PinholeModel::kRMaxCap);
  EXPECT_EQ(PinholeModel(64, 48, 50, 50, 31.5, 23.5, {0.2, 0, 0, 0}).r_max(),
            PinholeModel::kRMaxCap);
  std::cout << "[          ] r_max: barrel k1=-0.3 " << barrel.r_max() << ", rational model "
            << rational().r_max() << ", tangential model " << tangential().r_max() << "\n";
}

TEST(PinholeModel, ProjectRefusesPointsBeyondRMax) {
  const PinholeModel m(640, 480, 300, 300, 319.5, 239.5, {-0.3, 0, 0, 0});
  const double r_max = m.r_max();
  Eigen::Vector2d px;
  EXPECT_TRUE(m.project({r_max * (1 - 1e-9), 0, 1}, px));
  EXPECT_FALSE(m.project({r_max * (1 + 1e-9), 0, 1}, px));
  EXPECT_FALSE(m.project({0, 3.0 * r_max, 2.99}, px));
  const double d = r_max / std::sqrt(2.0) * (1 + 1e-6);
  EXPECT_FALSE(m.project({d, -d, 1}, px));
  // Past r_max the map folds back: without the check this far point would land inside the image.
  const Eigen::Vector2d folded(300 * 1.5 * (1 - 0.3 * 2.25) + 319.5, 239.5);
  EXPECT_TRUE(m.in_image(folded));
  EXPECT_FALSE(m.project({1.5, 0, 1}, px));
}

TEST(PinholeModel, ProjectRefusesPointsBehindTheCameraAndNonFinite) {
  for (const Named& n : all_models()) {
    SCOPED_TRACE(n.name);
    Eigen::Vector2d px(-7, -7);
    EXPECT_FALSE(n.model.project({0.1, 0.2, -1.0}, px));
    EXPECT_FALSE(n.model.project({0.0, 0.0, -1e-9}, px));
    EXPECT_FALSE(n.model.project({0.1, 0.2, 0.0}, px));
    EXPECT_FALSE(n.model.project({0.0, 0.0, 0.0}, px));
    EXPECT_FALSE(n.model.project({kNaN, 0.0, 1.0}, px));
    EXPECT_FALSE(n.model.project({0.0, 0.0, kNaN}, px));
    EXPECT_FALSE(n.model.project({0.0, 0.0, std::numeric_limits<double>::infinity()}, px));
    EXPECT_EQ(px, Eigen::Vector2d(-7, -7));  // untouched
    EXPECT_TRUE(n.model.project({0.0, 0.0, 1e-3}, px));
  }
}

TEST(PinholeModel, RayOutsideTheValidFieldThrows) {
  // Corner of a 640x480 image at fx 300: distorted radius 1.33, beyond r_d(r_max) = 0.70.
  const PinholeModel m(640, 480, 300, 300, 319.5, 239.5, {-0.3, 0, 0, 0});
  const double u_edge = 319.5 + 300 * m.distorted_r_max();
  EXPECT_NO_THROW(m.ray({u_edge - 1e-3, 239.5}));
  const ComputationError e = expect_error<ComputationError>([&] { m.ray({u_edge + 1e-3, 239.5}); });
  EXPECT_NE(e.message().find("outside the valid field"), std::string::npos) << e.message();
  expect_error<ComputationError>([&] { m.ray({-0.5, -0.5}); });
  expect_error<ComputationError>([&] { m.ray({kNaN, 10}); });
  Eigen::Vector3d r(1, 2, 3);
  EXPECT_FALSE(m.unproject({-0.5, -0.5}, r));
  EXPECT_EQ(r, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(m.unproject({319.5, 239.5}, r));
  EXPECT_EQ(r, Eigen::Vector3d(0, 0, 1));
}

}  // namespace
