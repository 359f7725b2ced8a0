// The stereo rig (camera/stereo_rig.hpp): the default hazcam pair of data/rigs/hazcam.yaml, and
// the rig YAML's round trip and error reporting.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/camera/cahv_model.hpp"
#include "roverkit/camera/cahvor_model.hpp"
#include "roverkit/camera/pds_model_io.hpp"
#include "roverkit/camera/pinhole_model.hpp"
#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/camera/stereo_triangulation.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit_test_config.hpp"
#include "temp_dir.hpp"

namespace {

using roverkit::InputError;
using roverkit::rad_to_deg;
using roverkit::camera::CameraModel;
using roverkit::camera::format_stereo_rig;
using roverkit::camera::parse_stereo_rig;
using roverkit::camera::PinholeModel;
using roverkit::camera::read_stereo_rig;
using roverkit::camera::RigCamera;
using roverkit::camera::StereoRig;
using roverkit::camera::write_stereo_rig;
using roverkit::testing::expect_input_error;
using roverkit::testing::TempDir;

const std::string kHazcam = std::string(ROVERKIT_DATA_DIR) + "/rigs/hazcam.yaml";

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return rad_to_deg(std::atan2(a.cross(b).norm(), a.dot(b)));
}

const PinholeModel& pinhole(const RigCamera& c) {
  const auto* p = dynamic_cast<const PinholeModel*>(c.model.get());
  if (p == nullptr) throw std::runtime_error("not a pinhole model");
  return *p;
}

// Bitwise equality of doubles (distinguishes -0 from 0; NaN never occurs here).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_identical(const RigCamera& a, const RigCamera& b) {
  const PinholeModel& pa = pinhole(a);
  const PinholeModel& pb = pinhole(b);
  EXPECT_EQ(pa.width(), pb.width());
  EXPECT_EQ(pa.height(), pb.height());
  EXPECT_TRUE(same_bits(pa.fx(), pb.fx()));
  EXPECT_TRUE(same_bits(pa.fy(), pb.fy()));
  EXPECT_TRUE(same_bits(pa.cx(), pb.cx()));
  EXPECT_TRUE(same_bits(pa.cy(), pb.cy()));
  ASSERT_EQ(pa.distortion().size(), pb.distortion().size());
  for (std::size_t i = 0; i < pa.distortion().size(); ++i) {
    EXPECT_TRUE(same_bits(pa.distortion()[i], pb.distortion()[i])) << "coefficient " << i;
  }
  const Eigen::Matrix4d ma = a.T_rover_camera.matrix();
  const Eigen::Matrix4d mb = b.T_rover_camera.matrix();
  for (int i = 0; i < 16; ++i) {
    EXPECT_TRUE(same_bits(ma(i / 4, i % 4), mb(i / 4, i % 4))) << "T entry " << i;
  }
}

// A rig with awkward numbers: an arbitrary rotation, long mantissas, -0, 8 and 4 coefficients.
StereoRig awkward_rig() {
  StereoRig rig;
  rig.name = "bench-pair";
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7123456789012345, Eigen::Vector3d(0.3, -0.5, 0.8).normalized())
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.1 + 0.2, -1.0 / 3.0, 1e-17);
  rig.left.model = std::make_shared<PinholeModel>(
      1280, 960, 1000.0 / 3.0, 1001.0 / 3.0, 639.123456789, 480.0 / 7.0,
      std::vector<double>{0.3, -0.05, 0.001, -0.0005, 0.01, 0.45, 0.02, -0.0});
  rig.left.T_rover_camera = T;
  T.translation().x() += 0.12;
  rig.right.model = std::make_shared<PinholeModel>(1280, 960, 333.0, 333.5, 640.5, 479.5,
                                                   std::vector<double>{1e-300, -2.5e-7, 0, 0});
  rig.right.T_rover_camera = T;
  return rig;
}

// ------------------------------------------------------------------------- the hazcam file

TEST(HazcamRig, ReadsAsAPinholePair) {
  const StereoRig rig = read_stereo_rig(kHazcam);
  EXPECT_EQ(rig.name, "hazcam");
  for (const RigCamera* c : {&rig.left, &rig.right}) {
    ASSERT_TRUE(c->model);
    EXPECT_EQ(c->model->kind(), "pinhole");
    EXPECT_EQ(c->model->width(), 640);
    EXPECT_EQ(c->model->height(), 480);
    EXPECT_EQ(pinhole(*c).distortion().size(), 5u);
  }
  EXPECT_EQ(pinhole(rig.left).fx(), 260.0);
  EXPECT_EQ(pinhole(rig.left).cx(), 319.5);
  EXPECT_EQ(pinhole(rig.left).distortion()[0], -0.12);
  // The pair is not ideal: the right camera's intrinsics differ.
  EXPECT_NE(pinhole(rig.right).fx(), pinhole(rig.left).fx());
  EXPECT_NE(pinhole(rig.right).cx(), pinhole(rig.left).cx());
  EXPECT_NE(pinhole(rig.right).cy(), pinhole(rig.left).cy());
}

TEST(HazcamRig, HasAboutA120DegreeFieldOfView) {
  const StereoRig rig = read_stereo_rig(kHazcam);
  for (const RigCamera* c : {&rig.left, &rig.right}) {
    const PinholeModel& m = pinhole(*c);
    // The outer edges of the border pixels, through the principal point's row and column.
    const double hfov = angle_deg(m.ray({-0.5, m.cy()}), m.ray({m.width() - 0.5, m.cy()}));
    const double vfov = angle_deg(m.ray({m.cx(), -0.5}), m.ray({m.cx(), m.height() - 0.5}));
    const double dfov = angle_deg(m.ray({-0.5, -0.5}), m.ray({m.width() - 0.5, m.height() - 0.5}));
    std::cout << "[          ] hazcam " << (c == &rig.left ? "left" : "right") << ": HFOV " << hfov
              << " deg, VFOV " << vfov << " deg, diagonal " << dfov << " deg, r_max " << m.r_max()
              << "\n";
    EXPECT_GE(hfov, 110.0);
    EXPECT_LE(hfov, 130.0);
    EXPECT_GT(vfov, 80.0);
    EXPECT_LT(vfov, hfov);
    // Strong barrel distortion: an undistorted pinhole with this fx would see far less.
    EXPECT_GT(hfov, 2 * rad_to_deg(std::atan(320.0 / m.fx())) + 10.0);
    // Monotonic at every radius, so the whole image, corners included, is in the valid field.
    EXPECT_EQ(m.r_max(), PinholeModel::kRMaxCap);
  }
}

TEST(HazcamRig, GeometryOnTheRover) {
  const StereoRig rig = read_stereo_rig(kHazcam);
  EXPECT_NEAR(rig.baseline_m(), 0.10, 1e-15);
  EXPECT_TRUE(
      rig.left.T_rover_camera.translation().isApprox(Eigen::Vector3d(0.22, 0.05, 0.20), 1e-15));
  EXPECT_TRUE(
      rig.right.T_rover_camera.translation().isApprox(Eigen::Vector3d(0.22, -0.05, 0.20), 1e-15));
  for (const RigCamera* c : {&rig.left, &rig.right}) {
    const Eigen::Matrix3d R = c->T_rover_camera.linear();
    EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
    const Eigen::Vector3d axis = R.col(2);                       // optical axis in the rover frame
    const Eigen::Vector3d right = R.col(0);                      // image right
    const Eigen::Vector3d down = R.col(1);                       // image down
    EXPECT_GT(axis.x(), 0.0);                                    // forward
    EXPECT_NEAR(axis.y(), 0.0, 1e-15);                           // straight ahead, no toe-in
    EXPECT_NEAR(rad_to_deg(std::asin(-axis.z())), 35.0, 1e-12);  // below the horizontal
    EXPECT_TRUE(right.isApprox(Eigen::Vector3d(0, -1, 0), 1e-15));  // the rover's right
    EXPECT_LT(down.z(), 0.0);                                       // image down points down
  }
  // The right camera sits on the left camera's +x (OpenCV's stereo convention).
  const Eigen::Isometry3d T_lr = rig.T_left_right();
  EXPECT_TRUE(T_lr.translation().isApprox(Eigen::Vector3d(0.10, 0, 0), 1e-14))
      << T_lr.translation();
  EXPECT_TRUE(T_lr.linear().isIdentity(1e-15));
}

TEST(HazcamRig, SeesTheGroundAheadInBothImages) {
  const StereoRig rig = read_stereo_rig(kHazcam);
  // Ground points ahead of the rover: 1 m ahead on the centre line, and the near ground
  // just in front of the bumper.
  for (const Eigen::Vector3d& p_rover :
       {Eigen::Vector3d(1.0, 0, 0), Eigen::Vector3d(0.5, 0.2, 0), Eigen::Vector3d(0.4, -0.1, 0)}) {
    SCOPED_TRACE(p_rover.transpose());
    Eigen::Vector2d left_px, right_px;
    ASSERT_TRUE(rig.left.model->project(rig.left.T_rover_camera.inverse() * p_rover, left_px));
    ASSERT_TRUE(rig.right.model->project(rig.right.T_rover_camera.inverse() * p_rover, right_px));
    EXPECT_TRUE(rig.left.model->in_image(left_px)) << left_px.transpose();
    EXPECT_TRUE(rig.right.model->in_image(right_px)) << right_px.transpose();
    // A point straight ahead appears further left in the right image (positive disparity).
    EXPECT_GT(left_px.x() - right_px.x(), 0.0);
  }
  // The point 1 m ahead is above the image centre (the camera looks 35 deg down, the point is
  // only atan(0.2 / 0.78) = 14 deg down).
  Eigen::Vector2d px;
  ASSERT_TRUE(
      rig.left.model->project(rig.left.T_rover_camera.inverse() * Eigen::Vector3d(1, 0, 0), px));
  EXPECT_LT(px.y(), 239.5);
  // The horizon straight ahead is in the image too (VFOV/2 > 35 deg), the sky far above is not.
  ASSERT_TRUE(rig.left.model->project(
      rig.left.T_rover_camera.inverse() * Eigen::Vector3d(100, 0, 0.2), px));
  EXPECT_TRUE(rig.left.model->in_image(px));
  const bool projects =
      rig.left.model->project(rig.left.T_rover_camera.inverse() * Eigen::Vector3d(1, 0, 2.0), px);
  EXPECT_FALSE(projects && rig.left.model->in_image(px));
}

// ------------------------------------------------------------------------------ round trips

TEST(StereoRigYaml, WriteReadRoundTripIsBitIdentical) {
  TempDir dir;
  for (const StereoRig& rig : {read_stereo_rig(kHazcam), awkward_rig()}) {
    SCOPED_TRACE(rig.name);
    const auto path = (dir / (rig.name + ".yaml")).string();
    write_stereo_rig(rig, path);
    const StereoRig back = read_stereo_rig(path);
    EXPECT_EQ(back.name, rig.name);
    expect_identical(rig.left, back.left);
    expect_identical(rig.right, back.right);
    // Written again, the same bytes.
    EXPECT_EQ(format_stereo_rig(back), roverkit::testing::read_file(path));
  }
  // Atomic writes leave nothing but the targets.
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"bench-pair.yaml", "hazcam.yaml"}));
}

TEST(StereoRigYaml, FormatIsStable) {
  StereoRig rig;
  rig.name = "tiny";
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.1, 0.05, 0.2);
  rig.left = {std::make_shared<PinholeModel>(64, 48, 50, 50, 31.5, 23.5,
                                             std::vector<double>{-0.1, 0.01, 0, 0, 0}),
              T};
  T.translation().y() = -0.05;
  rig.right = {std::make_shared<PinholeModel>(64, 48, 50.5, 50, 32, 23.5), T};
  const std::string expected =
      "# stereo rig (design.md \"Files\"): per camera the model, the image size [px],\n"
      "# K (row-major 3x3 [px]), distortion (OpenCV order k1 k2 p1 p2 [k3 [k4 k5 k6]]) and\n"
      "# T_rover_camera (row-major 4x4, camera optical frame -> rover frame [m])\n"
      "name: tiny\n"
      "left:\n"
      "  model: pinhole\n"
      "  width: 64\n"
      "  height: 48\n"
      "  K: [50, 0, 31.5, 0, 50, 23.5, 0, 0, 1]\n"
      "  distortion: [-0.1, 0.01, 0, 0, 0]\n"
      "  T_rover_camera: [1, 0, 0, 0.1, 0, 1, 0, 0.05, 0, 0, 1, 0.2, 0, 0, 0, 1]\n"
      "right:\n"
      "  model: pinhole\n"
      "  width: 64\n"
      "  height: 48\n"
      "  K: [50.5, 0, 32, 0, 50, 23.5, 0, 0, 1]\n"
      "  distortion: []\n"
      "  T_rover_camera: [1, 0, 0, 0.1, 0, 1, 0, -0.05, 0, 0, 1, 0.2, 0, 0, 0, 1]\n";
  EXPECT_EQ(format_stereo_rig(rig), expected);
  EXPECT_EQ(format_stereo_rig(parse_stereo_rig(expected, "tiny.yaml")), expected);
  const StereoRig hazcam = read_stereo_rig(kHazcam);
  EXPECT_EQ(format_stereo_rig(parse_stereo_rig(format_stereo_rig(hazcam), "x")),
            format_stereo_rig(hazcam));
}

TEST(StereoRigYaml, NearlyOrthonormalRotationIsMadeExact) {
  // Six-digit rotation entries (1e-7 off orthonormal) are accepted and replaced by the nearest
  // rotation.
  std::string text = roverkit::testing::read_file(kHazcam);
  const std::string exact = "0, -0.573576436351046, 0.8191520442889918, 0.22,";
  const std::string rounded = "0, -0.573576, 0.819152, 0.22,";
  const std::size_t at = text.find(exact);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, exact.size(), rounded);
  const StereoRig rig = parse_stereo_rig(text, "rounded.yaml");
  const Eigen::Matrix3d R = rig.left.T_rover_camera.linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((R - read_stereo_rig(kHazcam).left.T_rover_camera.linear()).cwiseAbs().maxCoeff(),
            1e-6);
}

// ---------------------------------------------------------------------------------- errors

// A valid rig, one line per entry (so each test knows the line numbers).
std::vector<std::string> valid_lines() {
  return {
      "name: test",                                                                  // 1
      "left:",                                                                       // 2
      "  model: pinhole",                                                            // 3
      "  width: 640",                                                                // 4
      "  height: 480",                                                               // 5
      "  K: [260, 0, 319.5, 0, 260, 239.5, 0, 0, 1]",                                // 6
      "  distortion: [-0.12, 0.008, 0, 0, 0]",                                       // 7
      "  T_rover_camera: [1, 0, 0, 0.2, 0, 1, 0, 0.05, 0, 0, 1, 0.2, 0, 0, 0, 1]",   // 8
      "right:",                                                                      // 9
      "  model: pinhole",                                                            // 10
      "  width: 640",                                                                // 11
      "  height: 480",                                                               // 12
      "  K: [260, 0, 319.5, 0, 260, 239.5, 0, 0, 1]",                                // 13
      "  distortion: [-0.12, 0.008, 0, 0]",                                          // 14
      "  T_rover_camera: [1, 0, 0, 0.2, 0, 1, 0, -0.05, 0, 0, 1, 0.2, 0, 0, 0, 1]",  // 15
  };
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

TEST(StereoRigYaml, ValidLinesParse) {
  const StereoRig rig = parse_stereo_rig(join(valid_lines()), "rig.yaml");
  EXPECT_EQ(rig.name, "test");
  EXPECT_NEAR(rig.baseline_m(), 0.1, 1e-15);
  EXPECT_EQ(pinhole(rig.right).distortion().size(), 4u);
}

struct BadCase {
  const char* what;
  int line_index;           // 0-based line to replace, or -1 to append
  const char* replacement;  // nullptr deletes the line
  int expected_line;        // 1-based line in the error
  const char* message_part;
};

/// The rig text with one case's edit applied: a line replaced, deleted or appended.
std::string edited(std::vector<std::string> lines, const BadCase& c) {
  if (c.line_index < 0) {
    lines.emplace_back(c.replacement);
  } else if (c.replacement == nullptr) {
    lines.erase(lines.begin() + c.line_index);
  } else {
    lines[static_cast<std::size_t>(c.line_index)] = c.replacement;
  }
  return join(lines);
}

TEST(StereoRigYaml, BadInputsNameTheFileAndLine) {
  const BadCase cases[] = {
      {"unknown key", -1, "  focal_length: 260", 16, "unknown key 'right.focal_length'"},
      {"misspelled name", 0, "nmae: test", 1, "missing key 'name'"},
      {"missing K", 5, nullptr, 3, "missing key 'left.K'"},
      {"K with skew", 12, "  K: [260, 0.01, 319.5, 0, 260, 239.5, 0, 0, 1]", 13, "no skew"},
      {"K bottom row", 5, "  K: [260, 0, 319.5, 0, 260, 239.5, 0, 0, 2]", 6, "bottom row 0 0 1"},
      {"K negative focal length", 5, "  K: [-260, 0, 319.5, 0, 260, 239.5, 0, 0, 1]", 6,
       "focal lengths"},
      {"K with 8 numbers", 5, "  K: [260, 0, 319.5, 0, 260, 239.5, 0, 0]", 6, "expected 9 numbers"},
      {"distortion with 3 numbers", 6, "  distortion: [-0.12, 0.008, 0]", 7, "0, 4, 5 or 8"},
      {"missing distortion", 13, nullptr, 10, "missing key 'right.distortion'"},
      {"non-orthonormal rotation", 7,
       "  T_rover_camera: [1, 0.01, 0, 0.2, 0, 1, 0, 0.05, 0, 0, 1, 0.2, 0, 0, 0, 1]", 8,
       "not orthonormal"},
      {"reflection", 14,
       "  T_rover_camera: [-1, 0, 0, 0.2, 0, 1, 0, -0.05, 0, 0, 1, 0.2, 0, 0, 0, 1]", 15,
       "reflection"},
      {"bad last row", 7,
       "  T_rover_camera: [1, 0, 0, 0.2, 0, 1, 0, 0.05, 0, 0, 1, 0.2, 0, 0, 1, 1]", 8, "last row"},
      {"NaN value", 6, "  distortion: [-0.12, .nan, 0, 0, 0]", 7, "left.distortion"},
      {"NaN in T", 14,
       "  T_rover_camera: [1, 0, 0, .NaN, 0, 1, 0, -0.05, 0, 0, 1, 0.2, 0, 0, 0, 1]", 15,
       "right.T_rover_camera"},
      {"infinite cx", 5, "  K: [260, 0, .inf, 0, 260, 239.5, 0, 0, 1]", 6, "left.K"},
      {"negative width", 3, "  width: -640", 4, "'left.width' must be > 0"},
      {"zero height", 11, "  height: 0", 12, "'right.height' must be > 0"},
      {"fractional width", 3, "  width: 640.5", 4, "left.width"},
      {"unsupported model", 9, "  model: fisheye", 10,
       "unsupported camera model 'fisheye' (pinhole, cahv, cahvor)"},
      {"cahv with pinhole keys", 2, "  model: cahv", 3, "missing key 'left.C'"},
      {"missing model", 2, nullptr, 3, "missing key 'left.model'"},
      {"empty name", 0, "name: ''", 1, "'name' must not be empty"},
      {"syntax error", 5, "  K: [260, 0, 319.5", 0, "invalid YAML"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string text = edited(valid_lines(), c);
    const InputError e = expect_input_error([&] { parse_stereo_rig(text, "bad-rig.yaml"); });
    EXPECT_EQ(e.file(), "bad-rig.yaml");
    if (c.expected_line > 0) {
      EXPECT_EQ(e.line(), c.expected_line) << e.describe();
    } else {
      EXPECT_GT(e.line(), 0) << e.describe();
    }
    EXPECT_NE(e.message().find(c.message_part), std::string::npos) << e.describe();
  }
}

// Values that parse but are no camera (RigLimits): an InputError at their line, not a run that
// finds no points (audit: cx 99999, fx 1e308 or 1e-300, k1 1e10 gave "no valid points").
TEST(StereoRigYaml, ImplausibleCalibrationNamesTheLine) {
  const BadCase cases[] = {
      {"absurd width", 3, "  width: 2000000", 4, "'left.width' must be at most 32767 px"},
      {"principal point far outside", 5, "  K: [260, 0, 99999, 0, 260, 239.5, 0, 0, 1]", 6,
       "'left.K': cx = 99999 px is not near a 640x480 image"},
      {"principal point above the image", 12, "  K: [260, 0, 319.5, 0, 260, -500, 0, 0, 1]", 13,
       "'right.K': cy = -500 px is not near"},
      {"huge focal length", 5, "  K: [1e308, 0, 319.5, 0, 260, 239.5, 0, 0, 1]", 6,
       "'left.K': fx = 1e+308 px is not a plausible focal length for a 640x480 image"},
      {"tiny focal length", 5, "  K: [1e-300, 0, 319.5, 0, 260, 239.5, 0, 0, 1]", 6,
       "fx = 1e-300 px is not a plausible focal length"},
      {"tiny fy", 12, "  K: [260, 0, 319.5, 0, 1, 239.5, 0, 0, 1]", 13, "'right.K': fy = 1 px"},
      {"focal length of another image size", 3, "  width: 20000", 6,
       "fx = 260 px is not a plausible focal length for a 20000x480 image"},
      {"huge k1", 6, "  distortion: [1e10, 0.008, 0, 0, 0]", 7,
       "'left.distortion': k1 = 1e+10 is outside the plausible range [-1000, 1000]"},
      {"huge p2", 13, "  distortion: [-0.12, 0.008, 0, 2]", 14,
       "'right.distortion': p2 = 2 is outside the plausible range [-1, 1]"},
      {"no baseline", 14,
       "  T_rover_camera: [1, 0, 0, 0.2, 0, 1, 0, 0.05, 0, 0, 1, 0.2, 0, 0, 0, 1]", 15,
       "the baseline (the distance between the optical centres) is 0 m"},
      {"a kilometre baseline", 14,
       "  T_rover_camera: [1, 0, 0, 0.2, 0, 1, 0, -1000, 0, 0, 1, 0.2, 0, 0, 0, 1]", 15,
       "not a plausible stereo rig"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string text = edited(valid_lines(), c);
    const InputError e = expect_input_error([&] { parse_stereo_rig(text, "bad-rig.yaml"); });
    EXPECT_EQ(e.file(), "bad-rig.yaml");
    EXPECT_EQ(e.line(), c.expected_line) << e.describe();
    EXPECT_NE(e.message().find(c.message_part), std::string::npos) << e.describe();
  }
  // The limits themselves are plausible: 0.05 and 1000 times the larger side, half an image
  // beyond each edge.
  for (const char* k : {"  K: [32, 0, 319.5, 0, 640000, 239.5, 0, 0, 1]",
                        "  K: [260, 0, -320.5, 0, 260, 719.5, 0, 0, 1]"}) {
    SCOPED_TRACE(k);
    std::vector<std::string> lines = valid_lines();
    lines[5] = k;
    EXPECT_NO_THROW(parse_stereo_rig(join(lines), "edge.yaml"));
  }
}

// Every rig the project ships reads within the limits.
TEST(StereoRigYaml, ShippedRigsArePlausible) {
  const std::string data = ROVERKIT_DATA_DIR;
  for (const std::string& path :
       {data + "/rigs/hazcam.yaml", data + "/datasets/example-4/rig.yaml"}) {
    SCOPED_TRACE(path);
    EXPECT_NO_THROW(read_stereo_rig(path));
  }
}

TEST(StereoRigYaml, FileErrorsNameTheFile) {
  TempDir dir;
  const auto bad = dir.write("bad.yaml", join(valid_lines()) + "extra: 1\n");
  const InputError e = expect_input_error([&] { read_stereo_rig(bad.string()); });
  EXPECT_EQ(e.file(), bad.string());
  EXPECT_EQ(e.line(), 16);
  EXPECT_NE(e.message().find("unknown key 'extra'"), std::string::npos) << e.describe();
  const InputError missing =
      expect_input_error([&] { read_stereo_rig((dir / "none.yaml").string()); });
  EXPECT_NE(missing.describe().find("none.yaml"), std::string::npos) << missing.describe();
  const auto empty = dir.write("empty.yaml", "# nothing\n");
  expect_input_error([&] { read_stereo_rig(empty.string()); });
}

// --------------------------------------------------------------------- CAHV and CAHVOR rigs

using roverkit::camera::CahvModel;
using roverkit::camera::CahvorModel;
using roverkit::camera::rig_camera_from_model;

const std::string kPairDir =
    std::string(ROVERKIT_SHARED_DATA_DIR) + "/cameras/mer2_sol767_stereo_pair/";

std::shared_ptr<const CahvorModel> sol767(const std::string& side) {
  return std::make_shared<const CahvorModel>(roverkit::camera::cahvor_from_pds(
      roverkit::camera::read_pds_camera_model(kPairDir + "cahvor_" + side + ".txt"), 1024, 1024));
}

StereoRig sol767_rig() {
  StereoRig rig;
  rig.name = "spirit-navcam";
  rig.left = rig_camera_from_model(sol767("left_NAVCAM_LEFT"));
  rig.right = rig_camera_from_model(sol767("right_NAVCAM_RIGHT"));
  return rig;
}

std::string vec(const Eigen::Vector3d& v) {
  using roverkit::io::format_double;
  return "[" + format_double(v.x()) + ", " + format_double(v.y()) + ", " + format_double(v.z()) +
         "]";
}

// A CAHVOR left and a CAHV right camera, one key per line.
std::vector<std::string> cahv_lines() {
  const auto l = sol767("left_NAVCAM_LEFT");
  const auto r = sol767("right_NAVCAM_RIGHT");
  return {
      "name: navcam",         // 1
      "left:",                // 2
      "  model: cahvor",      // 3
      "  width: 1024",        // 4
      "  height: 1024",       // 5
      "  C: " + vec(l->C()),  // 6
      "  A: " + vec(l->A()),  // 7
      "  H: " + vec(l->H()),  // 8
      "  V: " + vec(l->V()),  // 9
      "  O: " + vec(l->O()),  // 10
      "  R: " + vec(l->R()),  // 11
      "right:",               // 12
      "  model: cahv",        // 13
      "  width: 1024",        // 14
      "  height: 1024",       // 15
      "  C: " + vec(r->C()),  // 16
      "  A: " + vec(r->A()),  // 17
      "  H: " + vec(r->H()),  // 18
      "  V: " + vec(r->V()),  // 19
  };
}

std::string pose_line(const Eigen::Isometry3d& T, int digits) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s.precision(digits);
  s << "  T_rover_camera: [";
  for (int i = 0; i < 16; ++i) s << (i ? ", " : "") << T.matrix()(i / 4, i % 4);
  s << "]";
  return s.str();
}

TEST(CahvRig, ReadsInTheRoverFrameAndDerivesTheCameraPose) {
  const StereoRig rig = parse_stereo_rig(join(cahv_lines()), "navcam.yaml");
  ASSERT_EQ(rig.left.model->kind(), "cahvor");
  ASSERT_EQ(rig.right.model->kind(), "cahv");
  const auto& l = dynamic_cast<const CahvorModel&>(*rig.left.model);
  const auto& r = dynamic_cast<const CahvModel&>(*rig.right.model);
  EXPECT_EQ(l.C(), sol767("left_NAVCAM_LEFT")->C());
  EXPECT_EQ(l.R(), sol767("left_NAVCAM_LEFT")->R());
  EXPECT_TRUE(rig.left.T_rover_camera.isApprox(l.T_frame_camera(), 0.0));
  EXPECT_TRUE(rig.right.T_rover_camera.isApprox(r.T_frame_camera(), 0.0));
  EXPECT_NEAR(rig.baseline_m(), 0.2003, 5e-5);
  // Generic code (CameraModel + T_rover_camera) sees the same pixels as the model's own API.
  const Eigen::Vector3d P_rover = 0.5 * (l.C() + r.C()) + 3.0 * l.A();
  Eigen::Vector2d generic, own;
  ASSERT_TRUE(rig.left.model->project(rig.left.T_rover_camera.inverse() * P_rover, generic));
  ASSERT_TRUE(l.project_point(P_rover, own));
  EXPECT_LT((generic - own).norm(), 1e-9);
  Eigen::Vector2d pr;
  ASSERT_TRUE(r.project_point(P_rover, pr));
  const auto t = roverkit::camera::triangulate(rig.left, own, rig.right, pr);
  ASSERT_TRUE(t.valid);
  EXPECT_LT((t.point - P_rover).norm(), 1e-9);
}

TEST(CahvRig, GivenPoseMustAgreeWithTheModel) {
  const StereoRig derived = parse_stereo_rig(join(cahv_lines()), "navcam.yaml");
  // The derived pose written with 7 digits: within 1 mm and 0.1 deg, accepted; the rig keeps the
  // model's own frame.
  std::vector<std::string> lines = cahv_lines();
  lines.insert(lines.begin() + 11, pose_line(derived.left.T_rover_camera, 7));
  const StereoRig rig = parse_stereo_rig(join(lines), "navcam.yaml");
  EXPECT_TRUE(rig.left.T_rover_camera.isApprox(derived.left.T_rover_camera, 0.0));
  // 2 mm off: an error at that line.
  Eigen::Isometry3d off = derived.left.T_rover_camera;
  off.translation().x() += 0.002;
  lines[11] = pose_line(off, 17);
  InputError e = expect_input_error([&] { parse_stereo_rig(join(lines), "navcam.yaml"); });
  EXPECT_EQ(e.line(), 12);
  EXPECT_NE(e.message().find("'left.T_rover_camera' disagrees with the cahvor model's own frame"),
            std::string::npos)
      << e.describe();
  // 0.2 deg off.
  off = derived.left.T_rover_camera;
  off.linear() =
      off.linear() *
      Eigen::AngleAxisd(roverkit::deg_to_rad(0.2), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  lines[11] = pose_line(off, 17);
  e = expect_input_error([&] { parse_stereo_rig(join(lines), "navcam.yaml"); });
  EXPECT_EQ(e.line(), 12);
  EXPECT_NE(e.message().find("0.2 deg"), std::string::npos) << e.describe();
}

TEST(CahvRig, WriteReadRoundTripIsBitIdentical) {
  TempDir dir;
  const StereoRig rig = sol767_rig();
  const auto path = (dir / "navcam.yaml").string();
  write_stereo_rig(rig, path);
  const std::string text = roverkit::testing::read_file(path);
  EXPECT_NE(text.find("model: cahvor"), std::string::npos);
  EXPECT_NE(text.find("# cahv, cahvor:"), std::string::npos);
  const StereoRig back = read_stereo_rig(path);
  for (const auto& [a, b] :
       {std::pair{&rig.left, &back.left}, std::pair{&rig.right, &back.right}}) {
    const auto& ma = dynamic_cast<const CahvorModel&>(*a->model);
    const auto& mb = dynamic_cast<const CahvorModel&>(*b->model);
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(same_bits(ma.C()(i), mb.C()(i)));
      EXPECT_TRUE(same_bits(ma.A()(i), mb.A()(i)));
      EXPECT_TRUE(same_bits(ma.H()(i), mb.H()(i)));
      EXPECT_TRUE(same_bits(ma.V()(i), mb.V()(i)));
      EXPECT_TRUE(same_bits(ma.O()(i), mb.O()(i)));
      EXPECT_TRUE(same_bits(ma.R()(i), mb.R()(i)));
    }
    EXPECT_EQ(ma.width(), mb.width());
    for (int i = 0; i < 16; ++i) {
      EXPECT_TRUE(same_bits(a->T_rover_camera.matrix()(i / 4, i % 4),
                            b->T_rover_camera.matrix()(i / 4, i % 4)));
    }
  }
  EXPECT_EQ(format_stereo_rig(back), text);
  // A CAHV camera whose pose was changed behind its model's back is not written.
  StereoRig bad = rig;
  bad.right.T_rover_camera.translation().z() += 0.01;
  EXPECT_THROW(format_stereo_rig(bad), roverkit::InternalError);
  // A pinhole rig keeps its three-line header (datasets written before CAHV read the same).
  EXPECT_EQ(format_stereo_rig(read_stereo_rig(kHazcam)).find("# cahv"), std::string::npos);
}

// CAHV(OR) intrinsics outside RigLimits, at the line of H or V.
TEST(CahvRig, ImplausibleIntrinsicsNameTheLine) {
  const auto l = sol767("left_NAVCAM_LEFT");
  const auto r = sol767("right_NAVCAM_RIGHT");
  struct Case {
    const char* what;
    int line_index;
    std::string replacement;
    const char* message_part;
  };
  const Case cases[] = {
      {"tiny hs", 7, "  H: " + vec(1e-3 * l->H()), "'left.H': hs = "},
      {"hc far outside", 7, "  H: " + vec(l->H() + 5000.0 * l->A()), "'left.H': hc = "},
      {"huge vs", 18, "  V: " + vec(1e4 * r->V()), "'right.V': vs = "},
      {"vc far outside", 18, "  V: " + vec(r->V() - 3000.0 * r->A()), "'right.V': vc = "},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    std::vector<std::string> lines = cahv_lines();
    lines[static_cast<std::size_t>(c.line_index)] = c.replacement;
    const InputError e = expect_input_error([&] { parse_stereo_rig(join(lines), "bad-rig.yaml"); });
    EXPECT_EQ(e.line(), c.line_index + 1) << e.describe();
    EXPECT_NE(e.message().find(c.message_part), std::string::npos) << e.describe();
  }
}

TEST(CahvRig, BadInputsNameTheFileAndLine) {
  const BadCase cases[] = {
      {"zero A", 6, "  A: [0, 0, 0]", 7, "'left.A' has zero length"},
      {"long A", 16, "  A: [0, 0, 1.1]", 17, "'right.A' must be a unit vector"},
      {"zero O", 9, "  O: [0, 0, 0]", 10, "'left.O' has zero length"},
      {"missing V", 18, nullptr, 13, "missing key 'right.V'"},
      {"missing O", 9, nullptr, 3, "missing key 'left.O'"},
      {"two numbers in R", 10, "  R: [0.01, 0.02]", 11, "expected 3 numbers"},
      {"O in a cahv", -1, "  O: [0, 0, 1]", 20, "unknown key 'right.O'"},
      {"K in a cahv", -1, "  K: [1, 0, 0, 0, 1, 0, 0, 0, 1]", 20, "unknown key 'right.K'"},
      {"NaN in H", 7, "  H: [1262.81, .nan, 185.71]", 8, "left.H"},
      {"H along A", 17, "  H: [0.311825, -0.875514, 0.369109]", 13, "parallel to A"},
      {"1 + r0 <= 0", 10, "  R: [-1, 0, 0]", 3, "1 + r0 > 0"},
      {"huge r0", 10, "  R: [1e6, 0, 0]", 11,
       "'left.R': r0 = 1e+06 is outside the plausible range"},
      {"huge r2", 10, "  R: [0.01, 0.02, -5000]", 11, "'left.R': r2 = -5000"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string text = edited(cahv_lines(), c);
    const InputError e = expect_input_error([&] { parse_stereo_rig(text, "bad-rig.yaml"); });
    EXPECT_EQ(e.file(), "bad-rig.yaml");
    EXPECT_EQ(e.line(), c.expected_line) << e.describe();
    EXPECT_NE(e.message().find(c.message_part), std::string::npos) << e.describe();
  }
}

}  // namespace
