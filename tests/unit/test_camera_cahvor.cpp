// The CAHVOR model (camera/cahvor_model.hpp) on synthetic models: projection, Newton
// back-projection, Jacobian, valid field, the exact OpenCV equivalent when O = A, and the
// linearisation to CAHV. The real PDS models are in test_camera_pds.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/camera/cahvor_model.hpp"
#include "roverkit/core/error.hpp"

namespace {

using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using roverkit::ComputationError;
using roverkit::InputError;
using roverkit::camera::CahvModel;
using roverkit::camera::cahvor_from_pinhole;
using roverkit::camera::CahvorModel;
using roverkit::camera::linearize_cahvor;
using roverkit::camera::LinearizeMethod;
using roverkit::camera::LinearizeOptions;
using roverkit::camera::pinhole_from_cahvor;
using roverkit::camera::PinholeModel;
using roverkit::testing::expect_error;
using roverkit::testing::expect_input_error;

Isometry3d pose(double angle, const Vector3d& axis, const Vector3d& t) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

// A CAHVOR in a rotated frame, its O `o_off` rad from A, with radial coefficients R.
CahvorModel make_cahvor(const Vector3d& R, double o_off, double f = 1200, int w = 1024,
                        int h = 1024) {
  const Isometry3d T = pose(0.9, Vector3d(0.2, -0.7, 0.4), Vector3d(0.45, 0.14, -1.23));
  const Vector3d x = T.linear().col(0), y = T.linear().col(1), a = T.linear().col(2);
  const Vector3d o = (a + std::tan(o_off) * (0.6 * x - 0.8 * y)).normalized();
  return CahvorModel(w, h, T.translation(), a, f * x + 470.0 * a, f * 1.0001 * y + 517.0 * a, o, R);
}

std::vector<Vector2d> pixel_grid(int w, int h, int n = 25) {
  std::vector<Vector2d> px;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) px.emplace_back(-0.5 + w * i / (n - 1.0), -0.5 + h * j / (n - 1.0));
  }
  return px;
}

const Vector3d kNavcamR(0.019876, -0.014281, 0.020876);  // the Spirit navcam's R
const Vector3d kStrongR(0.0, -0.12, 0.02);               // a hazcam-like barrel

TEST(CahvorModel, RoundTripOverTheImage) {
  for (const auto& [name, model] :
       {std::pair<const char*, CahvorModel>{"navcam R, O 7 deg off A", make_cahvor(kNavcamR, 0.13)},
        {"strong barrel, O 2 deg off A", make_cahvor(kStrongR, 0.035, 400)},
        {"O = A", make_cahvor(kNavcamR, 0.0)}}) {
    SCOPED_TRACE(name);
    double worst = 0.0, worst_cam = 0.0, frames = 0.0;
    for (const Vector2d& px : pixel_grid(model.width(), model.height())) {
      roverkit::camera::FrameRay r;
      ASSERT_TRUE(model.ray_in_frame(px, r)) << px.transpose();
      Vector2d back;
      ASSERT_TRUE(model.project_point(r.origin + 4.0 * r.direction, back));
      worst = std::max(worst, (back - px).norm());
      const Vector3d rc = model.ray(px);
      ASSERT_TRUE(model.project(2.0 * rc, back));
      worst_cam = std::max(worst_cam, (back - px).norm());
      frames = std::max(frames, (model.T_frame_camera().linear() * rc - r.direction).norm());
    }
    std::cout << "[          ] CAHVOR round trip (" << name << "): " << worst << " px (frame), "
              << worst_cam << " px (optical frame)\n";
    EXPECT_LT(worst, 1e-9);
    EXPECT_LT(worst_cam, 1e-9);
    EXPECT_LT(frames, 1e-13);
  }
}

TEST(CahvorModel, DistortionIsRadialAboutO) {
  const CahvorModel m = make_cahvor(kStrongR, 0.1);
  // A point on O is not distorted: it projects as in the plain CAHV.
  const Vector3d on_axis = m.C() + 3.0 * m.O().normalized();
  Vector2d a, b;
  ASSERT_TRUE(m.project_point(on_axis, a));
  ASSERT_TRUE(m.cahv().project_point(on_axis, b));
  EXPECT_LT((a - b).norm(), 1e-12);
  // Off axis (r1 < 0: barrel), points move towards O's pixel.
  const Vector3d off = m.C() + 3.0 * (m.O().normalized() + 0.3 * m.cahv().H_prime()).normalized();
  ASSERT_TRUE(m.project_point(off, a));
  ASSERT_TRUE(m.cahv().project_point(off, b));
  Vector2d centre;
  ASSERT_TRUE(m.project_point(on_axis, centre));
  EXPECT_LT((a - centre).norm(), (b - centre).norm());
}

TEST(CahvorModel, JacobianMatchesFiniteDifferences) {
  const CahvorModel m = make_cahvor(kStrongR, 0.1, 500);
  for (const Vector2d& px : pixel_grid(m.width(), m.height(), 5)) {
    const Vector3d P = m.ray_in_frame(px).origin + 2.0 * m.ray_in_frame(px).direction;
    Eigen::Matrix<double, 2, 3> J;
    Vector2d p0;
    ASSERT_TRUE(m.project_point(P, p0, &J));
    for (int k = 0; k < 3; ++k) {
      Vector3d e = Vector3d::Zero();
      e(k) = 1e-6;
      Vector2d a, b;
      ASSERT_TRUE(m.project_point(P + e, a));
      ASSERT_TRUE(m.project_point(P - e, b));
      EXPECT_LT(((a - b) / 2e-6 - J.col(k)).norm(), 1e-6 * J.norm()) << px.transpose();
    }
    EXPECT_TRUE(m.jacobian(P).isApprox(J));
  }
}

TEST(CahvorModel, ValidFieldEndsWhereTheRadialMapTurns) {
  // f(t) = t (1 - 0.3 t^2): f'(t) = 1 - 0.9 t^2 = 0 at t = 1/sqrt(0.9).
  const CahvorModel m = make_cahvor(Vector3d(0.0, -0.3, 0.0), 0.0, 300);
  EXPECT_NEAR(m.t_max(), 1.0 / std::sqrt(0.9), 1e-12);
  EXPECT_EQ(make_cahvor(kNavcamR, 0.1).t_max(), CahvorModel::kTMaxCap);  // always increasing
  const Isometry3d& T = m.T_frame_camera();
  Vector2d px;
  EXPECT_TRUE(m.project_point(T * Vector3d(1.0, 0, 1.0), px));    // t = 1
  EXPECT_FALSE(m.project_point(T * Vector3d(1.1, 0, 1.0), px));   // t = 1.1 > t_max
  EXPECT_FALSE(m.project_point(T * Vector3d(0.0, 0, -1.0), px));  // behind
  // u' beyond f(t_max) has no ray.
  const double u_max = m.t_max() * (1 - 0.3 * m.t_max() * m.t_max());
  const Vector2d beyond(m.hc() + 1.05 * u_max * m.hs(), m.vc());
  Eigen::Vector3d ray;
  EXPECT_FALSE(m.unproject(beyond, ray));
  expect_error<ComputationError>([&] { m.ray(beyond); });
  const Vector2d inside(m.hc() + 0.95 * u_max * m.hs(), m.vc());
  ASSERT_TRUE(m.unproject(inside, ray));
  ASSERT_TRUE(m.project(ray, px));
  EXPECT_LT((px - inside).norm(), 1e-9);
}

TEST(CahvorModel, RejectsBadParameters) {
  const Vector3d C(0, 0, 0), A(0, 0, 1), H(1000, 0, 500), V(0, 1000, 400);
  expect_input_error([&] { CahvorModel(10, 10, C, A, H, V, Vector3d::Zero(), kNavcamR); });
  expect_input_error([&] { CahvorModel(10, 10, C, A, H, V, Vector3d(0, 0, 2), kNavcamR); });
  expect_input_error([&] { CahvorModel(10, 10, C, A, H, V, -A, kNavcamR); });
  expect_input_error([&] { CahvorModel(10, 10, C, A, H, V, A, Vector3d(-1.0, 0, 0)); });
  expect_input_error([&] { CahvorModel(10, 10, C, A, H, V, A, Vector3d(0, std::nan(""), 0)); });
  expect_input_error([&] { CahvorModel(10, 10, C, Vector3d::Zero(), H, V, A, kNavcamR); });
}

// -------------------------------------------------------------------- OpenCV equivalent

TEST(CahvorOpenCv, OEqualsAIsExactlyOpenCvsRadialModel) {
  for (const Vector3d& R : {kNavcamR, kStrongR, Vector3d(0.05, 0.1, -0.02)}) {
    SCOPED_TRACE(R.transpose());
    const CahvorModel m = make_cahvor(R, 0.0, 700);
    const auto eq = pinhole_from_cahvor(m);
    const double k = 1.0 + R.x();
    EXPECT_NEAR(eq.pinhole.fx(), m.hs() * k, 1e-9);
    EXPECT_NEAR(eq.pinhole.distortion()[0], R.y() / k, 1e-15);
    EXPECT_NEAR(eq.pinhole.distortion()[1], R.z() / k, 1e-15);
    // Points over the field, in the optical frame, through cv::projectPoints.
    std::vector<cv::Point3d> object;
    std::vector<Vector3d> frame_points;
    for (const Vector2d& px : pixel_grid(m.width(), m.height(), 15)) {
      const Vector3d r = m.ray(px) * 3.0;
      object.emplace_back(r.x(), r.y(), r.z());
      frame_points.push_back(eq.T_frame_camera * r);
    }
    const cv::Mat K = (cv::Mat_<double>(3, 3) << eq.pinhole.fx(), 0, eq.pinhole.cx(), 0,
                       eq.pinhole.fy(), eq.pinhole.cy(), 0, 0, 1);
    std::vector<cv::Point2d> image;
    cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                      cv::Mat(eq.pinhole.distortion()), image);
    double worst = 0.0;
    for (std::size_t i = 0; i < object.size(); ++i) {
      Vector2d px;
      ASSERT_TRUE(m.project_point(frame_points[i], px));
      worst = std::max(worst, (px - Vector2d(image[i].x, image[i].y)).norm());
    }
    std::cout << "[          ] CAHVOR (O = A) vs cv::projectPoints: " << worst << " px\n";
    EXPECT_LT(worst, 1e-9);
    // And back: the same CAHVOR from the pinhole (up to the r0 gauge: r0 = 0 there).
    const CahvorModel back = cahvor_from_pinhole(eq.pinhole, eq.T_frame_camera);
    for (std::size_t i = 0; i < frame_points.size(); i += 7) {
      Vector2d a, b;
      ASSERT_TRUE(m.project_point(frame_points[i], a));
      ASSERT_TRUE(back.project_point(frame_points[i], b));
      EXPECT_LT((a - b).norm(), 1e-9);
    }
  }
}

TEST(CahvorOpenCv, NoEquivalentWhenOIsNotA) {
  const CahvorModel m = make_cahvor(kNavcamR, 0.01);
  const InputError e = expect_input_error([&] { pinhole_from_cahvor(m); });
  EXPECT_NE(e.message().find("no exact OpenCV equivalent"), std::string::npos) << e.message();
  const PinholeModel tangential(640, 480, 500, 500, 320, 240, {-0.1, 0.01, 0.001, 0});
  expect_input_error([&] { cahvor_from_pinhole(tangential, Isometry3d::Identity()); });
}

// ------------------------------------------------------------------------- linearisation

TEST(CahvorLinearize, NoDistortionLinearisesExactly) {
  const CahvorModel m = make_cahvor(Vector3d::Zero(), 0.1);
  const auto fit = linearize_cahvor(m);
  EXPECT_EQ(fit.samples, 800);
  EXPECT_LT(fit.rms_px, 1e-8);
  EXPECT_LT((fit.cahv.C() - m.C()).norm(), 1e-9);
  LinearizeOptions o;
  o.method = LinearizeMethod::scale_focal;
  const auto simple = linearize_cahvor(m, o);
  EXPECT_LT(simple.max_px, 1e-9);
}

TEST(CahvorLinearize, FitBeatsScalingTheFocalLength) {
  const CahvorModel m = make_cahvor(kStrongR, 0.05, 500);
  const auto fit = linearize_cahvor(m);
  LinearizeOptions o;
  o.method = LinearizeMethod::scale_focal;
  const auto simple = linearize_cahvor(m, o);
  std::cout << "[          ] linearising a strong barrel (r1 -0.12, f 500 px): fit RMS "
            << fit.rms_px << " px (max " << fit.max_px << "), hs*(1+r0) RMS " << simple.rms_px
            << " px (max " << simple.max_px << ")\n";
  EXPECT_TRUE(fit.converged);
  EXPECT_LT(fit.rms_px, simple.rms_px);
  // The free fit moves C to absorb some distortion at the near depth; keep_centre holds it.
  EXPECT_NEAR(fit.centre_shift_m, (fit.cahv.C() - m.C()).norm(), 1e-15);
  o.method = LinearizeMethod::fit;
  o.keep_centre = true;
  const auto kept = linearize_cahvor(m, o);
  std::cout << "[          ] ... the free fit moves C by " << fit.centre_shift_m
            << " m; with C kept: RMS " << kept.rms_px << " px (max " << kept.max_px << ")\n";
  EXPECT_TRUE(kept.converged);
  EXPECT_EQ(kept.centre_shift_m, 0.0);
  EXPECT_LT(kept.rms_px, simple.rms_px);
  o.grid = 1;
  expect_input_error([&] { linearize_cahvor(m, o); });
}

}  // namespace
