// Unit tests of the remaining io formats: images (PNG, PFM), transform YAML, wheel odometry and
// registration CSV, the dataset directory, and atomic outputs.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <locale>
#include <opencv2/core.hpp>
#include <random>
#include <sstream>
#include <string>

#include "expect_error.hpp"
#include "pose_matchers.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/image_io.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/registration_csv.hpp"
#include "roverkit/io/transform_yaml.hpp"
#include "roverkit_test_config.hpp"
#include "temp_dir.hpp"

namespace roverkit::io {
namespace {

using roverkit::testing::expect_error;
using roverkit::testing::expect_input_error;
using roverkit::testing::FileSizeLimit;

namespace fs = std::filesystem;
using roverkit::testing::PoseNear;
using roverkit::testing::PoseTolerance;
using roverkit::testing::read_file;
using roverkit::testing::TempDir;
using roverkit::testing::test_poses;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::StartsWith;

constexpr PoseTolerance kTight{1e-12, 1e-12};
const std::string kCones = std::string(ROVERKIT_SHARED_DATA_DIR) + "/middlebury/cones";

// Redirects std::cin to a string for the duration of a scope.
class StdinFrom {
 public:
  explicit StdinFrom(const std::string& text) : in_(text), saved_(std::cin.rdbuf(in_.rdbuf())) {}
  ~StdinFrom() { std::cin.rdbuf(saved_); }
  StdinFrom(const StdinFrom&) = delete;
  StdinFrom& operator=(const StdinFrom&) = delete;

 private:
  std::istringstream in_;
  std::streambuf* saved_;
};

bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

std::string float_bytes(std::initializer_list<float> values, bool big_endian = false) {
  std::string s;
  for (const float v : values) {
    char b[4];
    std::memcpy(b, &v, 4);
    if (big_endian) {
      std::swap(b[0], b[3]);
      std::swap(b[1], b[2]);
    }
    s.append(b, 4);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// PFM

cv::Mat sample_disparity() {
  cv::Mat img(3, 4, CV_32FC1);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) img.at<float>(r, c) = static_cast<float>(10 * r + c) + 0.25f;
  img.at<float>(0, 1) = std::numeric_limits<float>::infinity();  // invalid disparity
  img.at<float>(2, 3) = -1.5f;
  img.at<float>(1, 2) = 1e-30f;
  return img;
}

TEST(Pfm, RoundTripThroughAStream) {
  const cv::Mat img = sample_disparity();
  std::stringstream s;
  write_pfm(img, s);
  const cv::Mat back = read_pfm(s, "d.pfm");
  EXPECT_EQ(back.type(), CV_32FC1);
  EXPECT_TRUE(same_bits(back, img));
  EXPECT_EQ(back.at<float>(0, 1), std::numeric_limits<float>::infinity());
}

TEST(Pfm, HeaderAndBottomUpRowOrder) {
  const cv::Mat img = sample_disparity();
  std::ostringstream out;
  write_pfm(img, out);
  const std::string bytes = out.str();
  const std::string header = "Pf\n4 3\n-1\n";  // little-endian host: negative scale
  ASSERT_THAT(bytes, StartsWith(header));
  ASSERT_EQ(bytes.size(), header.size() + 3 * 4 * 4);
  // The first stored row is the image's LAST row, then the middle one, then the top one.
  for (int stored = 0; stored < 3; ++stored) {
    const int image_row = 2 - stored;
    EXPECT_EQ(std::memcmp(bytes.data() + header.size() + stored * 16, img.ptr(image_row), 16), 0)
        << "stored row " << stored;
  }
}

TEST(Pfm, BigEndianFileIsReadCorrectly) {
  // Positive scale = big-endian; rows bottom-up: the first stored row is the bottom one.
  const std::string pfm =
      "Pf\n2 2\n1.0\n" + float_bytes({3.f, 4.f}, true) + float_bytes({1.f, -2.5f}, true);
  std::istringstream in(pfm);
  const cv::Mat img = read_pfm(in, "be.pfm");
  ASSERT_EQ(img.rows, 2);
  ASSERT_EQ(img.cols, 2);
  EXPECT_EQ(img.at<float>(0, 0), 1.f);
  EXPECT_EQ(img.at<float>(0, 1), -2.5f);
  EXPECT_EQ(img.at<float>(1, 0), 3.f);
  EXPECT_EQ(img.at<float>(1, 1), 4.f);
  // The same image, little-endian.
  std::istringstream le("Pf\n2 2\n-1.0\n" + float_bytes({3.f, 4.f}) + float_bytes({1.f, -2.5f}));
  EXPECT_TRUE(same_bits(read_pfm(le, "le.pfm"), img));
}

TEST(Pfm, ColourFile) {
  std::istringstream in("PF\n1 2\n-1\n" + float_bytes({4, 5, 6}) + float_bytes({1, 2, 3}));
  const cv::Mat img = read_pfm(in, "c.pfm");
  EXPECT_EQ(img.type(), CV_32FC3);
  EXPECT_EQ(img.at<cv::Vec3f>(0, 0), cv::Vec3f(1, 2, 3));
  EXPECT_EQ(img.at<cv::Vec3f>(1, 0), cv::Vec3f(4, 5, 6));
}

TEST(Pfm, TruncatedAndCorrupt) {
  const cv::Mat img = sample_disparity();
  std::ostringstream out;
  write_pfm(img, out);
  const std::string good = out.str();
  for (const std::size_t keep : {good.size() - 1, good.size() - 16, std::size_t{12}}) {
    std::istringstream in(good.substr(0, keep));
    const InputError e = expect_input_error([&] { read_pfm(in, "cut.pfm"); });
    EXPECT_THAT(e.message(), HasSubstr("truncated")) << keep;
    EXPECT_EQ(e.file(), "cut.pfm");
  }
  for (const std::string& bad :
       {std::string(""), std::string("P5\n2 2\n255\n"), std::string("Pf\nx 2\n-1\n"),
        std::string("Pf\n2 y\n-1\n"), std::string("Pf\n2 2\n0\n"), std::string("Pf\n2 2\nnan\n"),
        std::string("Pf\n2 2\nabc\n"), std::string("Pf\n0 2\n-1\n"), std::string("Pf\n-2 2\n-1\n"),
        std::string("Pf\n100001 1\n-1\n"), std::string("Pf\n2 2\n")}) {
    std::istringstream in(bad);
    const InputError e = expect_input_error([&] { read_pfm(in, "bad.pfm"); });
    EXPECT_EQ(e.file(), "bad.pfm") << "input '" << bad << "'";
  }
}

TEST(Pfm, TrailingBytesAndAThreeValueSizeLineAreRefused) {
  // Audit: garbage after the pixels, and a size line "384 288 5" (whose 5 was taken as the
  // scale, the real scale line as pixels), were accepted.
  const std::string pixels = float_bytes({1.f, 2.f, 3.f, 4.f});
  std::istringstream good("Pf\n2 2\n-1\n" + pixels);
  EXPECT_NO_THROW(read_pfm(good, "good.pfm"));
  std::istringstream trailing("Pf\n2 2\n-1\n" + pixels + "garbage");
  const InputError t = expect_input_error([&] { read_pfm(trailing, "t.pfm"); });
  EXPECT_THAT(t.message(), HasSubstr("7 bytes after the 2x2 pixels"));
  std::istringstream three("Pf\n2 2 5\n-1\n" + pixels);
  const InputError d = expect_input_error([&] { read_pfm(three, "d.pfm"); });
  EXPECT_THAT(d.message(), HasSubstr("bad PFM size line"));
  std::istringstream two_scales("Pf\n2 2\n-1 1\n" + pixels);
  EXPECT_THAT(expect_input_error([&] { read_pfm(two_scales, "s.pfm"); }).message(),
              HasSubstr("scale"));
  // Trailing spaces and CRLF line ends in the header are fine.
  std::istringstream crlf("Pf \r\n2 2\r\n-1.0\r\n" + pixels);
  EXPECT_NO_THROW(read_pfm(crlf, "crlf.pfm"));
}

TEST(Pfm, HugeHeaderWithoutDataIsTruncatedNotAnAllocation) {
  // 100000 x 100000 colour floats would be 120 GB: the missing data must be noticed first.
  std::istringstream in("PF\n100000 100000\n-1\n" + float_bytes({1, 2, 3}));
  const InputError e = expect_input_error([&] { read_pfm(in, "huge.pfm"); });
  EXPECT_THAT(e.message(), HasSubstr("truncated"));
}

TEST(Pfm, FileRoundTripAndErrors) {
  const TempDir dir;
  const cv::Mat img = sample_disparity();
  const std::string path = (dir / "disp.pfm").string();
  write_pfm(img, path);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"disp.pfm"});
  EXPECT_TRUE(same_bits(read_pfm(path), img));
  // A region of interest (not continuous in memory) is written row by row.
  const cv::Mat roi = img(cv::Rect(1, 1, 2, 2));
  write_pfm(roi, path);
  EXPECT_TRUE(same_bits(read_pfm(path), roi.clone()));
  const InputError missing = expect_input_error([&] { read_pfm((dir / "nosuch.pfm").string()); });
  EXPECT_THAT(missing.file(), HasSubstr("nosuch.pfm"));
  EXPECT_THROW(write_pfm(cv::Mat(2, 2, CV_8UC1, cv::Scalar(1)), (dir / "u8.pfm").string()), InternalError);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"disp.pfm"});
}

// ---------------------------------------------------------------------------------------------
// PNG

TEST(Png, EightAndSixteenBitRoundTrip) {
  const TempDir dir;
  cv::Mat grey8(5, 7, CV_8UC1), colour8(4, 3, CV_8UC3), grey16(6, 2, CV_16UC1);
  cv::randu(grey8, 0, 256);
  cv::randu(colour8, 0, 256);
  cv::randu(grey16, 0, 65536);
  grey16.at<std::uint16_t>(0, 0) = 65535;
  grey16.at<std::uint16_t>(0, 1) = 256;
  for (const auto& [name, img] : std::vector<std::pair<std::string, cv::Mat>>{
           {"grey8.png", grey8}, {"colour8.png", colour8}, {"grey16.png", grey16}}) {
    const std::string path = (dir / name).string();
    write_png(img, path);
    const cv::Mat back = read_image(path);
    EXPECT_EQ(back.type(), img.type()) << name;
    EXPECT_TRUE(same_bits(back, img)) << name;
    EXPECT_EQ(read_file(path).substr(1, 3), "PNG") << name;
  }
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"colour8.png", "grey16.png", "grey8.png"}));
}

TEST(Png, ReadsMiddleburyCones) {
  const cv::Mat left = read_image(kCones + "/im2.png");
  EXPECT_EQ(left.type(), CV_8UC3);
  EXPECT_EQ(left.cols, 450);
  EXPECT_EQ(left.rows, 375);
  const cv::Mat disp = read_image(kCones + "/disp2.png");
  EXPECT_EQ(disp.type(), CV_8UC1);
  EXPECT_EQ(disp.size(), left.size());
  // 3.22 % of the ground truth is unknown (value 0), per the data's README.
  const double unknown = 1.0 - cv::countNonZero(disp) / static_cast<double>(disp.total());
  EXPECT_NEAR(unknown, 0.0322, 0.0005);
}

TEST(Png, UnreadableImagesAreInputErrors) {
  const TempDir dir;
  const auto garbage = dir.write("garbage.png", "this is not a PNG at all");
  const InputError g = expect_input_error([&] { read_image(garbage.string()); });
  EXPECT_EQ(g.file(), garbage.string());
  const auto empty = dir.write("empty.png", "");
  EXPECT_EQ(expect_input_error([&] { read_image(empty.string()); }).file(), empty.string());
  // A PNG signature and nothing else.
  const auto cut = dir.write("cut.png", std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_THROW(read_image(cut.string()), InputError);
  const InputError missing = expect_input_error([&] { read_image((dir / "none.png").string()); });
  EXPECT_THAT(missing.message(), HasSubstr("no such file"));
  EXPECT_THROW(read_image(dir.path().string()), InputError);
}

TEST(Png, FailedWritesLeaveNothing) {
  const TempDir dir;
  const cv::Mat img(2, 2, CV_8UC1, cv::Scalar(7));
  EXPECT_THROW(write_png(cv::Mat(), (dir / "empty.png").string()), InternalError);
  EXPECT_THROW(write_png(img, (dir / "nodir" / "x.png").string()), OutputError);
  EXPECT_THROW(write_png(img, (dir / "image.unknownext").string()), OutputError);
  EXPECT_TRUE(dir.entries().empty());
}

// ---------------------------------------------------------------------------------------------
// Transform YAML

TransformRecord sample_record() {
  TransformRecord rec;
  rec.to_frame = "fixed";
  rec.from_frame = "moving";
  rec.T = test_poses(3, 5).back();
  Matrix6d A;
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n(0.0, 1e-2);
  for (int k = 0; k < 36; ++k) A(k / 6, k % 6) = n(rng);
  Matrix6d C = A * A.transpose() + 1e-6 * Matrix6d::Identity();
  C.triangularView<Eigen::StrictlyLower>() = C.transpose();  // exactly symmetric
  rec.covariance = C;
  rec.diagnostics = {{"rmse_m", "0.0012345678901234567"}, {"inliers", "4210"},
                     {"converged", "true"}, {"degenerate", "false"}};
  return rec;
}

TEST(TransformYaml, RoundTripWithCovarianceAndDiagnostics) {
  const TransformRecord rec = sample_record();
  const std::string text = transform_yaml_string(rec);
  EXPECT_THAT(text, HasSubstr("T_fixed_moving: ["));
  const TransformRecord back = read_transform_yaml_string(text, "T.yaml");
  EXPECT_EQ(back.to_frame, "fixed");
  EXPECT_EQ(back.from_frame, "moving");
  EXPECT_THAT(back.T, PoseNear(rec.T, kTight));
  EXPECT_EQ(back.T.translation(), rec.T.translation());
  ASSERT_TRUE(back.covariance.has_value());
  EXPECT_EQ(*back.covariance, *rec.covariance);
  EXPECT_EQ(back.diagnostics, rec.diagnostics);
}

TEST(TransformYaml, RoundTripOverTestPosesWithoutExtras) {
  const auto poses = test_poses(13, 50);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    TransformRecord rec;
    rec.to_frame = "rover";
    rec.from_frame = "camera";
    rec.T = poses[i];
    const TransformRecord back = read_transform_yaml_string(transform_yaml_string(rec), "p.yaml");
    EXPECT_EQ(back.to_frame, "rover");
    EXPECT_EQ(back.from_frame, "camera");
    EXPECT_THAT(back.T, PoseNear(poses[i], kTight)) << "case " << i;
    EXPECT_FALSE(back.covariance.has_value());
    EXPECT_TRUE(back.diagnostics.empty());
  }
}

TEST(TransformYaml, FileAndStdout) {
  const TempDir dir;
  const TransformRecord rec = sample_record();
  const std::string path = (dir / "T.yaml").string();
  write_transform_yaml(rec, path);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"T.yaml"});
  EXPECT_EQ(read_file(path), transform_yaml_string(rec));
  EXPECT_THAT(read_transform_yaml(path).T, PoseNear(rec.T, kTight));
  ::testing::internal::CaptureStdout();
  write_transform_yaml(rec, "-");
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), transform_yaml_string(rec));
  {
    const StdinFrom in(transform_yaml_string(rec));
    EXPECT_EQ(read_transform_yaml("-").from_frame, "moving");
  }
}

TEST(TransformYaml, HandWrittenFileWithToolAndVersion) {
  const TransformRecord rec = read_transform_yaml_string(
      "# from a person\n"
      "tool: register\n"
      "version: 0.1.0\n"
      "T_world_rover:\n"
      "  [0, -1, 0, 1.5,\n"
      "   1,  0, 0, 2.5,\n"
      "   0,  0, 1, 0,\n"
      "   0,  0, 0, 1]\n"
      "diagnostics: {note: hello, nested: {a: 1}}\n",
      "hand.yaml");
  EXPECT_EQ(rec.to_frame, "world");
  EXPECT_EQ(rec.from_frame, "rover");
  EXPECT_TRUE((rec.T * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d(1.5, 3.5, 0)));
  // Only scalar diagnostics are kept.
  EXPECT_EQ(rec.diagnostics, (std::vector<std::pair<std::string, std::string>>{{"note", "hello"}}));
}

struct BadTransformCase {
  const char* name;
  const char* text;
  const char* message;
  int line;  // 0: none expected
};

class TransformYamlBad : public ::testing::TestWithParam<BadTransformCase> {};

TEST_P(TransformYamlBad, IsAnInputErrorWithFileAndLine) {
  const BadTransformCase& c = GetParam();
  const InputError e = expect_input_error([&] { read_transform_yaml_string(c.text, "guess.yaml"); });
  EXPECT_EQ(e.file(), "guess.yaml");
  EXPECT_THAT(e.message(), HasSubstr(c.message));
  EXPECT_EQ(e.line(), c.line);
}

#define ID16 "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]"
#define COV36(d)                                                                              \
  "[" d ", 0, 0, 0, 0, 0,  0, 1, 0, 0, 0, 0,  0, 0, 1, 0, 0, 0,  0, 0, 0, 1, 0, 0,  0, 0, 0, 0, " \
  "1, 0,  0, 0, 0, 0, 0, 1]"

INSTANTIATE_TEST_SUITE_P(
    Transform, TransformYamlBad,
    ::testing::Values(
        BadTransformCase{"no_transform_key", "rmse: 1\n", "no T_<to>_<from> key", 0},
        BadTransformCase{"two_transform_keys", "T_a_b: " ID16 "\nT_c_d: " ID16 "\n",
                         "more than one transform key", 2},
        BadTransformCase{"fifteen_numbers", "# c\nT_fixed_moving: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0]\n",
                         "expected 16 numbers, got 15", 2},
        BadTransformCase{"not_a_list", "T_fixed_moving: 1\n", "expected a list", 1},
        BadTransformCase{"nan_entry", "T_fixed_moving: [1, 0, 0, .nan, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n",
                         "T_fixed_moving", 1},
        BadTransformCase{"scaled_rotation", "\nT_fixed_moving: [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1]\n",
                         "not a rigid transform", 2},
        BadTransformCase{"sheared_rotation",
                         "T_fixed_moving: [1, 0.01, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n",
                         "not a rigid transform", 1},
        BadTransformCase{"reflection", "T_fixed_moving: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1]\n",
                         "not a rigid transform", 1},
        BadTransformCase{"last_row", "T_fixed_moving: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1]\n",
                         "last row must be 0 0 0 1", 1},
        BadTransformCase{"unknown_top_level_key", "T_fixed_moving: " ID16 "\ncovariance: ~\nrmse: 0.1\n",
                         "unknown key 'rmse'", 3},
        BadTransformCase{"frame_with_underscore", "T_fixed_moving: " ID16 "\nT_a_b_c: " ID16 "\n",
                         "unknown key 'T_a_b_c'", 2},
        BadTransformCase{"covariance_35", "T_fixed_moving: " ID16 "\ncovariance: [1, 2]\n",
                         "expected 36 numbers, got 2", 2},
        BadTransformCase{"covariance_not_symmetric",
                         "T_fixed_moving: " ID16
                         "\ncovariance: [1, 0.5, 0, 0, 0, 0,  0, 1, 0, 0, 0, 0,  0, 0, 1, 0, 0, 0,  "
                         "0, 0, 0, 1, 0, 0,  0, 0, 0, 0, 1, 0,  0, 0, 0, 0, 0, 1]\n",
                         "not symmetric", 2},
        BadTransformCase{"covariance_negative_variance", "T_fixed_moving: " ID16 "\ncovariance: " COV36("-1") "\n",
                         "negative variance", 2},
        BadTransformCase{"diagnostics_list", "T_fixed_moving: " ID16 "\ndiagnostics: [1, 2]\n",
                         "'diagnostics' must be a mapping", 2},
        BadTransformCase{"not_a_mapping", "- T_fixed_moving\n", "mapping", 1},
        BadTransformCase{"empty", "", "mapping", 0},
        BadTransformCase{"syntax", "T_fixed_moving: [1, 0\nx: 1\n", "invalid YAML", 2}),
    [](const ::testing::TestParamInfo<BadTransformCase>& p) { return std::string(p.param.name); });

TEST(TransformYaml, ErrorsFromAFileNameThePath) {
  const TempDir dir;
  const auto p = dir.write("bad.yaml", "T_fixed_moving: [1, 2, 3]\n");
  const InputError e = expect_input_error([&] { read_transform_yaml(p.string()); });
  EXPECT_EQ(e.file(), p.string());
  EXPECT_EQ(e.line(), 1);
  const InputError m = expect_input_error([&] { read_transform_yaml((dir / "none.yaml").string()); });
  EXPECT_THAT(m.file(), HasSubstr("none.yaml"));
}

TEST(TransformYaml, SlightlyRoundedRotationIsRepaired) {
  // 7 digits of a rotation of 0.1 rad about z.
  const TransformRecord rec = read_transform_yaml_string(
      "T_a_b: [0.9950042, -0.0998334, 0, 0, 0.0998334, 0.9950042, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n",
      "r.yaml");
  const Eigen::Matrix3d R = rec.T.linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(rotation_angle(R), 0.1, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Wheel odometry CSV

std::vector<OdometryRow> sample_odometry() {
  std::vector<OdometryRow> rows;
  double t = 0, l = 0, r = 0;
  for (long long step = 0; step < 25; ++step) {
    rows.push_back({step, t, l, r});
    t += 2.0 / 3.0;
    l += 0.1 * std::sqrt(2.0) + 1e-9 * static_cast<double>(step);
    r -= 1.0 / 7.0;
  }
  return rows;
}

void expect_same(const std::vector<OdometryRow>& a, const std::vector<OdometryRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].step, b[i].step);
    EXPECT_EQ(a[i].time_s, b[i].time_s);
    EXPECT_EQ(a[i].left_rad, b[i].left_rad);
    EXPECT_EQ(a[i].right_rad, b[i].right_rad);
  }
}

TEST(OdometryCsv, RoundTrip) {
  const auto rows = sample_odometry();
  std::stringstream s;
  write_odometry_csv(rows, s);
  EXPECT_THAT(s.str(), StartsWith("step,time_s,left_rad,right_rad\n0,0,0,0\n"));
  expect_same(read_odometry_csv(s, "odometry.csv"), rows);
  EXPECT_EQ(odometry_columns(), (std::vector<std::string>{"step", "time_s", "left_rad", "right_rad"}));
}

TEST(OdometryCsv, FileAndStdio) {
  const TempDir dir;
  const auto rows = sample_odometry();
  const std::string path = (dir / "odometry.csv").string();
  write_odometry_csv(rows, path);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"odometry.csv"});
  expect_same(read_odometry_csv(path), rows);
  ::testing::internal::CaptureStdout();
  write_odometry_csv(rows, "-");
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(out, read_file(path));
  const StdinFrom in(out);
  expect_same(read_odometry_csv("-"), rows);
}

TEST(OdometryCsv, NonConsecutiveStepsAreFine) {
  std::istringstream in("step,time_s,left_rad,right_rad\n0,0,0,0\n2,1,0.5,0.5\n7,1.5,0.5,0.6\n");
  const auto rows = read_odometry_csv(in, "o.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[2].step, 7);
}

struct BadOdoCase {
  const char* name;
  const char* rows;  // after the header and the row "0,0,0,0" (lines 1 and 2)
  const char* message;
  int line;
};

class OdometryCsvBad : public ::testing::TestWithParam<BadOdoCase> {};

TEST_P(OdometryCsvBad, IsAnInputErrorWithTheLine) {
  const BadOdoCase& c = GetParam();
  std::istringstream in(std::string("step,time_s,left_rad,right_rad\n0,0,0,0\n") + c.rows);
  const InputError e = expect_input_error([&] { read_odometry_csv(in, "odometry.csv"); });
  EXPECT_EQ(e.file(), "odometry.csv");
  EXPECT_EQ(e.line(), c.line);
  EXPECT_THAT(e.message(), HasSubstr(c.message));
}

INSTANTIATE_TEST_SUITE_P(
    Odometry, OdometryCsvBad,
    ::testing::Values(
        BadOdoCase{"repeated_step", "1,1,1,1\n1,2,2,2\n", "out of order or repeated", 4},
        BadOdoCase{"step_out_of_order", "3,1,1,1\n2,2,2,2\n", "out of order or repeated", 4},
        BadOdoCase{"negative_step", "-1,1,1,1\n", "negative step", 3},
        BadOdoCase{"time_backwards", "1,5,1,1\n2,4,1,1\n", "time_s does not increase", 4},
        // Equal times would repeat a timestamp in the trajectory (TUM).
        BadOdoCase{"time_repeated", "1,5,1,1\n2,5,1,1\n", "time_s does not increase", 4},
        // Finite but absurd: the filters propagate in sub-steps of the turn.
        BadOdoCase{"huge_wheel", "1,1,1e10,1e10\n", "over 1e9 rad", 3},
        BadOdoCase{"huge_step", "1,1,1,20001\n", "over 1e4 rad since the row before", 3},
        BadOdoCase{"nan_wheel", "1,1,nan,1\n", "column 'left_rad'", 3},
        BadOdoCase{"inf_time", "1,inf,1,1\n", "column 'time_s'", 3},
        BadOdoCase{"fractional_step", "1.5,1,1,1\n", "column 'step'", 3},
        BadOdoCase{"empty_cell", "1,1,,1\n", "column 'left_rad'", 3},
        BadOdoCase{"short_row", "\n# c\n1,1,1\n", "expected 4 cells", 5}),
    [](const ::testing::TestParamInfo<BadOdoCase>& p) { return std::string(p.param.name); });

TEST(OdometryCsv, WrongHeader) {
  std::istringstream in("step,time,left,right\n0,0,0,0\n");
  const InputError e = expect_input_error([&] { read_odometry_csv(in, "odometry.csv"); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_THAT(e.message(), HasSubstr("step,time_s,left_rad,right_rad"));
  // A registration file given where odometry is expected.
  std::ostringstream reg;
  write_registration_csv({}, reg);
  std::istringstream wrong(reg.str());
  EXPECT_EQ(expect_input_error([&] { read_odometry_csv(wrong, "registration.csv"); }).line(), 1);
}

// ---------------------------------------------------------------------------------------------
// Registration CSV

std::vector<RegistrationRow> sample_registration() {
  std::vector<RegistrationRow> rows;
  std::mt19937_64 rng(12);
  std::normal_distribution<double> n(0.0, 1.0);
  for (long long i = 0; i < 12; ++i) {
    RegistrationRow r;
    r.from = i;
    r.to = i % 4 == 3 ? i - 3 : i + 1;  // loop closures: not consecutive, backwards
    for (int k = 0; k < 6; ++k) r.delta[k] = n(rng) * (k < 3 ? 0.1 : 0.05);
    r.rmse_m = std::abs(n(rng)) * 1e-3;
    r.inliers = 1000 + i;
    r.iterations = 7 + i;
    r.converged = i % 5 != 0;
    r.degenerate = i % 3 == 0;
    if (i % 2 == 0) {
      Matrix6d A;
      for (int k = 0; k < 36; ++k) A(k / 6, k % 6) = n(rng) * 1e-2;
      Matrix6d C = A * A.transpose() + 1e-8 * Matrix6d::Identity();
      C.triangularView<Eigen::StrictlyLower>() = C.transpose();
      r.covariance = C;
    }
    rows.push_back(r);
  }
  return rows;
}

TEST(RegistrationCsv, Columns) {
  const auto& c = registration_columns();
  ASSERT_EQ(c.size(), 13u + 21u);
  EXPECT_EQ(c[0], "from");
  EXPECT_EQ(c[12], "degenerate");
  EXPECT_EQ(c[13], "cov00");
  EXPECT_EQ(c[18], "cov05");
  EXPECT_EQ(c[19], "cov11");
  EXPECT_EQ(c.back(), "cov55");
  std::ostringstream out;
  write_registration_csv({}, out);
  EXPECT_THAT(out.str(), StartsWith("from,to,dx,dy,dz,droll,dpitch,dyaw,rmse,inliers,iterations,"
                                    "converged,degenerate,cov00,cov01,cov02,cov03,cov04,cov05,cov11,"));
}

TEST(RegistrationCsv, RoundTripWithAndWithoutCovariance) {
  const auto rows = sample_registration();
  std::stringstream s;
  write_registration_csv(rows, s);
  const auto back = read_registration_csv(s, "registration.csv");
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].from, rows[i].from);
    EXPECT_EQ(back[i].to, rows[i].to);
    EXPECT_EQ(back[i].delta, rows[i].delta);
    EXPECT_EQ(back[i].rmse_m, rows[i].rmse_m);
    EXPECT_EQ(back[i].inliers, rows[i].inliers);
    EXPECT_EQ(back[i].iterations, rows[i].iterations);
    EXPECT_EQ(back[i].converged, rows[i].converged);
    EXPECT_EQ(back[i].degenerate, rows[i].degenerate);
    ASSERT_EQ(back[i].covariance.has_value(), rows[i].covariance.has_value()) << "row " << i;
    if (rows[i].covariance) {
      EXPECT_EQ(*back[i].covariance, *rows[i].covariance) << "row " << i;
    }
    EXPECT_THAT(back[i].T_from_to(), PoseNear(pose_from_xyzrpy(rows[i].delta), kTight));
    EXPECT_EQ(back[i].line, static_cast<int>(i) + 2) << "row " << i;  // after the header line
  }
}

TEST(Pfm, HeaderEndingTheInputIsTruncatedNotAHugeAllocation) {
  // Found by fuzz_pfm: the scale token ends the input, which left the stream failed and skipped
  // the size check; 88888 x 68888 pixels were then allocated (24 GB).
  std::istringstream in(std::string("Pf\n88888 68888 4", 17));
  const InputError e = expect_input_error([&] { read_pfm(in, "huge.pfm"); });
  EXPECT_THAT(e.what(), HasSubstr("truncated"));
}

TEST(RegistrationCsv, UnknownRmseIsAnEmptyCellAndReadsBackAsNaN) {
  auto rows = sample_registration();
  rows[0].rmse_m = std::numeric_limits<double>::quiet_NaN();  // a failed registration
  rows[0].converged = false;
  std::stringstream s;
  write_registration_csv(rows, s);
  const auto back = read_registration_csv(s, "registration.csv");
  EXPECT_TRUE(std::isnan(back[0].rmse_m));
  EXPECT_FALSE(back[0].converged);
}

TEST(RegistrationCsv, MotionsBeyondAnyStepAreInputErrors) {
  for (const auto& [column, value] : std::vector<std::pair<int, double>>{
           {0, 1e308}, {1, -2e4}, {2, 1e5}, {3, 7.0}, {5, -1e300}}) {
    auto rows = sample_registration();
    rows[0].delta[column] = value;
    std::stringstream s;
    write_registration_csv(rows, s);
    const InputError e = expect_error<InputError>([&] { read_registration_csv(s, "r.csv"); });
    EXPECT_EQ(e.line(), 2) << column;
    EXPECT_THAT(e.message(), HasSubstr("column '" + registration_columns()[2 + column] + "'"));
  }
  auto rows = sample_registration();
  rows[0].delta[0] = 1e4;  // the bounds themselves pass
  rows[0].delta[5] = -6.28;
  std::stringstream s;
  write_registration_csv(rows, s);
  EXPECT_NO_THROW(read_registration_csv(s, "r.csv"));
}

TEST(TransformYaml, DiagnosticsWithYamlSyntaxAreQuotedAndReadBack) {
  TransformRecord rec;
  rec.to_frame = "fixed";
  rec.from_frame = "moving";
  rec.diagnostics = {{"note", "stopped: gate too small"}, {"tag", "[x]"}, {"quote", "a \"b\""},
                     {"rmse", "0.0012"}, {"converged", "true"}, {"empty", ""}};
  const TransformRecord back = read_transform_yaml_string(transform_yaml_string(rec), "t.yaml");
  EXPECT_EQ(back.diagnostics, rec.diagnostics);
}

TEST(TransformYaml, FrameNamesWithUnderscoresAreRefusedOnWriting) {
  TransformRecord rec;
  rec.to_frame = "rover_0";
  rec.from_frame = "camera";
  EXPECT_THROW(transform_yaml_string(rec), InternalError);
}

TEST(RegistrationCsv, FileRoundTrip) {
  const TempDir dir;
  const auto rows = sample_registration();
  const std::string path = (dir / "registration.csv").string();
  write_registration_csv(rows, path);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"registration.csv"});
  EXPECT_EQ(read_registration_csv(path).size(), rows.size());
}

TEST(RegistrationCsv, DeltaIsTFromTo) {
  RegistrationRow r;
  r.delta << 1, 0, 0, 0, 0, M_PI / 2;  // step `to` is 1 m ahead, turned left 90 degrees
  const Eigen::Isometry3d T = r.T_from_to();
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

std::string registration_line(const std::string& from_to, const std::string& cov) {
  return from_to + ",0.1,0,0,0,0,0.01,0.002,500,10,1,0" + cov + "\n";
}
const std::string kEmptyCov = ",,,,,,,,,,,,,,,,,,,,,";  // 21 empty cells
std::string identity_cov(const std::string& c00 = "1") {
  std::string s;
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) s += "," + (i != j ? std::string("0") : i == 0 ? c00 : std::string("1"));
  return s;
}

struct BadRegCase {
  const char* name;
  std::string row;
  const char* message;
};

class RegistrationCsvBad : public ::testing::TestWithParam<BadRegCase> {};

TEST_P(RegistrationCsvBad, IsAnInputErrorWithTheLine) {
  const BadRegCase& c = GetParam();
  std::ostringstream text;
  write_registration_csv({}, text);
  text << registration_line("0,1", kEmptyCov) << registration_line("1,2", identity_cov()) << c.row;
  std::istringstream in(text.str());
  const InputError e = expect_input_error([&] { read_registration_csv(in, "registration.csv"); });
  EXPECT_EQ(e.file(), "registration.csv");
  EXPECT_EQ(e.line(), 4);
  EXPECT_THAT(e.message(), HasSubstr(c.message));
}

INSTANTIATE_TEST_SUITE_P(
    Registration, RegistrationCsvBad,
    ::testing::Values(
        BadRegCase{"from_equals_to", registration_line("3,3", kEmptyCov), "'from' equals 'to'"},
        BadRegCase{"negative_step", registration_line("-1,3", kEmptyCov), "negative step"},
        BadRegCase{"nan_delta", "2,3,0.1,0,0,0,0,nan,0.002,500,10,1,0" + kEmptyCov + "\n", "column 'dyaw'"},
        BadRegCase{"bad_boolean", "2,3,0.1,0,0,0,0,0,0.002,500,10,yes,0" + kEmptyCov + "\n",
                   "column 'converged'"},
        BadRegCase{"partly_empty_covariance",
                   registration_line("2,3", identity_cov().substr(0, identity_cov().size() - 1)),
                   "partly empty"},
        BadRegCase{"not_positive_definite", registration_line("2,3", identity_cov("0")),
                   "not positive definite"},
        BadRegCase{"negative_eigenvalue", registration_line("2,3", identity_cov("-1e-6")),
                   "not positive definite"},
        BadRegCase{"nan_covariance", registration_line("2,3", identity_cov("nan")), "column 'cov00'"},
        BadRegCase{"missing_cells", "2,3,0.1,0,0\n", "expected 34 cells"}),
    [](const ::testing::TestParamInfo<BadRegCase>& p) { return std::string(p.param.name); });

TEST(RegistrationCsv, WrongHeader) {
  std::istringstream in("from,to,dx,dy,dz\n0,1,0,0,0\n");
  const InputError e = expect_input_error([&] { read_registration_csv(in, "r.csv"); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_THAT(e.message(), HasSubstr("cov55"));
}

// ---------------------------------------------------------------------------------------------
// Dataset

DatasetInfo sample_info() {
  DatasetInfo info;
  info.source = "hardware";
  info.rover = "data/rovers/rocky7.yaml";
  info.rig = "rig.yaml";
  info.plan = "plans/square.yaml";
  info.seed = 5000000000ULL;  // more than 32 bits
  info.start_time = "2026-12-13T19:43:01.123Z";
  info.tool_version = "0.1.0 (abc1234)";
  return info;
}

void expect_same_info(const DatasetInfo& a, const DatasetInfo& b) {
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.rover, b.rover);
  EXPECT_EQ(a.rig, b.rig);
  EXPECT_EQ(a.plan, b.plan);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.start_time, b.start_time);
  EXPECT_EQ(a.tool_version, b.tool_version);
  EXPECT_EQ(a.plan_sha256, b.plan_sha256);
  EXPECT_EQ(a.rover_sha256, b.rover_sha256);
}

TEST(Dataset, CreateThenOpen) {
  const TempDir dir;
  const fs::path root = dir / "run1";
  const Dataset d = Dataset::create(root, sample_info(), false);
  EXPECT_EQ(d.dir(), root);
  EXPECT_TRUE(fs::is_regular_file(root / "dataset.yaml"));
  EXPECT_TRUE(fs::is_directory(root / "frames"));
  EXPECT_EQ(d.info_path(), root / "dataset.yaml");
  const Dataset o = Dataset::open(root);
  expect_same_info(o.info(), sample_info());
  EXPECT_THAT(read_file(root / "dataset.yaml"), StartsWith("#"));
}

TEST(Dataset, PathsAndStems) {
  const TempDir dir;
  const Dataset d = Dataset::create(dir / "ds", DatasetInfo{}, false);
  EXPECT_EQ(step_stem(0), "000000");
  EXPECT_EQ(step_stem(12), "000012");
  EXPECT_EQ(step_stem(1234567), "1234567");
  EXPECT_EQ(d.frame_path(12, Camera::kLeft), dir / "ds" / "frames" / "000012_left.png");
  EXPECT_EQ(d.frame_path(3, Camera::kRight), dir / "ds" / "frames" / "000003_right.png");
  EXPECT_EQ(d.map_path(7), dir / "ds" / "maps" / "000007.pcd");
  EXPECT_EQ(d.odometry_path(), dir / "ds" / "odometry.csv");
  EXPECT_EQ(d.events_path(), dir / "ds" / "events.log");
  EXPECT_EQ(d.groundtruth_path(), dir / "ds" / "groundtruth.tum");
  EXPECT_EQ(d.registration_path(), dir / "ds" / "registration.csv");
  EXPECT_EQ(d.trajectory_path(), dir / "ds" / "trajectory.tum");
  EXPECT_EQ(d.rig_path(), dir / "ds" / "rig.yaml");
}

TEST(Dataset, RefusesANonEmptyDirectoryWithoutForce) {
  const TempDir dir;
  const fs::path root = dir / "ds";
  fs::create_directories(root / "maps");
  { std::ofstream(root / "notes.txt") << "keep me"; }
  const InputError e = expect_input_error([&] { Dataset::create(root, sample_info(), false); });
  EXPECT_THAT(e.message(), HasSubstr("--force"));
  EXPECT_EQ(e.file(), root.string());
  EXPECT_EQ(read_file(root / "notes.txt"), "keep me");
  EXPECT_FALSE(fs::exists(root / "dataset.yaml"));
}

TEST(Dataset, ForceNeverEmptiesADirectoryThatIsNotADataset) {
  const TempDir dir;
  const fs::path root = dir / "home";
  fs::create_directories(root);
  { std::ofstream(root / "thesis.tex") << "years of work"; }
  const InputError e = expect_input_error([&] { Dataset::create(root, sample_info(), true); });
  EXPECT_THAT(e.message(), HasSubstr("not a dataset"));
  EXPECT_EQ(read_file(root / "thesis.tex"), "years of work");
}

TEST(Dataset, ForceReplacesTheContents) {
  const TempDir dir;
  const fs::path root = dir / "ds";
  fs::create_directories(root / "maps");
  { std::ofstream(root / "dataset.yaml") << "source: simulation\n"; }
  { std::ofstream(root / "notes.txt") << "old"; }
  { std::ofstream(root / "maps" / "000001.pcd") << "old"; }
  const Dataset d = Dataset::create(root, sample_info(), true);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(root)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"dataset.yaml", "frames"}));
  expect_same_info(Dataset::open(root).info(), sample_info());
}

TEST(Dataset, CreateInAnEmptyDirectoryAndOverAFile) {
  const TempDir dir;
  fs::create_directory(dir / "empty");
  EXPECT_NO_THROW(Dataset::create(dir / "empty", DatasetInfo{}, false));
  const auto file = dir.write("afile", "x");
  EXPECT_THROW(Dataset::create(file, DatasetInfo{}, true), InputError);
  EXPECT_EQ(read_file(file), "x");
}

TEST(Dataset, OpenErrors) {
  const TempDir dir;
  EXPECT_EQ(expect_input_error([&] { Dataset::open(dir / "none"); }).file(), (dir / "none").string());
  fs::create_directory(dir / "plain");
  const InputError e = expect_input_error([&] { Dataset::open(dir / "plain"); });
  EXPECT_THAT(e.message(), HasSubstr("dataset.yaml"));
}

TEST(Dataset, DatasetYamlIsStrict) {
  const TempDir dir;
  const fs::path root = dir / "ds";
  Dataset::create(root, sample_info(), false);
  const fs::path yaml = root / "dataset.yaml";
  {
    std::ofstream(yaml, std::ios::app) << "colour: red\n";
    const InputError e = expect_input_error([&] { Dataset::open(root); });
    EXPECT_THAT(e.message(), HasSubstr("unknown key 'colour'"));
    EXPECT_EQ(e.file(), yaml.string());
    EXPECT_GT(e.line(), 1);
  }
  {
    std::ofstream(yaml) << "source: simulation\nseed: 3\n";
    const Dataset d = Dataset::open(root);  // optional keys take their defaults
    EXPECT_EQ(d.info().source, "simulation");
    EXPECT_EQ(d.info().seed, 3u);
    EXPECT_EQ(d.info().rig, "rig.yaml");
    EXPECT_EQ(d.info().rover, "");
  }
  {
    std::ofstream(yaml) << "source: mars\n";
    const InputError e = expect_input_error([&] { Dataset::open(root); });
    EXPECT_THAT(e.message(), HasSubstr("'source'"));
    EXPECT_EQ(e.line(), 1);
  }
  {
    std::ofstream(yaml) << "rover: r.yaml\n";
    EXPECT_THAT(expect_input_error([&] { Dataset::open(root); }).message(), HasSubstr("missing key 'source'"));
  }
  for (const char* bad_seed : {"-1", "1.5", "lots", "[1]", "99999999999999999999999"}) {
    std::ofstream(yaml) << "source: simulation\n\nseed: " << bad_seed << "\n";
    const InputError e = expect_input_error([&] { Dataset::open(root); });
    EXPECT_THAT(e.message(), HasSubstr("'seed'")) << bad_seed;
    EXPECT_EQ(e.line(), 3) << bad_seed;
  }
}

TEST(Dataset, InfoRoundTripsAwkwardStrings) {
  const TempDir dir;
  DatasetInfo info = sample_info();
  info.rover = "yes";
  info.plan = "~";
  info.start_time = "";
  info.tool_version = "null";
  info.seed = std::numeric_limits<std::uint64_t>::max();
  write_dataset_info(info, dir / "dataset.yaml");
  expect_same_info(read_dataset_info(dir / "dataset.yaml"), info);
}

TEST(Dataset, FrameAndMapSteps) {
  const TempDir dir;
  const Dataset d = Dataset::create(dir / "ds", DatasetInfo{}, false);
  EXPECT_TRUE(d.frame_steps().empty());
  EXPECT_TRUE(d.map_steps().empty());  // no maps/ directory yet
  const auto touch = [](const fs::path& p) { std::ofstream(p) << "x"; };
  for (const long long s : {0LL, 2LL, 10LL}) {
    touch(d.frame_path(s, Camera::kLeft));
    touch(d.frame_path(s, Camera::kRight));
  }
  touch(d.frame_path(1, Camera::kLeft));  // no right frame: not a frame step
  touch(d.frame_path(5, Camera::kRight));
  for (const char* junk : {"abcdef_left.png", "00001_left.png", "00001_right.png", "000003_left.png.tmp",
                           "000004_left.jpg", "_left.png", "0000000000000000000000000_left.png",
                           "0000000000000000000000000_right.png"}) {
    touch(dir / "ds" / "frames" / junk);
  }
  EXPECT_EQ(d.frame_steps(), (std::vector<long long>{0, 2, 10}));

  fs::create_directory(dir / "ds" / "maps");
  for (const long long s : {5LL, 1LL, 12LL}) touch(d.map_path(s));
  // An atomic write in progress, and other files.
  touch(dir / "ds" / "maps" / ".000002.pcd.tmp123-0.pcd");
  touch(dir / "ds" / "maps" / "notes.txt");
  touch(dir / "ds" / "maps" / "000003.ply");
  // Not the name of its step: a second step 5 (and 12), or a 7-digit step under 1e6.
  touch(dir / "ds" / "maps" / "0000005.pcd");
  touch(dir / "ds" / "maps" / "0000000012.pcd");
  touch(dir / "ds" / "maps" / "0000007.pcd");
  touch(dir / "ds" / "maps" / "1234567.pcd");  // step 1234567's own name
  EXPECT_EQ(d.map_steps(), (std::vector<long long>{1, 5, 12, 1234567}));
}

TEST(Dataset, InfoRecordsThePlanAndRoverHashesWhenKnown) {
  const TempDir dir;
  const fs::path path = dir / "dataset.yaml";
  // Unknown hashes are not written, and an old file without them reads with them empty.
  write_dataset_info(sample_info(), path);
  EXPECT_THAT(read_file(path), ::testing::Not(HasSubstr("sha256")));
  EXPECT_EQ(read_dataset_info(path).plan_sha256, "");
  EXPECT_EQ(read_dataset_info(path).rover_sha256, "");

  DatasetInfo info = sample_info();
  info.plan_sha256 = std::string(64, 'a');
  info.rover_sha256 = "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";
  write_dataset_info(info, path);
  const DatasetInfo back = read_dataset_info(path);
  expect_same_info(back, info);

  for (const char* bad : {"abc", "E3B0C44298FC1C149AFBF4C8996FB92427AE41E4649B934CA495991B7852B855", "[1]"}) {
    std::ofstream(path) << "source: simulation\nplan_sha256: " << bad << "\n";
    const InputError e = expect_input_error([&] { read_dataset_info(path); });
    EXPECT_THAT(e.message(), HasSubstr("'plan_sha256'")) << bad;
    EXPECT_EQ(e.line(), 2) << bad;
  }
}

TEST(Dataset, UtcTimestampFormat) {
  EXPECT_THAT(utc_timestamp(),
              MatchesRegex("20[0-9]{2}-[01][0-9]-[0-3][0-9]T[0-2][0-9]:[0-5][0-9]:[0-6][0-9]\\.[0-9]{3}Z"));
}

// ---------------------------------------------------------------------------------------------
// Atomic outputs

TEST(AtomicFile, CommitRenamesTheTemporary) {
  const TempDir dir;
  const fs::path target = dir / "out.yaml";
  {
    AtomicFile f(target);
    f.stream() << "a: 1\n";
    // Before commit: only the temporary, beside the target, keeping its extension.
    const auto entries = dir.entries();
    ASSERT_EQ(entries.size(), 1u);
    EXPECT_THAT(entries[0], StartsWith(".out.yaml.tmp"));
    EXPECT_EQ(f.temp_path().parent_path(), target.parent_path());
    EXPECT_EQ(f.temp_path().extension(), ".yaml");
    EXPECT_FALSE(fs::exists(target));
    f.commit();
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.yaml"});
  }
  EXPECT_EQ(read_file(target), "a: 1\n");
}

TEST(AtomicFile, DestructorWithoutCommitLeavesNothing) {
  const TempDir dir;
  {
    AtomicFile f(dir / "out.csv");
    f.stream() << "half,written\n";
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicFile, AnExistingTargetSurvivesAFailedWrite) {
  const TempDir dir;
  const auto target = dir.write("out.txt", "old\n");
  EXPECT_THROW(write_text_atomically(target,
                                     [](std::ostream& out) {
                                       out << "new, half";
                                       throw ComputationError("no convergence");
                                     }),
               ComputationError);
  EXPECT_EQ(read_file(target), "old\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.txt"});
  write_text_atomically(target, [](std::ostream& out) { out << "new\n"; });
  EXPECT_EQ(read_file(target), "new\n");
}

TEST(AtomicFile, StreamUsesTheClassicLocale) {
  struct Punct : std::numpunct<char> {
    char do_decimal_point() const override { return ','; }
    char do_thousands_sep() const override { return '.'; }
    std::string do_grouping() const override { return "\3"; }
  };
  const std::locale saved = std::locale::global(std::locale(std::locale::classic(), new Punct));
  const TempDir dir;
  write_text_atomically(dir / "n.txt", [](std::ostream& out) { out << 1234567 << ' ' << 2.5; });
  ::testing::internal::CaptureStdout();
  write_text_output("-", [](std::ostream& out) { out << 1234567 << ' ' << 2.5; });
  const std::string out = ::testing::internal::GetCapturedStdout();
  std::locale::global(saved);
  EXPECT_EQ(read_file(dir / "n.txt"), "1234567 2.5");
  EXPECT_EQ(out, "1234567 2.5");
}

TEST(AtomicFile, BadTargets) {
  const TempDir dir;
  const OutputError d = expect_error<OutputError>([&] { AtomicFile f(dir.path()); });
  EXPECT_THAT(d.message(), HasSubstr("directory"));
  const OutputError n = expect_error<OutputError>([&] { AtomicFile f(dir / "nodir" / "x.txt"); });
  EXPECT_EQ(n.file(), (dir / "nodir" / "x.txt").string());
  EXPECT_THROW(AtomicFile f(""), OutputError);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicFile, DiskFullIsAnOutputErrorAndLeavesNothing) {
  const TempDir dir;
  const auto target = dir.write("big.txt", "old\n");
  const std::string chunk(1000, 'x');
  {
    const FileSizeLimit limit(8 * 1024);
    const OutputError e = expect_error<OutputError>([&] {
      write_text_atomically(target, [&](std::ostream& out) {
        for (int i = 0; i < 100; ++i) out << chunk << '\n';
      });
    });
    EXPECT_EQ(e.file(), target.string());
  }
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"big.txt"});
  EXPECT_EQ(read_file(target), "old\n");
}

TEST(AtomicFile, WritePathAtomically) {
  const TempDir dir;
  const fs::path target = dir / "img.png";
  fs::path seen;
  write_path_atomically(target, [&](const fs::path& tmp) {
    seen = tmp;
    std::ofstream(tmp, std::ios::binary) << "content";
  });
  EXPECT_EQ(seen.extension(), ".png");  // format-by-extension writers choose the right format
  EXPECT_EQ(read_file(target), "content");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"img.png"});
  // A writer that writes nothing is an error, and leaves nothing.
  const OutputError e = expect_error<OutputError>([&] { write_path_atomically(dir / "none.png", [](const fs::path&) {}); });
  EXPECT_THAT(e.message(), HasSubstr("no output"));
  // A writer that throws leaves nothing either.
  EXPECT_THROW(write_path_atomically(dir / "t.png",
                                     [](const fs::path& tmp) {
                                       std::ofstream(tmp) << "half";
                                       throw OutputError("encoder failed");
                                     }),
               OutputError);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"img.png"});
}

TEST(AtomicFile, WriteTextOutputToStdoutAndFile) {
  const TempDir dir;
  ::testing::internal::CaptureStdout();
  write_text_output("-", [](std::ostream& out) { out << "# timestamp tx ty tz qx qy qz qw\n1 2\n"; });
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "# timestamp tx ty tz qx qy qz qw\n1 2\n");
  EXPECT_TRUE(dir.entries().empty());
  // A writer that fails writes nothing to stdout (the output is built first).
  ::testing::internal::CaptureStdout();
  EXPECT_THROW(write_text_output("-",
                                 [](std::ostream& out) {
                                   out << "partial";
                                   throw ComputationError("failed");
                                 }),
               ComputationError);
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
  write_text_output((dir / "f.txt").string(), [](std::ostream& out) { out << "file"; });
  EXPECT_EQ(read_file(dir / "f.txt"), "file");
}

TEST(AtomicFile, InputsAndStdin) {
  const TempDir dir;
  EXPECT_TRUE(is_stdio("-"));
  EXPECT_FALSE(is_stdio("-x"));
  EXPECT_FALSE(is_stdio(""));
  EXPECT_EQ(display_name("-"), "<stdin>");
  EXPECT_EQ(display_name("a/b.csv"), "a/b.csv");
  const auto p = dir.write("in.txt", std::string("bin\0ary\r\n", 9));
  EXPECT_EQ(read_input_text(p.string()), std::string("bin\0ary\r\n", 9));
  {
    const StdinFrom in("from stdin\n");
    EXPECT_EQ(read_input_text("-"), "from stdin\n");
  }
  const InputError m = expect_input_error([&] { open_input(dir / "none.txt"); });
  EXPECT_EQ(m.describe(), "no such file, in " + (dir / "none.txt").string());
  const InputError d = expect_input_error([&] { read_input_text(dir.path().string()); });
  EXPECT_THAT(d.message(), HasSubstr("directory"));
  std::ifstream in = open_input(p);
  EXPECT_TRUE(in.good());
}

}  // namespace
}  // namespace roverkit::io
