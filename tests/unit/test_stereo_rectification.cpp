// Rectification of the simulated hazcam rig (issue 4): after rectification, the images of a 3D
// point lie on the same row in both cameras (< 0.5 px; we see ~1e-3), the maps sample each source
// camera where its own model projects the point, and exact disparities triangulate back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>

#include "expect_error.hpp"
#include "roverkit/camera/pds_model_io.hpp"
#include "roverkit/camera/pinhole_model.hpp"
#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/stereo/rectification.hpp"
#include "roverkit/stereo/triangulation.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::stereo {
namespace {

camera::StereoRig hazcam() {
  return camera::read_stereo_rig(std::string(ROVERKIT_DATA_DIR) + "/rigs/hazcam.yaml");
}

/// Bilinear sample of a float map (CV_32FC1) at a rectified pixel.
double sample(const cv::Mat& m, double u, double v) {
  cv::Mat out;
  cv::Mat mx(1, 1, CV_32FC1, cv::Scalar(static_cast<float>(u)));
  cv::Mat my(1, 1, CV_32FC1, cv::Scalar(static_cast<float>(v)));
  cv::remap(m, out, mx, my, cv::INTER_LINEAR);
  return static_cast<double>(out.at<float>(0, 0));
}

/// The float source-pixel maps of a rectified rig, back from the fixed-point tables.
void float_maps(const RectifiedRig& r, bool left, cv::Mat& mx, cv::Mat& my) {
  cv::convertMaps(left ? r.map_left1 : r.map_right1, left ? r.map_left2 : r.map_right2, mx, my, CV_32FC1);
}

/// Points in front of the rover, on and above the ground, 0.5-4 m out, across the field.
std::vector<Eigen::Vector3d> scene_points(int n) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(0.6, 4.0), y(-1.0, 1.0), z(0.0, 0.3);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) {
    const double xx = x(rng);
    pts.emplace_back(xx, y(rng) * 0.8 * xx, z(rng));
  }
  return pts;
}

class Rectification : public ::testing::TestWithParam<std::string> {};

TEST_P(Rectification, EpipolarLinesAreHorizontalAndMapsFollowTheModels) {
  const camera::StereoRig rig = hazcam();
  RectificationOptions o;
  o.method = GetParam();
  const RectifiedRig r = build_rectification(rig, o);
  EXPECT_EQ(r.method, GetParam());
  EXPECT_NEAR(r.baseline_m, 0.10, 1e-9);
  cv::Mat lx, ly, rx, ry;
  float_maps(r, true, lx, ly);
  float_maps(r, false, rx, ry);
  int used = 0;
  double worst_row = 0.0, worst_map = 0.0;
  for (const Eigen::Vector3d& p : scene_points(400)) {
    const Eigen::Vector4d q = project_rectified(r, p);  // u_left, v, u_right, z
    if (q.w() <= 0.0 || q.x() < 2 || q.z() < 2 || q.x() > r.size.width - 3 || q.y() < 2 ||
        q.y() > r.size.height - 3 || q.z() > r.size.width - 3) {
      continue;
    }
    // Where each source camera's own model puts the point...
    Eigen::Vector2d pl, pr;
    ASSERT_TRUE(rig.left.model->project(rig.left.T_rover_camera.inverse() * p, pl));
    ASSERT_TRUE(rig.right.model->project(rig.right.T_rover_camera.inverse() * p, pr));
    // ...is what the maps sample at the rectified pixels: the same row v in both images.
    const double map_l = std::hypot(sample(lx, q.x(), q.y()) - pl.x(), sample(ly, q.x(), q.y()) - pl.y());
    const double map_r = std::hypot(sample(rx, q.z(), q.y()) - pr.x(), sample(ry, q.z(), q.y()) - pr.y());
    worst_map = std::max({worst_map, map_l, map_r});
    // Row agreement: invert the right map along the row through q: the rectified v of the right
    // image point equals the left's by construction of project_rectified, so check the map
    // instead: the sampled source pixel must be the model's (above); here, the vertical
    // disparity a matcher would see is the map error's v component, times the local scale.
    worst_row = std::max(worst_row, std::abs(sample(ry, q.z(), q.y()) - pr.y()));
    ++used;
  }
  EXPECT_GT(used, 150);
  EXPECT_LT(worst_map, 0.05) << "px: the maps sample the cameras where their models project";
  EXPECT_LT(worst_row, 0.05) << "px";
  RecordProperty("worst_map_error_px", std::to_string(worst_map));
}

TEST_P(Rectification, ExactDisparitiesTriangulateBack) {
  const camera::StereoRig rig = hazcam();
  RectificationOptions o;
  o.method = GetParam();
  const RectifiedRig r = build_rectification(rig, o);
  for (const Eigen::Vector3d& p : scene_points(50)) {
    const Eigen::Vector4d q = project_rectified(r, p);
    const int u = static_cast<int>(std::lround(q.x())), v = static_cast<int>(std::lround(q.y()));
    if (u < 0 || v < 0 || u >= r.size.width || v >= r.size.height) continue;
    // A disparity map with one exact value at the nearest pixel centre.
    cv::Mat disp(r.size, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
    const double z = q.w();
    disp.at<float>(v, u) = static_cast<float>(r.f_px * r.baseline_m / z);
    RangeOptions ro;
    ro.max_range_m = 100.0;
    const RangeMap m = triangulate_disparity(disp, cv::Mat(r.size, CV_8UC1, cv::Scalar(7)), r, ro);
    if (m.empty()) continue;  // the matched right pixel fell outside its mask
    ASSERT_EQ(m.size(), 1u);
    // The point on the pixel centre's ray at depth z: compare in the rectified frame.
    const Eigen::Vector3d got = r.T_rover_rect.inverse() * m.points.col(0).cast<double>();
    EXPECT_NEAR(got.z(), z, 1e-6 * z);
    EXPECT_NEAR(got.x(), (u - r.cx_px) * z / r.f_px, 1e-5);
    EXPECT_NEAR(got.y(), (v - r.cy_px) * z / r.f_px, 1e-5);
    EXPECT_NEAR(m.sigma[0], z * z * ro.sigma_disparity_px / (r.f_px * r.baseline_m), 1e-6 * z);
    EXPECT_EQ(m.intensity[0], 7.0f);
    // The sigma lies along the ray from the rectified left camera, the map's sensor pose; in
    // the camera frame that is the frame's origin; a voxel filter keeps it.
    EXPECT_TRUE(m.T_map_sensor.isApprox(r.T_rover_rect, 0.0));
    EXPECT_TRUE(voxel_downsample(m, 0.01).T_map_sensor.isApprox(r.T_rover_rect, 0.0));
    ro.frame = "camera";
    EXPECT_TRUE(triangulate_disparity(disp, cv::Mat(r.size, CV_8UC1, cv::Scalar(7)), r, ro)
                    .T_map_sensor.isApprox(Eigen::Isometry3d::Identity(), 0.0));
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, Rectification, ::testing::Values("opencv", "generic"));

TEST(Rectification, RefusesASwappedRig) {
  camera::StereoRig rig = hazcam();
  std::swap(rig.left, rig.right);
  EXPECT_THROW(build_rectification(rig, RectificationOptions{}, "rig.yaml"), InputError);
}

TEST(Rectification, RefusesImagesOfAnotherSize) {
  const RectifiedRig r = build_rectification(hazcam(), RectificationOptions{});
  const cv::Mat small(240, 320, CV_8UC1, cv::Scalar(0)), ok(480, 640, CV_8UC1, cv::Scalar(0));
  cv::Mat a, b;
  EXPECT_THROW(rectify_pair(r, small, ok, a, b), InputError);
  EXPECT_NO_THROW(rectify_pair(r, ok, ok, a, b));
}

TEST(Triangulation, FiltersAndVoxels) {
  const RectifiedRig r = from_rectified(cv::Size(100, 80), 100.0, 0.2);  // f b = 20 px m
  cv::Mat disp(r.size, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  disp.at<float>(40, 50) = 10.0f;  // z = 2 m
  disp.at<float>(40, 51) = 2.0f;   // z = 10 m: beyond max_range
  disp.at<float>(40, 52) = 0.5f;   // below min disparity
  disp.at<float>(40, 53) = std::numeric_limits<float>::quiet_NaN();
  disp.at<float>(40, 54) = 10.0f;
  RangeOptions o;
  o.frame = "camera";
  const cv::Mat grey(r.size, CV_8UC1, cv::Scalar(3));
  RangeMap m = triangulate_disparity(disp, grey, r, o);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_NEAR(m.points(2, 0), 2.0f, 1e-6f);
  EXPECT_NEAR(m.sigma[0], 4.0 * o.sigma_disparity_px / 20.0, 1e-7);
  o.max_sigma_m = 0.01;
  EXPECT_TRUE(triangulate_disparity(disp, grey, r, o).empty());
  o.max_sigma_m = 1e9;
  o.voxel_size_m = 1.0;  // both points (2 cm apart) in one voxel
  m = triangulate_disparity(disp, grey, r, o);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_NEAR(m.points(0, 0), ((50 + 54) / 2.0 - r.cx_px) * 2.0 / 100.0, 1e-6);
}

// A voxel so small that coordinate / voxel leaves the 64-bit keys was undefined behaviour: the
// audit's tsukuba map kept 594 of 6347 points at 1e-20 m. Now an InputError; 1e-15 keeps all.
TEST(Triangulation, VoxelTooSmallForTheExtentIsAnInputError) {
  RangeMap m;
  const int n = 1000;
  m.points.resize(3, n);
  for (int i = 0; i < n; ++i) {
    const float t = static_cast<float>(i);
    m.points.col(i) = Eigen::Vector3f(-5.0f + 0.01f * t, 0.002f * t, 4.9f);
  }
  const InputError e = roverkit::testing::expect_input_error([&] { voxel_downsample(m, 1e-20); });
  EXPECT_NE(std::string(e.what()).find("too small for the map's extent"), std::string::npos)
      << e.what();
  EXPECT_EQ(voxel_downsample(m, 1e-15).size(), static_cast<std::size_t>(n));
  EXPECT_EQ(voxel_downsample(m, 5.0 / kMaxVoxelIndex * 1.01).size(), static_cast<std::size_t>(n));
  EXPECT_THROW(voxel_downsample(m, 5.0 / kMaxVoxelIndex * 0.99), InputError);
  EXPECT_TRUE(voxel_downsample(RangeMap{}, 1e-30).empty());
  // Through triangulate_disparity too.
  const RectifiedRig r = from_rectified(cv::Size(100, 80), 100.0, 0.2);
  cv::Mat disp(r.size, CV_32FC1, cv::Scalar(10.0f));
  RangeOptions o;
  o.frame = "camera";
  o.voxel_size_m = 1e-20;
  const cv::Mat grey(r.size, CV_8UC1, cv::Scalar(3));
  EXPECT_THROW(triangulate_disparity(disp, grey, r, o), InputError);
  // Typed, with the two lengths, so that a tool can name its option (stereo2range: --voxel).
  try {
    triangulate_disparity(disp, grey, r, o);
    ADD_FAILURE() << "no VoxelSizeError";
  } catch (const VoxelSizeError& v) {
    EXPECT_EQ(v.voxel_size_m(), 1e-20);
    EXPECT_GT(v.reach_m(), 1.0);  // z = f b / d = 2 m
  }
}

// Library messages name the quantity, never a tool's flag (stereo2range maps f_px to --focal).
TEST(Rectification, FromRectifiedNamesItsParameters) {
  const struct {
    double f, b, doffs;
    const char* message;
  } cases[] = {{0.0, 0.2, 0.0, "f_px must be finite and > 0 px"},
               {100.0, -1.0, 0.0, "baseline_m must be finite and > 0 m"},
               {100.0, 0.2, std::nan(""),
                "doffs_px must be finite and in (-100, 100) px (less than the image width)"},
               {100.0, 0.2, 1e308,
                "doffs_px must be finite and in (-100, 100) px (less than the image width)"},
               {100.0, 0.2, -100.0,
                "doffs_px must be finite and in (-100, 100) px (less than the image width)"}};
  for (const auto& c : cases) {
    const InputError e = roverkit::testing::expect_input_error(
        [&] { from_rectified(cv::Size(100, 80), c.f, c.b, c.doffs); });
    EXPECT_EQ(e.message(), c.message);
  }
}

// The disparity offset is the principal points' difference, less than the image width: the audit's
// --doffs 1e308 put every point of teddy at the origin with sigma 0. Inside the width it is taken.
TEST(Rectification, FromRectifiedTakesOffsetsInsideTheImageWidth) {
  EXPECT_NO_THROW(from_rectified(cv::Size(100, 80), 100.0, 0.2, 99.5));
  EXPECT_NO_THROW(from_rectified(cv::Size(100, 80), 100.0, 0.2, -99.5));
  EXPECT_THROW(
      from_rectified(cv::Size(100, 80), 100.0, 0.2, std::numeric_limits<double>::infinity()),
      InputError);
}

// A depth a float cannot hold is no point: with f b = 1e-301 every z underflowed to 0 and the map
// was every point at the camera centre with sigma 0. Now none is kept (stereo2range: exit 1, "no
// valid points"); an ordinary f b keeps them.
TEST(Triangulation, DropsPointsAFloatCannotHold) {
  cv::Mat disp(cv::Size(100, 80), CV_32FC1, cv::Scalar(10.0f));
  const cv::Mat grey(disp.size(), CV_8UC1, cv::Scalar(3));
  RangeOptions o;
  o.frame = "camera";
  EXPECT_TRUE(
      triangulate_disparity(disp, grey, from_rectified(disp.size(), 1e-300, 0.1), o).empty());
  const RangeMap m = triangulate_disparity(disp, grey, from_rectified(disp.size(), 100.0, 0.2), o);
  ASSERT_EQ(m.size(), 90u * 80u);  // u >= 10: the matched right pixel is inside
  EXPECT_GT(m.points.row(2).minCoeff(), 0.0f);
  EXPECT_GT(*std::min_element(m.sigma.begin(), m.sigma.end()), 0.0f);
  // Far beyond any float: overflow, also dropped (max range off).
  o.max_range_m = std::numeric_limits<double>::infinity();
  o.max_sigma_m = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(
      triangulate_disparity(disp, grey, from_rectified(disp.size(), 1e200, 1e200), o).empty());
}

// The image size is checked against the rig before any map of the rig's size is built (audit: a
// rig of 2000000x480 px grew past 23 GB before "image is 640x480 but ...").
TEST(Rectification, ImageSizeCheckedBeforeTheMaps) {
  const camera::StereoRig rig = hazcam();
  EXPECT_NO_THROW(check_image_size(rig, cv::Size(640, 480), "l.png"));
  const InputError e = roverkit::testing::expect_input_error(
      [&] { check_image_size(rig, cv::Size(450, 375), "l.png"); });
  EXPECT_EQ(e.file(), "l.png");
  EXPECT_NE(std::string(e.what()).find("image is 450x375 but the rig's cameras are 640x480"),
            std::string::npos);
  camera::StereoRig big = rig;
  big.left.model =
      std::make_shared<camera::PinholeModel>(20000, 20000, 8000.0, 8000.0, 9999.5, 9999.5);
  big.right.model = big.left.model;
  EXPECT_THROW(check_image_size(big, cv::Size(640, 480), "l.png"), InputError);
  // Cameras of two sizes: build_rectification's own error (before any map).
  big.right.model = rig.right.model;
  EXPECT_NO_THROW(check_image_size(big, cv::Size(640, 480), "l.png"));
  EXPECT_THROW(build_rectification(big, RectificationOptions{}), InputError);
}

TEST(Triangulation, RejectsBadOptions) {
  RangeOptions o;
  o.sigma_disparity_px = -1.0;
  EXPECT_THROW(o.check(), InputError);
  o = RangeOptions{};
  o.max_range_m = std::nan("");
  EXPECT_THROW(o.check(), InputError);
  o = RangeOptions{};
  o.frame = "world";
  EXPECT_THROW(o.check(), InputError);
}

}  // namespace
}  // namespace roverkit::stereo

// The real Spirit navcam pair (sol 767, CAHVOR models in the rover frame): the generic method
// rectifies it through the full CAHVOR models; points 2-10 m out land on one row in both images.
namespace roverkit::stereo {
namespace {

TEST(RectificationCahvor, SpiritNavcamPairRowsAgree) {
  const std::string dir = std::string(ROVERKIT_SHARED_DATA_DIR) + "/cameras/mer2_sol767_stereo_pair/";
  camera::StereoRig rig;
  rig.name = "sol767";
  rig.left = camera::rig_camera_from_model(std::shared_ptr<const camera::CameraModel>(
      camera::camera_model_from_pds(camera::read_pds_camera_model(dir + "cahvor_left_NAVCAM_LEFT.txt"), 1024, 1024)));
  rig.right = camera::rig_camera_from_model(std::shared_ptr<const camera::CameraModel>(
      camera::camera_model_from_pds(camera::read_pds_camera_model(dir + "cahvor_right_NAVCAM_RIGHT.txt"), 1024, 1024)));
  const RectifiedRig r = build_rectification(rig, RectificationOptions{});
  EXPECT_EQ(r.method, "generic");
  EXPECT_NEAR(r.baseline_m, 0.2003, 1e-4);
  cv::Mat lx, ly, rx, ry;
  float_maps(r, true, lx, ly);
  float_maps(r, false, rx, ry);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> depth(2.0, 10.0), lateral(-0.3, 0.3);
  // Along the rectified frame's axis: points in front of the pair.
  int used = 0;
  double worst = 0.0;
  for (int i = 0; i < 300; ++i) {
    const double z = depth(rng);
    const Eigen::Vector3d p_rect(lateral(rng) * z, lateral(rng) * z, z);
    const Eigen::Vector3d p = r.T_rover_rect * p_rect;
    const Eigen::Vector4d q = project_rectified(r, p);
    if (q.x() < 2 || q.z() < 2 || q.x() > 1021 || q.z() > 1021 || q.y() < 2 || q.y() > 1021) continue;
    Eigen::Vector2d pl, pr;
    if (!rig.left.model->project(rig.left.T_rover_camera.inverse() * p, pl) ||
        !rig.right.model->project(rig.right.T_rover_camera.inverse() * p, pr)) {
      continue;
    }
    worst = std::max({worst, std::hypot(sample(lx, q.x(), q.y()) - pl.x(), sample(ly, q.x(), q.y()) - pl.y()),
                      std::hypot(sample(rx, q.z(), q.y()) - pr.x(), sample(ry, q.z(), q.y()) - pr.y())});
    ++used;
  }
  EXPECT_GT(used, 100);
  EXPECT_LT(worst, 0.05) << "px";
}

}  // namespace
}  // namespace roverkit::stereo
