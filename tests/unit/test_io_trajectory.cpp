// Unit tests of trajectory files (io/trajectory_io): TUM text, KITTI poses (with the real KITTI
// sequence 00 ground truth from the shared data) and the planar covariance sidecar.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "pose_matchers.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/trajectory_io.hpp"
#include "roverkit_test_config.hpp"
#include "temp_dir.hpp"

namespace roverkit::io {
namespace {

using roverkit::testing::expect_error;
using roverkit::testing::expect_input_error;
using roverkit::testing::FileSizeLimit;

using roverkit::testing::PoseNear;
using roverkit::testing::PoseTolerance;
using roverkit::testing::read_file;
using roverkit::testing::TempDir;
using roverkit::testing::test_poses;
using ::testing::HasSubstr;

constexpr PoseTolerance kTight{1e-12, 1e-12};

const std::string kKittiGt = std::string(ROVERKIT_SHARED_DATA_DIR) + "/trajectories/KITTI_00_gt.txt";
const std::string kKittiTimes =
    std::string(ROVERKIT_SHARED_DATA_DIR) + "/trajectories/KITTI_00_gt_times.txt";

Trajectory random_trajectory(unsigned seed, int n) {
  const auto poses = test_poses(seed, n);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> dt(0.001, 0.5);
  Trajectory t;
  double stamp = 1.7e9 + 0.123456789;
  for (const auto& T : poses) {
    t.push_back(stamp, T);
    stamp += dt(rng);
  }
  return t;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

// ---------------------------------------------------------------------------------------------
// TUM

TEST(Tum, RoundTripThroughAStream) {
  const Trajectory t = random_trajectory(1, 200);
  std::stringstream s;
  write_tum(t, s);
  const Trajectory back = read_tum(s, "t.tum");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back.stamps[i], t.stamps[i]) << "pose " << i;
    EXPECT_THAT(back.poses[i], PoseNear(t.poses[i], kTight)) << "pose " << i;
    EXPECT_EQ(back.poses[i].translation(), t.poses[i].translation()) << "pose " << i;
  }
}

TEST(Tum, WrittenTextIsSelfDescribingAndCanonical) {
  Trajectory t;
  // A rotation whose quaternion Eigen would give with w < 0 for some inputs: 180 degrees and more.
  t.push_back(0, Eigen::Isometry3d::Identity());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(3.0, Eigen::Vector3d(0.2, -0.3, 0.9).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.1, -2, 3.5);
  t.push_back(1, T);
  t.push_back(2, pose_from_tq(Eigen::Vector3d::Zero(), Eigen::Quaterniond(-0.5, 0.5, 0.5, 0.5)));
  std::ostringstream out;
  write_tum(t, out);
  const auto lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "# timestamp tx ty tz qx qy qz qw");
  EXPECT_EQ(lines[1], "0 0 0 0 0 0 0 1");
  std::vector<std::string_view> tok;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    split_whitespace(lines[i], tok);
    ASSERT_EQ(tok.size(), 8u) << lines[i];
    EXPECT_GE(parse_double(tok[7], "qw", "", 0), 0.0) << lines[i];
  }
  EXPECT_EQ(lines[3], "2 0 0 0 -0.5 -0.5 -0.5 0.5");
}

TEST(Tum, RoundTripThroughAFile) {
  const TempDir dir;
  const Trajectory t = random_trajectory(2, 20);
  const std::string path = (dir / "trajectory.tum").string();
  write_tum(t, path);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"trajectory.tum"});  // no temporary left
  const Trajectory back = read_tum(path);
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back.stamps[i], t.stamps[i]);
    EXPECT_THAT(back.poses[i], PoseNear(t.poses[i], kTight)) << "pose " << i;
  }
}

TEST(Tum, CommentsBlankLinesAndNormalisation) {
  std::istringstream in(
      "# estimate\n"
      "\n"
      "1.0 1 2 3 0 0 0 1\n"
      "   # indented comment\n"
      "2.5\t4 5 6  0 0 0.6 0.8\r\n"
      "3 0 0 0 0 0 0 0.995\n");  // within 1e-2 of unit norm: normalised
  const Trajectory t = read_tum(in, "t.tum");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t.stamps, (std::vector<double>{1.0, 2.5, 3.0}));
  EXPECT_EQ(t.poses[0].translation(), Eigen::Vector3d(1, 2, 3));
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.linear() = Eigen::AngleAxisd(2 * std::atan2(0.6, 0.8), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  expected.translation() = Eigen::Vector3d(4, 5, 6);
  EXPECT_THAT(t.poses[1], PoseNear(expected, kTight));
  EXPECT_TRUE(t.poses[2].linear().isApprox(Eigen::Matrix3d::Identity(), 1e-15));
}

TEST(Tum, EmptyInputIsAnEmptyTrajectory) {
  std::istringstream in("# timestamp tx ty tz qx qy qz qw\n");
  EXPECT_TRUE(read_tum(in, "e.tum").empty());
}

struct BadTumCase {
  const char* name;
  const char* bad_line;
  const char* message;
};

class TumBadLine : public ::testing::TestWithParam<BadTumCase> {};

TEST_P(TumBadLine, IsAnInputErrorWithTheLine) {
  const BadTumCase& c = GetParam();
  const std::string text = std::string("# header\n0 0 0 0 0 0 0 1\n\n") + c.bad_line + "\n5 0 0 0 0 0 0 1\n";
  std::istringstream in(text);
  const InputError e = expect_input_error([&] { read_tum(in, "est.tum"); });
  EXPECT_EQ(e.file(), "est.tum");
  EXPECT_EQ(e.line(), 4);
  EXPECT_THAT(e.message(), HasSubstr(c.message));
}

INSTANTIATE_TEST_SUITE_P(
    Tum, TumBadLine,
    ::testing::Values(BadTumCase{"seven_numbers", "1 0 0 0 0 0 1", "expected 8 numbers"},
                      BadTumCase{"nine_numbers", "1 0 0 0 0 0 0 1 7", "got 9"},
                      BadTumCase{"nan_translation", "1 nan 0 0 0 0 0 1", "tx"},
                      BadTumCase{"nan_stamp", "nan 0 0 0 0 0 0 1", "timestamp"},
                      BadTumCase{"inf_quaternion", "1 0 0 0 0 0 0 inf", "qw"},
                      BadTumCase{"garbage", "1 0 0 zero 0 0 0 1", "tz"},
                      BadTumCase{"non_unit_quaternion", "1 0 0 0 0 0 0 1.1", "quaternion norm"},
                      BadTumCase{"zero_quaternion", "1 0 0 0 0 0 0 0", "quaternion norm"},
                      BadTumCase{"repeated_stamp", "0 1 1 1 0 0 0 1", "time order"},
                      BadTumCase{"earlier_stamp", "-1 1 1 1 0 0 0 1", "time order"}),
    [](const ::testing::TestParamInfo<BadTumCase>& p) { return std::string(p.param.name); });

TEST(Tum, NonFinitePosesAreNeverWritten) {
  // The readers reject non-finite values, so the writers refuse them too (exit 1, no file).
  Trajectory t;
  t.push_back(0.0, Eigen::Isometry3d::Identity());
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::numeric_limits<double>::infinity();
  t.push_back(1.0, bad);
  std::ostringstream out;
  EXPECT_THROW(write_tum(t, out), ComputationError);
  EXPECT_THROW(write_kitti(t, out), ComputationError);
  EXPECT_TRUE(out.str().empty());
  std::vector<PlanarCovarianceRow> cov(1);
  cov[0].covariance = Eigen::Matrix3d::Identity();
  cov[0].covariance(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(write_planar_covariance(cov, out), ComputationError);
  EXPECT_TRUE(out.str().empty());
}

TEST(Tum, MissingFile) {
  const TempDir dir;
  const InputError e = expect_input_error([&] { read_tum((dir / "nosuch.tum").string()); });
  EXPECT_THAT(e.file(), HasSubstr("nosuch.tum"));
}

// ---------------------------------------------------------------------------------------------
// KITTI

TEST(Kitti, ReadsSequence00GroundTruth) {
  const Trajectory t = read_kitti(kKittiGt);
  ASSERT_EQ(t.size(), 4541u);
  EXPECT_EQ(t.stamps.front(), 0.0);
  EXPECT_EQ(t.stamps[1], 1.0);
  EXPECT_EQ(t.stamps.back(), 4540.0);
  // Line 1: identity (to 7 digits). Line 2, from the file:
  // 9.999978e-01 5.272628e-04 -2.066935e-03 -4.690294e-02 -5.296506e-04 9.999992e-01
  // -1.154865e-03 -2.839928e-02 2.066324e-03 1.155958e-03 9.999971e-01 8.586941e-01
  EXPECT_THAT(t.poses[0], PoseNear(Eigen::Isometry3d::Identity(), PoseTolerance{1e-6, 1e-12}));
  EXPECT_EQ(t.poses[1].translation(), Eigen::Vector3d(-4.690294e-02, -2.839928e-02, 8.586941e-01));
  Eigen::Matrix3d R1;
  R1 << 9.999978e-01, 5.272628e-04, -2.066935e-03, -5.296506e-04, 9.999992e-01, -1.154865e-03,
      2.066324e-03, 1.155958e-03, 9.999971e-01;
  EXPECT_LT((t.poses[1].linear() - R1).cwiseAbs().maxCoeff(), 2e-6);
  for (std::size_t i = 0; i < t.size(); i += 97) {
    const Eigen::Matrix3d R = t.poses[i].linear();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14) << i;
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14) << i;
  }
}

TEST(Kitti, ReadsTheFirstLinesWithTimes) {
  // The first 5 poses and the first 5 stamps, copied to a temporary directory.
  const TempDir dir;
  std::ifstream gt(kKittiGt), times(kKittiTimes);
  ASSERT_TRUE(gt && times);
  std::string poses5, times5, line;
  for (int i = 0; i < 5 && std::getline(gt, line); ++i) poses5 += line + "\n";
  for (int i = 0; i < 5 && std::getline(times, line); ++i) times5 += line + "\n";
  const auto p = dir.write("poses.txt", poses5);
  const auto s = dir.write("times.txt", times5);
  const Trajectory t = read_kitti(p.string(), s.string());
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t.stamps[0], 0.0);
  EXPECT_EQ(t.stamps[1], 1.037359e-01);
  EXPECT_EQ(t.stamps[2], 2.073381e-01);
  EXPECT_EQ(t.poses[1].translation().z(), 8.586941e-01);
}

TEST(Kitti, FullSequenceWithTimes) {
  const Trajectory t = read_kitti(kKittiGt, kKittiTimes);
  ASSERT_EQ(t.size(), 4541u);
  EXPECT_EQ(t.stamps[1], 1.037359e-01);
  for (std::size_t i = 1; i < t.size(); ++i) ASSERT_GT(t.stamps[i], t.stamps[i - 1]) << i;
}

TEST(Kitti, TimesCountMismatch) {
  const TempDir dir;
  std::ifstream gt(kKittiGt);
  std::string poses3, line;
  for (int i = 0; i < 3 && std::getline(gt, line); ++i) poses3 += line + "\n";
  const auto p = dir.write("poses.txt", poses3);
  const InputError e = expect_input_error([&] { read_kitti(p.string(), kKittiTimes); });
  EXPECT_EQ(e.file(), kKittiTimes);
  EXPECT_THAT(e.message(), HasSubstr("4541 timestamps for 3 poses"));
  const auto few = dir.write("few.txt", "0\n0.1\n");
  const InputError f = expect_input_error([&] { read_kitti(p.string(), few.string()); });
  EXPECT_THAT(f.message(), HasSubstr("2 timestamps for 3 poses"));
}

TEST(Kitti, BadTimesFile) {
  const TempDir dir;
  const auto p = dir.write("p.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n");
  const auto back = dir.write("t.txt", "0.5\n0.5\n");
  const InputError e = expect_input_error([&] { read_kitti(p.string(), back.string()); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_THAT(e.message(), HasSubstr("increase"));
  const auto nan = dir.write("n.txt", "0\nnan\n");
  EXPECT_EQ(expect_input_error([&] { read_kitti(p.string(), nan.string()); }).line(), 2);
  EXPECT_THROW(read_kitti(p.string(), (dir / "missing.txt").string()), InputError);
}

TEST(Kitti, WriteReadRoundTrip) {
  const Trajectory t = random_trajectory(3, 50);
  std::stringstream s;
  write_kitti(t, s);
  const Trajectory back = read_kitti(s, "k.txt");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back.stamps[i], static_cast<double>(i));  // KITTI has no stamps: the row index
    EXPECT_THAT(back.poses[i], PoseNear(t.poses[i], kTight)) << "pose " << i;
  }
  EXPECT_EQ(lines_of(s.str()).size(), t.size());
}

TEST(Kitti, BadLines) {
  {
    std::istringstream in("1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
    const InputError e = expect_input_error([&] { read_kitti(in, "k.txt"); });
    EXPECT_EQ(e.line(), 2);
    EXPECT_THAT(e.message(), HasSubstr("expected 12 numbers"));
  }
  {
    std::istringstream in("1 0 0 0 0 1 0 0 0 0 1 nan\n");
    EXPECT_EQ(expect_input_error([&] { read_kitti(in, "k.txt"); }).line(), 1);
  }
  {  // scaled: not a rotation
    std::istringstream in("\n2 0 0 0 0 2 0 0 0 0 2 0\n");
    const InputError e = expect_input_error([&] { read_kitti(in, "k.txt"); });
    EXPECT_EQ(e.line(), 2);
    EXPECT_THAT(e.message(), HasSubstr("not a rotation"));
  }
  {  // a reflection is orthonormal but not a rotation
    std::istringstream in("1 0 0 0 0 1 0 0 0 0 -1 0\n");
    EXPECT_EQ(expect_input_error([&] { read_kitti(in, "k.txt"); }).line(), 1);
  }
  {  // small rounding (7 digits) is repaired to an exact rotation
    std::istringstream in("0.9999999 0.0001 0 0 -0.0001 1.0000001 0 0 0 0 1 0\n");
    const Trajectory t = read_kitti(in, "k.txt");
    ASSERT_EQ(t.size(), 1u);
    const Eigen::Matrix3d R = t.poses[0].linear();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  }
}

// ---------------------------------------------------------------------------------------------
// Planar covariance sidecar

TEST(CovarianceSidecar, PathBesideTheTrajectory) {
  EXPECT_EQ(covariance_sidecar_path("traj.tum"), std::filesystem::path("traj.cov.csv"));
  EXPECT_EQ(covariance_sidecar_path("out/run1/trajectory.tum"),
            std::filesystem::path("out/run1/trajectory.cov.csv"));
  EXPECT_EQ(covariance_sidecar_path("noext"), std::filesystem::path("noext.cov.csv"));
}

std::vector<PlanarCovarianceRow> sample_rows() {
  std::vector<PlanarCovarianceRow> rows;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (long long step = 0; step < 30; step += 1 + (step % 3)) {
    Eigen::Matrix3d A;
    for (int k = 0; k < 9; ++k) A(k / 3, k % 3) = n(rng) * 1e-2;
    PlanarCovarianceRow r;
    r.step = step;
    r.alpha_rad = 0.37 * static_cast<double>(step) + n(rng) * 1e-3;
    r.covariance = A * A.transpose();
    // Exactly symmetric (a vectorised product need not be): the file holds the upper triangle.
    r.covariance.triangularView<Eigen::StrictlyLower>() = r.covariance.transpose();
    rows.push_back(r);
  }
  return rows;
}

TEST(CovarianceSidecar, RoundTripIsExact) {
  const auto rows = sample_rows();
  std::stringstream s;
  write_planar_covariance(rows, s);
  EXPECT_EQ(lines_of(s.str()).front(), "step,alpha,cov00,cov01,cov02,cov11,cov12,cov22");
  const auto back = read_planar_covariance(s, "t.cov.csv");
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].step, rows[i].step);
    EXPECT_EQ(back[i].alpha_rad, rows[i].alpha_rad);
    // The upper triangle is written; the matrix read back is symmetric and exactly equal.
    EXPECT_EQ(back[i].covariance, rows[i].covariance) << "row " << i;
    EXPECT_EQ(back[i].covariance, back[i].covariance.transpose());
  }
}

TEST(CovarianceSidecar, RoundTripThroughAFile) {
  const TempDir dir;
  const auto rows = sample_rows();
  const auto path = covariance_sidecar_path(dir / "trajectory.tum");
  {
    std::ofstream out(path);
    write_planar_covariance(rows, out);
  }
  const auto back = read_planar_covariance(path.string());
  ASSERT_EQ(back.size(), rows.size());
  EXPECT_EQ(back.back().covariance, rows.back().covariance);
}

TEST(CovarianceSidecar, BadInput) {
  const std::string header = "step,alpha,cov00,cov01,cov02,cov11,cov12,cov22\n";
  const auto read = [&](const std::string& text) {
    std::istringstream in(text);
    return read_planar_covariance(in, "t.cov.csv");
  };
  {
    const InputError e = expect_input_error([&] { read("step,alpha,cov00\n0,0,1\n"); });
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.file(), "t.cov.csv");
  }
  {
    const InputError e = expect_input_error([&] { read(header + "0,0,1,0,0,1,0,1\n1,0.1,-1,0,0,1,0,1\n"); });
    EXPECT_EQ(e.line(), 3);
    EXPECT_THAT(e.message(), HasSubstr("negative variance"));
  }
  {
    const InputError e = expect_input_error([&] { read(header + "3,0,1,0,0,1,0,1\n3,0.1,1,0,0,1,0,1\n"); });
    EXPECT_EQ(e.line(), 3);
    EXPECT_THAT(e.message(), HasSubstr("steps must increase"));
  }
  {
    const InputError e = expect_input_error([&] { read(header + "0,0,1,0,0,nan,0,1\n"); });
    EXPECT_EQ(e.line(), 2);
    EXPECT_THAT(e.message(), HasSubstr("cov11"));
  }
  {
    const InputError e = expect_input_error([&] { read(header + "0,0,1,0,0,1,0\n"); });
    EXPECT_EQ(e.line(), 2);
  }
  {
    const InputError e = expect_input_error([&] { read(header + "1.5,0,1,0,0,1,0,1\n"); });
    EXPECT_THAT(e.message(), HasSubstr("step"));
  }
  EXPECT_TRUE(read(header).empty());
  EXPECT_THROW(read(""), InputError);
}

// ---------------------------------------------------------------------------------------------
// A trajectory with its sidecar (write_tum_with_sidecar): the sidecar never describes another
// trajectory (review: an ekf run's t.cov.csv stayed beside a later dead-reckoning t.tum, and
// evaluate-trajectory took it for that trajectory's covariance).

// `n` poses one metre apart along x (short TUM lines), and `n` covariance rows of 17-digit
// numbers (long lines), for the full-disk test below.
Trajectory line_trajectory(int n) {
  Trajectory t;
  for (int k = 0; k < n; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = k;
    t.push_back(k, T);
  }
  return t;
}
std::vector<PlanarCovarianceRow> rows_for(const Trajectory& t) {
  std::vector<PlanarCovarianceRow> rows;
  for (std::size_t k = 0; k < t.size(); ++k) {
    PlanarCovarianceRow r;
    r.step = static_cast<long long>(k);
    r.alpha_rad = 0.1234567890123 * static_cast<double>(k);
    r.covariance = Eigen::Matrix3d::Identity() * (1.0 / 3.0 + static_cast<double>(k));
    r.covariance(0, 1) = r.covariance(1, 0) = 1.0 / 7.0;
    rows.push_back(r);
  }
  return rows;
}

TEST(TumWithSidecar, WritesBothFiles) {
  const TempDir dir;
  const Trajectory t = random_trajectory(3, 12);
  const auto rows = rows_for(t);
  const std::string out = (dir / "t.tum").string();
  EXPECT_EQ(write_tum_with_sidecar(t, &rows, out), SidecarOutcome::kWritten);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"t.cov.csv", "t.tum"}));  // no temporaries
  EXPECT_EQ(read_tum(out).size(), t.size());
  const auto back = read_planar_covariance((dir / "t.cov.csv").string());
  ASSERT_EQ(back.size(), rows.size());
  EXPECT_EQ(back.back().covariance, rows.back().covariance);
}

TEST(TumWithSidecar, ATrajectoryWithoutCovarianceRemovesAnEarlierSidecar) {
  const TempDir dir;
  const Trajectory t = random_trajectory(4, 6);
  const auto rows = rows_for(t);
  const std::string out = (dir / "t.tum").string();
  ASSERT_EQ(write_tum_with_sidecar(t, &rows, out), SidecarOutcome::kWritten);
  EXPECT_EQ(write_tum_with_sidecar(t, nullptr, out), SidecarOutcome::kRemoved);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"t.tum"}));
  EXPECT_EQ(write_tum_with_sidecar(t, nullptr, out), SidecarOutcome::kNone);  // nothing to remove
  // A symlink at the sidecar's path is removed itself (its target is left alone).
  const auto target = dir.write("elsewhere.csv", "x\n");
  std::filesystem::create_symlink(target, dir / "t.cov.csv");
  EXPECT_EQ(write_tum_with_sidecar(t, nullptr, out), SidecarOutcome::kRemoved);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"elsewhere.csv", "t.tum"}));
}

TEST(TumWithSidecar, ADirectoryAtTheSidecarPathIsLeft) {
  const TempDir dir;
  std::filesystem::create_directory(dir / "t.cov.csv");
  EXPECT_EQ(write_tum_with_sidecar(random_trajectory(5, 3), nullptr, (dir / "t.tum").string()),
            SidecarOutcome::kNone);
  EXPECT_TRUE(std::filesystem::is_directory(dir / "t.cov.csv"));
}

TEST(TumWithSidecar, AFailureBeforeRenamingReplacesNothing) {
  const TempDir dir;
  const Trajectory t = random_trajectory(6, 5);
  auto rows = rows_for(t);
  const std::string out = (dir / "t.tum").string();
  ASSERT_EQ(write_tum_with_sidecar(t, &rows, out), SidecarOutcome::kWritten);
  const std::string tum = read_file(dir / "t.tum"), cov = read_file(dir / "t.cov.csv");
  rows[2].covariance(1, 1) = std::numeric_limits<double>::quiet_NaN();
  const Trajectory other = line_trajectory(static_cast<int>(t.size()));
  EXPECT_THROW(write_tum_with_sidecar(other, &rows, out), ComputationError);
  EXPECT_EQ(read_file(dir / "t.tum"), tum);
  EXPECT_EQ(read_file(dir / "t.cov.csv"), cov);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"t.cov.csv", "t.tum"}));
  // One covariance row per pose, or it is a bug of the caller.
  rows.pop_back();
  rows[2].covariance(1, 1) = 1.0;
  EXPECT_THROW(write_tum_with_sidecar(t, &rows, out), InternalError);
  EXPECT_EQ(read_file(dir / "t.tum"), tum);
}

TEST(TumWithSidecar, ASidecarThatCannotBeWrittenTakesTheEarlierOneAway) {
  const TempDir dir;
  const std::string out = (dir / "t.tum").string();
  dir.write("t.cov.csv", "step,alpha,cov00,cov01,cov02,cov11,cov12,cov22\n");  // an earlier one
  const Trajectory t = line_trajectory(200);
  const auto rows = rows_for(t);
  std::ostringstream tum, cov;
  write_tum(t, tum);
  write_planar_covariance(rows, cov);
  ASSERT_LT(tum.str().size() + 100, cov.str().size());
  {
    // A full disk after the trajectory: it is in place, the sidecar is not, nor the old one.
    const FileSizeLimit limit(tum.str().size() + 100);
    expect_error<OutputError>([&] { write_tum_with_sidecar(t, &rows, out); });
  }
  EXPECT_EQ(read_file(dir / "t.tum"), tum.str());
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"t.tum"}));
}

TEST(TumWithSidecar, NothingBesideASpecialOutput) {
  const TempDir dir;
  std::filesystem::create_symlink("/dev/null", dir / "t.tum");
  const Trajectory t = random_trajectory(7, 4);
  const auto rows = rows_for(t);
  EXPECT_EQ(write_tum_with_sidecar(t, &rows, (dir / "t.tum").string()), SidecarOutcome::kDropped);
  EXPECT_EQ(write_tum_with_sidecar(t, nullptr, (dir / "t.tum").string()), SidecarOutcome::kNone);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"t.tum"}));
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "t.tum"));
}

}  // namespace
}  // namespace roverkit::io
