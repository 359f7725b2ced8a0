// Unit tests of range maps on disk (io/range_map_io through PCL, io/pcd_header): PCD binary and
// ascii, PLY, the real bunny scans of the shared data, corrupt and truncated files, and the
// atomic-write guarantees (no NaN written, no empty map written, no temporary left behind).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/range_map.hpp"
#include "roverkit/io/pcd_header.hpp"
#include "roverkit/io/ply_camera.hpp"
#include "roverkit/io/ply_header.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit_test_config.hpp"
#include "temp_dir.hpp"

namespace roverkit::io {
namespace {

using roverkit::testing::expect_error;
using roverkit::testing::expect_input_error;
using roverkit::testing::FileSizeLimit;

namespace fs = std::filesystem;
using roverkit::testing::read_file;
using roverkit::testing::TempDir;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kBun0 = std::string(ROVERKIT_SHARED_DATA_DIR) + "/bunny/pcl_test/bun0.pcd";
const std::string kBun000 = std::string(ROVERKIT_SHARED_DATA_DIR) + "/bunny/bun000.ply";
constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

RangeMap random_map(unsigned seed, int n, bool intensity, bool sigma) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-5.f, 5.f);
  std::uniform_real_distribution<float> grey(0.f, 255.f);
  std::uniform_real_distribution<float> s(0.001f, 0.1f);
  RangeMap m;
  m.points.resize(3, n);
  for (int i = 0; i < n; ++i) {
    m.points.col(i) = Eigen::Vector3f(u(rng), u(rng), u(rng));
    if (intensity) m.intensity.push_back(grey(rng));
    if (sigma) m.sigma.push_back(s(rng));
  }
  // Awkward values: tiny, negative zero, large.
  if (n >= 3) {
    m.points.col(0) = Eigen::Vector3f(1e-30f, -0.f, 3.0e7f);
    m.points.col(1) = Eigen::Vector3f(0.1f, 1.f / 3.f, -123.456f);
  }
  return m;
}

void expect_same_map(const RangeMap& a, const RangeMap& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.sigma, b.sigma);
}

// The PCD header as text (up to and including the DATA line).
std::string pcd_header_text(const std::string& path) {
  const std::string all = read_file(path);
  const auto pos = all.find("DATA ");
  return pos == std::string::npos ? all : all.substr(0, all.find('\n', pos) + 1);
}

std::string binary_pcd(const std::string& fields, int points, const std::vector<float>& values) {
  std::ostringstream h;
  int nfields = 1;
  for (const char c : fields) nfields += c == ' ';
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " << fields << "\nSIZE";
  for (int i = 0; i < nfields; ++i) h << " 4";
  h << "\nTYPE";
  for (int i = 0; i < nfields; ++i) h << " F";
  h << "\nCOUNT";
  for (int i = 0; i < nfields; ++i) h << " 1";
  h << "\nWIDTH " << points << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points
    << "\nDATA binary\n";
  std::string s = h.str();
  s.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
  return s;
}

// ---------------------------------------------------------------------------------------------
// Round trips

TEST(CloudFormat, Parse) {
  EXPECT_EQ(parse_cloud_format("pcd"), CloudFormat::kPcdBinary);
  EXPECT_EQ(parse_cloud_format("pcd-ascii"), CloudFormat::kPcdAscii);
  EXPECT_EQ(parse_cloud_format("ply"), CloudFormat::kPly);
  const UsageError e = expect_error<UsageError>([] { parse_cloud_format("las"); });
  EXPECT_THAT(e.message(), HasSubstr("'las'"));
  EXPECT_THROW(parse_cloud_format("PCD"), UsageError);
}

struct RoundTripCase {
  CloudFormat format;
  bool intensity;
  bool sigma;
};

class CloudRoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(CloudRoundTrip, ValuesComeBackExactly) {
  const RoundTripCase& c = GetParam();
  const TempDir dir;
  const RangeMap m = random_map(17, 500, c.intensity, c.sigma);
  const std::string name = c.format == CloudFormat::kPly ? "map.ply" : "map.pcd";
  const std::string path = (dir / name).string();
  write_range_map(m, path, c.format);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{name});  // no temporary left
  const RangeMap back = read_range_map(path);
  expect_same_map(back, m);
  EXPECT_EQ(back.has_intensity(), c.intensity);
  EXPECT_EQ(back.has_sigma(), c.sigma);

  const std::string text = read_file(path);
  if (c.format == CloudFormat::kPly) {
    EXPECT_EQ(text.substr(0, 4), "ply\n");
  } else {
    const std::string header = pcd_header_text(path);
    EXPECT_THAT(header, HasSubstr(c.format == CloudFormat::kPcdAscii ? "DATA ascii" : "DATA binary\n"));
    std::string fields = "FIELDS x y z";
    if (c.intensity) fields += " intensity";
    if (c.sigma) fields += " sigma";
    EXPECT_THAT(header, HasSubstr(fields + "\n"));
    EXPECT_THAT(header, HasSubstr("POINTS 500\n"));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Formats, CloudRoundTrip,
    ::testing::Values(RoundTripCase{CloudFormat::kPcdBinary, false, false},
                      RoundTripCase{CloudFormat::kPcdBinary, true, false},
                      RoundTripCase{CloudFormat::kPcdBinary, false, true},
                      RoundTripCase{CloudFormat::kPcdBinary, true, true},
                      RoundTripCase{CloudFormat::kPcdAscii, false, false},
                      RoundTripCase{CloudFormat::kPcdAscii, true, true},
                      RoundTripCase{CloudFormat::kPly, false, false},
                      RoundTripCase{CloudFormat::kPly, true, true}),
    [](const ::testing::TestParamInfo<RoundTripCase>& p) {
      const char* f = p.param.format == CloudFormat::kPly        ? "ply"
                      : p.param.format == CloudFormat::kPcdAscii ? "pcd_ascii"
                                                                 : "pcd_binary";
      return std::string(f) + (p.param.intensity ? "_intensity" : "") + (p.param.sigma ? "_sigma" : "");
    });

// The sensor's pose (PCD VIEWPOINT, PLY's camera element) comes back: exactly from PCD, binary
// or ascii (shortest round-trip digits), to float precision from PCL's PLY writer.
class SensorPoseRoundTrip : public ::testing::TestWithParam<CloudFormat> {};

TEST_P(SensorPoseRoundTrip, ComesBack) {
  const TempDir dir;
  RangeMap m = random_map(5, 50, false, true);
  m.T_map_sensor = Eigen::Translation3d(0.22, -0.05, 0.2) *
                   Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -0.8, 0.5).normalized());
  const std::string name = GetParam() == CloudFormat::kPly ? "map.ply" : "map.pcd";
  const std::string path = (dir / name).string();
  write_range_map(m, path, GetParam());
  const RangeMap back = read_range_map(path);
  if (GetParam() == CloudFormat::kPly) {
    EXPECT_THAT(read_file(path), HasSubstr("\nelement camera 1\n"));
  }
  const double tol = GetParam() == CloudFormat::kPly ? 1e-6 : 1e-15;
  EXPECT_LT((back.T_map_sensor.matrix() - m.T_map_sensor.matrix()).cwiseAbs().maxCoeff(), tol);
  if (GetParam() != CloudFormat::kPly) {
    // Identity when written without one (the header PCL writes).
    m.T_map_sensor.setIdentity();
    write_range_map(m, path, GetParam());
    EXPECT_THAT(pcd_header_text(path), HasSubstr("\nVIEWPOINT 0 0 0 1 0 0 0\n"));
    EXPECT_TRUE(read_range_map(path).T_map_sensor.isApprox(Eigen::Isometry3d::Identity(), 0.0));
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, SensorPoseRoundTrip,
                         ::testing::Values(CloudFormat::kPcdBinary, CloudFormat::kPcdAscii,
                                           CloudFormat::kPly),
                         [](const ::testing::TestParamInfo<CloudFormat>& p) {
                           return std::string(p.param == CloudFormat::kPly        ? "ply"
                                              : p.param == CloudFormat::kPcdAscii ? "pcd_ascii"
                                                                                  : "pcd_binary");
                         });

// A hand-written VIEWPOINT is read as the sensor's pose, its quaternion (qw qx qy qz) normalised.
TEST(RangeMapIo, ViewpointIsTheSensorPose) {
  const TempDir dir;
  const std::string path =
      dir.write(
             "v.pcd",
             "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
             "VIEWPOINT 1 2 3 0.7071 0 0 0.7071\nPOINTS 1\nDATA ascii\n4 5 6\n")
          .string();
  const RangeMap m = read_range_map(path);
  EXPECT_LT((m.T_map_sensor.translation() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);
  const Eigen::Matrix3d Rz =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT((m.T_map_sensor.linear() - Rz).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(m.points.col(0), Eigen::Vector3f(4, 5, 6));  // the points as they are
}

TEST(RangeMapIo, DefaultFormatIsBinaryPcd) {
  const TempDir dir;
  write_range_map(random_map(1, 10, false, false), (dir / "m.pcd").string());
  EXPECT_THAT(pcd_header_text((dir / "m.pcd").string()), HasSubstr("DATA binary\n"));
}

TEST(RangeMapIo, OverwritesAnExistingFile) {
  const TempDir dir;
  const std::string path = (dir / "m.pcd").string();
  write_range_map(random_map(1, 10, true, false), path);
  const RangeMap second = random_map(2, 7, false, true);
  write_range_map(second, path);
  expect_same_map(read_range_map(path), second);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"m.pcd"});
}

// ---------------------------------------------------------------------------------------------
// The shared data: real PCL and Stanford files

TEST(RangeMapIo, ReadsPclBun0) {
  const RangeMap m = read_range_map(kBun0);
  ASSERT_EQ(m.size(), 397u);
  EXPECT_FALSE(m.has_intensity());  // normal_x ... curvature are not range-map fields
  EXPECT_FALSE(m.has_sigma());
  // First data line: 0.0054215998 0.11349 0.040748999 ...
  EXPECT_EQ(m.points(0, 0), 0.0054215998f);
  EXPECT_EQ(m.points(1, 0), 0.11349f);
  EXPECT_EQ(m.points(2, 0), 0.040748999f);
  EXPECT_TRUE(m.points.allFinite());
  // The bunny is about 15 cm across.
  const Eigen::Vector3f extent = m.points.rowwise().maxCoeff() - m.points.rowwise().minCoeff();
  EXPECT_GT(extent.maxCoeff(), 0.1f);
  EXPECT_LT(extent.maxCoeff(), 0.3f);
}

TEST(RangeMapIo, ReadsStanfordBun000Ply) {
  const RangeMap m = read_range_map(kBun000);
  ASSERT_EQ(m.size(), 40256u);
  EXPECT_FALSE(m.has_intensity());
  // First vertex: -0.06325 0.0359793 0.0420873
  EXPECT_EQ(m.points.col(0), Eigen::Vector3f(-0.06325f, 0.0359793f, 0.0420873f));
  EXPECT_EQ(m.points.col(1), Eigen::Vector3f(-0.06275f, 0.0360343f, 0.0425949f));
  EXPECT_TRUE(m.points.allFinite());
}

TEST(RangeMapIo, Bun0ConvertsToPlyAndBack) {
  const TempDir dir;
  const RangeMap m = read_range_map(kBun0);
  write_range_map(m, (dir / "bun0.ply").string(), CloudFormat::kPly);
  expect_same_map(read_range_map((dir / "bun0.ply").string()), m);
}

// ---------------------------------------------------------------------------------------------
// Bad input

TEST(RangeMapIo, TruncatedBinaryPcdSaysTruncatedAndNamesTheFile) {
  const TempDir dir;
  const std::string good = (dir / "good.pcd").string();
  write_range_map(random_map(3, 100, true, true), good);
  const std::string bytes = read_file(good);
  // A binary PCD written by PCL carries zeros after the data (about 4 kB; ours has none):
  // cutting such padding loses nothing, so cut into the data itself.
  std::istringstream hin(bytes);
  const PcdHeader header = parse_pcd_header(hin, good);
  const std::size_t data_end = header.header_bytes + header.points * header.point_step();
  ASSERT_LE(data_end, bytes.size());
  const std::size_t padding = bytes.size() - data_end;
  for (const std::size_t cut : {padding + 1, padding + 20, padding + 1000}) {
    const auto bad = dir.write("cut.pcd", bytes.substr(0, bytes.size() - cut));
    const InputError e = expect_error<InputError>([&] { read_range_map(bad.string()); });
    EXPECT_THAT(e.what(), HasSubstr("truncated")) << "cut " << cut;
    EXPECT_THAT(e.what(), HasSubstr(bad.string())) << "cut " << cut;
    EXPECT_EQ(e.file(), bad.string());
  }
  // Cut inside the header: still an InputError naming the file.
  const auto header_only = dir.write("header.pcd", bytes.substr(0, 40));
  const InputError h = expect_error<InputError>([&] { read_range_map(header_only.string()); });
  EXPECT_THAT(h.what(), HasSubstr("truncated"));
  EXPECT_EQ(h.file(), header_only.string());
}

TEST(RangeMapIo, GarbageFiles) {
  const TempDir dir;
  std::mt19937_64 rng(99);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng() & 0xff);
  for (const auto& [name, content] : std::vector<std::pair<std::string, std::string>>{
           {"noise.pcd", noise},
           {"text.pcd", "hello world\nthis is not a point cloud\n"},
           {"empty.pcd", ""},
           {"newlines.pcd", "\n\n\n"},
           {"plyish.ply", "ply\nformat nonsense 9.9\nend_header\n"}}) {
    const auto p = dir.write(name, content);
    const InputError e = expect_error<InputError>([&] { read_range_map(p.string()); });
    EXPECT_EQ(e.file(), p.string()) << name;
  }
}

TEST(RangeMapIo, MissingFileAndDirectory) {
  const TempDir dir;
  const std::string missing = (dir / "nosuch.pcd").string();
  const InputError e = expect_error<InputError>([&] { read_range_map(missing); });
  EXPECT_EQ(e.file(), missing);
  EXPECT_THAT(e.message(), HasSubstr("no such file"));
  EXPECT_THROW(read_range_map(dir.path().string()), InputError);
}

TEST(RangeMapIo, HeaderWithWrongPointCount) {
  const TempDir dir;
  std::string pcd = binary_pcd("x y z", 2, {1, 2, 3, 4, 5, 6});
  pcd.replace(pcd.find("POINTS 2"), 8, "POINTS 3");
  const auto p = dir.write("wrong.pcd", pcd);
  const InputError e = expect_error<InputError>([&] { read_range_map(p.string()); });
  EXPECT_THAT(e.message(), HasSubstr("WIDTH x HEIGHT"));
  EXPECT_EQ(e.file(), p.string());
}

TEST(RangeMapIo, HeaderWithoutXyz) {
  const TempDir dir;
  const auto p = dir.write("noz.pcd", binary_pcd("x y intensity", 1, {1, 2, 3}));
  const InputError e = expect_error<InputError>([&] { read_range_map(p.string()); });
  EXPECT_THAT(e.message(), HasSubstr("'z'"));
}

TEST(RangeMapIo, HandWrittenBinaryPcdWithFieldsInAnyOrder) {
  const TempDir dir;
  // sigma before x: fields are found by name, not position.
  const auto p = dir.write("order.pcd", binary_pcd("sigma x y z", 2, {0.01f, 1, 2, 3, 0.02f, 4, 5, 6}));
  const RangeMap m = read_range_map(p.string());
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.points.col(1), Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(m.sigma, (std::vector<float>{0.01f, 0.02f}));
  EXPECT_FALSE(m.has_intensity());
}

TEST(RangeMapIo, NaNPointsAreDroppedOnRead) {
  const TempDir dir;
  // Binary: NaN in the middle point, intensity kept aligned.
  const auto b = dir.write("nan.pcd", binary_pcd("x y z intensity", 3,
                                                 {1, 2, 3, 10, kNaNf, 0, 0, 20, 7, 8, 9, 30}));
  const RangeMap mb = read_range_map(b.string());
  ASSERT_EQ(mb.size(), 2u);
  EXPECT_EQ(mb.points.col(1), Eigen::Vector3f(7, 8, 9));
  EXPECT_EQ(mb.intensity, (std::vector<float>{10, 30}));
  // ASCII with "nan" tokens, as PCL writes organised clouds.
  const auto a = dir.write("nan_ascii.pcd",
                           "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\n"
                           "HEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
                           "1 2 3\nnan nan nan\n4 5 6\n7 nan 9\n");
  const RangeMap ma = read_range_map(a.string());
  ASSERT_EQ(ma.size(), 2u);
  EXPECT_EQ(ma.points.col(0), Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(ma.points.col(1), Eigen::Vector3f(4, 5, 6));
}

// ---------------------------------------------------------------------------------------------
// Writing: no NaN, nothing empty, nothing half-written

TEST(RangeMapIo, NaNPointsAreNeverWritten) {
  const TempDir dir;
  RangeMap m = random_map(5, 6, true, true);
  m.points(0, 1) = kNaNf;
  m.points(2, 4) = std::numeric_limits<float>::infinity();
  for (const auto& [name, format] : std::vector<std::pair<std::string, CloudFormat>>{
           {"m.pcd", CloudFormat::kPcdBinary}, {"m_ascii.pcd", CloudFormat::kPcdAscii},
           {"m.ply", CloudFormat::kPly}}) {
    const std::string path = (dir / name).string();
    write_range_map(m, path, format);
    const RangeMap back = read_range_map(path);
    RangeMap expected = m;
    expected.remove_non_finite();
    expect_same_map(back, expected);
    if (format != CloudFormat::kPly) {
      EXPECT_THAT(pcd_header_text(path), HasSubstr("POINTS 4\n")) << name;
    }
    if (format == CloudFormat::kPcdAscii) {
      EXPECT_EQ(read_file(path).find("nan"), std::string::npos);
      EXPECT_EQ(read_file(path).find("inf"), std::string::npos);
    }
  }
}

TEST(RangeMapIo, EmptyMapIsNotWritten) {
  const TempDir dir;
  const std::string path = (dir / "empty.pcd").string();
  const ComputationError e = expect_error<ComputationError>([&] { write_range_map(RangeMap{}, path); });
  EXPECT_EQ(e.file(), path);
  EXPECT_TRUE(dir.entries().empty());
  // Only non-finite points: nothing to write either.
  RangeMap nan_only;
  nan_only.points.setConstant(3, 4, kNaNf);
  EXPECT_THROW(write_range_map(nan_only, path, CloudFormat::kPly), ComputationError);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(RangeMapIo, FailedWritesLeaveNoFile) {
  const TempDir dir;
  const RangeMap m = random_map(6, 50, false, false);
  // Into a directory that does not exist.
  EXPECT_THROW(write_range_map(m, (dir / "nodir" / "m.pcd").string()), OutputError);
  // Over a directory.
  fs::create_directory(dir / "sub");
  EXPECT_THROW(write_range_map(m, (dir / "sub").string()), OutputError);
  EXPECT_TRUE(fs::is_empty(dir / "sub"));
  // An inconsistent map (a bug in the caller).
  RangeMap bad = m;
  bad.intensity.resize(3);
  EXPECT_THROW(write_range_map(bad, (dir / "bad.pcd").string()), InternalError);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"sub"});
}

// Writes `big` over an existing small map while the disk is "full" (RLIMIT_FSIZE): the write
// must fail, leave no temporary file, and keep the old map intact.
void check_disk_full(CloudFormat format) {
  const TempDir dir;
  const std::string path = (dir / "m.pcd").string();
  write_range_map(random_map(7, 5, false, false), path);
  const std::string before = read_file(path);
  const RangeMap big = random_map(8, 20000, true, true);  // 400 kB
  {
    const FileSizeLimit limit(16 * 1024);
    // The writer fails after the temporary file was created (PCL may throw its own error type).
    EXPECT_ANY_THROW(write_range_map(big, path, format));
  }
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"m.pcd"}) << "a temporary was left behind";
  EXPECT_EQ(read_file(path), before) << "the old file must be intact";
}

TEST(RangeMapIo, DiskFullBinaryPcdLeavesNoTemporaryAndKeepsTheOldFile) {
  check_disk_full(CloudFormat::kPcdBinary);
}

// PCL's PCDWriter::writeASCII and PLYWriter return success without checking their stream;
// write_range_map reads such files back before renaming them over the target.
TEST(RangeMapIo, DiskFullAsciiPcdLeavesNoTemporaryAndKeepsTheOldFile) {
  check_disk_full(CloudFormat::kPcdAscii);
}
TEST(RangeMapIo, DiskFullPlyLeavesNoTemporaryAndKeepsTheOldFile) {
  check_disk_full(CloudFormat::kPly);
}

TEST(RangeMapIo, PointsWithANonFiniteFieldAreDroppedOnReadingAndWriting) {
  RangeMap m = random_map(3, 10, true, true);
  m.sigma[2] = std::numeric_limits<float>::quiet_NaN();
  m.intensity[5] = std::numeric_limits<float>::infinity();
  const TempDir dir;
  const std::string path = (dir / "fields.pcd").string();
  write_range_map(m, path);
  const RangeMap back = read_range_map(path);
  EXPECT_EQ(back.size(), 8u);
  for (std::size_t i = 0; i < back.size(); ++i) EXPECT_TRUE(back.is_finite(i));
  EXPECT_EQ(m.remove_non_finite(), 2u);
  EXPECT_EQ(m.size(), 8u);
}

// ---------------------------------------------------------------------------------------------
// Standard input and output

TEST(RangeMapIo, StdoutAndStdin) {
  const RangeMap m = random_map(9, 40, true, false);
  ::testing::internal::CaptureStdout();
  write_range_map(m, "-");
  const std::string bytes = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(bytes.substr(0, 1), "#");
  EXPECT_THAT(bytes, HasSubstr("DATA binary\n"));

  std::istringstream in(bytes);
  std::streambuf* saved = std::cin.rdbuf(in.rdbuf());
  RangeMap back;
  try {
    back = read_range_map("-");
  } catch (...) {
    std::cin.rdbuf(saved);
    throw;
  }
  std::cin.rdbuf(saved);
  expect_same_map(back, m);
}

// A binary PCD on standard output is exactly the header and the records: no zero padding
// (PCL's writer, which stdout went through, left ~4 kB), the same bytes as a file gets.
TEST(RangeMapIo, BinaryPcdOnStdoutHasExactlyTheHeaderAndTheRecords) {
  const TempDir dir;
  for (const bool sigma : {false, true}) {
    const RangeMap m = random_map(11, 300, true, sigma);
    ::testing::internal::CaptureStdout();
    write_range_map(m, "-", CloudFormat::kPcdBinary);
    const std::string bytes = ::testing::internal::GetCapturedStdout();
    std::istringstream hin(bytes);
    const PcdHeader h = parse_pcd_header(hin, "<stdout>");
    EXPECT_EQ(h.points, 300u);
    EXPECT_EQ(h.point_step(), sigma ? 20u : 16u);
    EXPECT_EQ(bytes.size(), h.header_bytes + h.points * h.point_step()) << "sigma " << sigma;
    const std::string path = (dir / "m.pcd").string();
    write_range_map(m, path, CloudFormat::kPcdBinary);
    EXPECT_EQ(read_file(path), bytes);
  }
}

// A binary PCD that PCL 1.13's PCDWriter::writeBinary wrote (stereo2range -o - before it wrote
// binary PCD itself): the zeros after its data are still accepted (old datasets), and what
// roverkit writes for the same map is PCL's file byte for byte, less the padding.
TEST(RangeMapIo, BinaryPcdIsPclsFileWithoutItsPadding) {
  const std::string pcl_file =
      std::string(ROVERKIT_SOURCE_DIR) + "/tests/cli/data/stereo2range/pcl_binary.pcd";
  const std::string pcl_bytes = read_file(pcl_file);
  std::istringstream hin(pcl_bytes);
  const PcdHeader h = parse_pcd_header(hin, pcl_file);
  const std::size_t data_end = h.header_bytes + h.points * h.point_step();
  ASSERT_GT(pcl_bytes.size(), data_end);  // PCL's padding
  EXPECT_EQ(pcl_bytes.find_first_not_of('\0', data_end), std::string::npos);

  const RangeMap m = read_range_map(pcl_file);
  ASSERT_EQ(m.size(), h.points);
  ASSERT_TRUE(m.has_intensity() && m.has_sigma());
  const TempDir dir;
  const std::string path = (dir / "m.pcd").string();
  write_range_map(m, path);
  EXPECT_EQ(read_file(path), pcl_bytes.substr(0, data_end));
  ::testing::internal::CaptureStdout();
  write_range_map(m, "-");
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), pcl_bytes.substr(0, data_end));
  // And PCL's reader (behind read_range_map for binary data) reads it back exactly.
  expect_same_map(read_range_map(path), m);
}

TEST(RangeMapIo, StdinErrorsSayStdin) {
  std::istringstream in("not a cloud\n");
  std::streambuf* saved = std::cin.rdbuf(in.rdbuf());
  InputError e("<none>");
  try {
    read_range_map("-");
  } catch (const InputError& x) {
    e = x;
  }
  std::cin.rdbuf(saved);
  EXPECT_EQ(e.file(), "<stdin>");
}

// ---------------------------------------------------------------------------------------------
// pcd_header, directly

PcdHeader parse(const std::string& text, const std::string& file = "h.pcd") {
  std::istringstream in(text);
  return parse_pcd_header(in, file);
}

const char* kGoodHeader =
    "# .PCD v0.7 - Point Cloud Data file format\n"
    "VERSION 0.7\n"
    "FIELDS x y z rgb\n"
    "SIZE 4 4 4 4\n"
    "TYPE F F F U\n"
    "COUNT 1 1 1 1\n"
    "WIDTH 4\n"
    "HEIGHT 2\n"
    "VIEWPOINT 0 0 0 1 0 0 0\n"
    "POINTS 8\n"
    "DATA binary\n";

TEST(PcdHeader, ParsesAGoodHeader) {
  const std::string text = std::string(kGoodHeader) + "DATA BYTES FOLLOW";
  const PcdHeader h = parse(text);
  ASSERT_EQ(h.fields.size(), 4u);
  EXPECT_EQ(h.fields[3].name, "rgb");
  EXPECT_EQ(h.fields[3].type, 'U');
  EXPECT_EQ(h.fields[0].size, 4);
  EXPECT_EQ(h.width, 4u);
  EXPECT_EQ(h.height, 2u);
  EXPECT_EQ(h.points, 8u);
  EXPECT_EQ(h.data, "binary");
  EXPECT_EQ(h.point_step(), 16u);
  EXPECT_EQ(h.header_bytes, std::strlen(kGoodHeader));
}

TEST(PcdHeader, CountIsOptionalAndMultiplies) {
  const PcdHeader h = parse(
      "VERSION .7\nFIELDS x y z descriptor\nSIZE 4 4 4 8\nTYPE F F F F\nCOUNT 1 1 1 3\n"
      "WIDTH 1\nPOINTS 1\nDATA ascii\n");
  EXPECT_EQ(h.point_step(), 12u + 24u);
  EXPECT_EQ(h.height, 1u);  // default
  const PcdHeader n = parse("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n");
  EXPECT_EQ(n.fields[2].count, 1);
}

struct BadHeaderCase {
  const char* name;
  const char* find;
  const char* replace;
  const char* message;
  int line;  // 0: no line expected
};

class PcdBadHeader : public ::testing::TestWithParam<BadHeaderCase> {};

TEST_P(PcdBadHeader, IsAnInputError) {
  const BadHeaderCase& c = GetParam();
  std::string text = kGoodHeader;
  const auto pos = text.find(c.find);
  ASSERT_NE(pos, std::string::npos) << c.find;
  text.replace(pos, std::strlen(c.find), c.replace);
  const InputError e = expect_error<InputError>([&] { parse(text, "bad.pcd"); });
  EXPECT_EQ(e.file(), "bad.pcd");
  EXPECT_THAT(e.message(), HasSubstr(c.message));
  if (c.line > 0) {
    EXPECT_EQ(e.line(), c.line);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Pcd, PcdBadHeader,
    ::testing::Values(
        BadHeaderCase{"unknown_entry", "VERSION 0.7", "COLOUR red", "unknown PCD header entry", 2},
        BadHeaderCase{"points_mismatch", "POINTS 8", "POINTS 9", "WIDTH x HEIGHT", 0},
        BadHeaderCase{"negative_width", "WIDTH 4", "WIDTH -4", "WIDTH", 7},
        BadHeaderCase{"width_not_a_number", "WIDTH 4", "WIDTH four", "WIDTH", 7},
        BadHeaderCase{"two_widths", "WIDTH 4", "WIDTH 4 4", "WIDTH needs one value", 7},
        BadHeaderCase{"viewpoint_short", "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0", "VIEWPOINT",
                      9},
        BadHeaderCase{"viewpoint_nan", "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 nan 1 0 0 0",
                      "VIEWPOINT", 9},
        BadHeaderCase{"viewpoint_zero_quaternion", "VIEWPOINT 0 0 0 1 0 0 0",
                      "VIEWPOINT 0 0 0 0 0 0 0",
                      "VIEWPOINT's quaternion (qw qx qy qz) is not of unit length", 9},
        BadHeaderCase{"unknown_data", "DATA binary", "DATA zip", "unknown PCD DATA type", 11},
        BadHeaderCase{"no_data_line", "DATA binary\n", "", "no DATA line", 0},
        BadHeaderCase{"missing_width", "WIDTH 4\n", "", "lacks", 0},
        BadHeaderCase{"size_count_mismatch", "SIZE 4 4 4 4", "SIZE 4 4 4", "differ in length", 0},
        BadHeaderCase{"bad_size", "SIZE 4 4 4 4", "SIZE 4 4 4 3", "SIZE must be 1, 2, 4 or 8", 0},
        BadHeaderCase{"bad_type", "TYPE F F F U", "TYPE F F F X", "TYPE must be I, U or F", 0},
        BadHeaderCase{"x_not_float", "TYPE F F F U", "TYPE I F F U", "float scalars", 0},
        BadHeaderCase{"float_size_2", "SIZE 4 4 4 4", "SIZE 2 4 4 4",
                      "float fields need SIZE 4 or 8", 0},
        BadHeaderCase{"no_z", "FIELDS x y z rgb", "FIELDS x y w rgb", "no 'z' field", 0},
        BadHeaderCase{"count_zero", "COUNT 1 1 1 1", "COUNT 1 1 1 0", "COUNT out of range", 0},
        BadHeaderCase{"huge", "WIDTH 4\nHEIGHT 2", "WIDTH 4000000000\nHEIGHT 1",
                      "implausibly large", 0}),
    [](const ::testing::TestParamInfo<BadHeaderCase>& p) { return std::string(p.param.name); });

TEST(PcdHeader, CheckSize) {
  const PcdHeader h = parse(kGoodHeader);  // 8 points x 16 bytes
  const std::uint64_t hb = h.header_bytes;
  EXPECT_NO_THROW(check_pcd_size(h, hb + 128, "f.pcd"));
  const InputError e = expect_error<InputError>([&] { check_pcd_size(h, hb + 127, "f.pcd"); });
  EXPECT_EQ(e.describe(), "truncated PCD file: 8 points need 128 bytes, 127 present, in f.pcd");
  EXPECT_THROW(check_pcd_size(h, hb - 1, "f.pcd"), InputError);

  PcdHeader a = h;
  a.data = "ascii";  // at least one byte per value: 8 x 4
  EXPECT_NO_THROW(check_pcd_size(a, hb + 32, "f.pcd"));
  EXPECT_THROW(check_pcd_size(a, hb + 31, "f.pcd"), InputError);

  PcdHeader c = h;
  c.data = "binary_compressed";
  EXPECT_NO_THROW(check_pcd_size(c, hb + 8 + 50, "f.pcd", 50, 128));
  EXPECT_THROW(check_pcd_size(c, hb + 8 + 49, "f.pcd", 50, 128), InputError);  // data cut
  EXPECT_THROW(check_pcd_size(c, hb + 4, "f.pcd", 0, 128), InputError);        // sizes cut
  EXPECT_THROW(check_pcd_size(c, hb + 8 + 50, "f.pcd", 50, 127), InputError);  // wrong size
}

TEST(PcdHeader, BinaryCompressedFileIsRead) {
  // LZF of 2 points x y z, stored field by field (x0 x1 y0 y1 z0 z1): one literal run of 24
  // bytes is control byte 23 followed by the bytes.
  const float soa[6] = {1, 4, 2, 5, 3, 6};
  std::string pcd =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary_compressed\n";
  const std::uint32_t sizes[2] = {25, 24};
  pcd.append(reinterpret_cast<const char*>(sizes), 8);
  pcd.push_back(static_cast<char>(23));
  pcd.append(reinterpret_cast<const char*>(soa), 24);
  const TempDir dir;
  const auto p = dir.write("c.pcd", pcd);
  const RangeMap m = read_range_map(p.string());
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.points.col(0), Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(m.points.col(1), Eigen::Vector3f(4, 5, 6));
  // The same file with its data cut short.
  const auto cut = dir.write("cut.pcd", pcd.substr(0, pcd.size() - 5));
  const InputError e = expect_error<InputError>([&] { read_range_map(cut.string()); });
  EXPECT_THAT(e.message(), HasSubstr("truncated"));
  EXPECT_EQ(e.file(), cut.string());
}

// ---------------------------------------------------------------------------------------------
// PLY header check

PlyHeader ply_header(const std::string& text) {
  std::istringstream in(text);
  return parse_ply_header(in, "t.ply");
}

TEST(PlyHeader, ParsesTheBunnyAndKeepsOtherElements) {
  std::ifstream in(std::string(ROVERKIT_SHARED_DATA_DIR) + "/bunny/bun000.ply", std::ios::binary);
  const PlyHeader h = parse_ply_header(in, "bun000.ply");
  EXPECT_EQ(h.format, "ascii");
  ASSERT_GE(h.elements.size(), 1u);
  EXPECT_EQ(h.elements[0].name, "vertex");
  EXPECT_EQ(h.elements[0].count, 40256u);
  EXPECT_GT(h.header_bytes, 0u);
}

TEST(PlyHeader, RejectsWhatPclCannotReadSafely) {
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "property list uchar int i\nend_header\n", "list property"},
      {"ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int i\nend_header\n", "no vertex"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n", "no 'z'"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty int x\nproperty float y\nproperty float z\nend_header\n", "float or double"},
      {"ply\nformat ascii 2.0\nelement vertex 1\n" + xyz + "end_header\n", "format"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "property half w\nend_header\n", "unknown PLY type"},
      {"ply\nformat ascii 1.0\nelement vertex 99999999999\n" + xyz + "end_header\n", "out of range"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz, "no end_header"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "\nend_header\n", "empty PLY header line"},
      {"ply\r\nformat ascii 1.0\r\n", "CR LF"},
      {"ply\nformat ascii 1.0\nfrobnicate\n", "unknown PLY header keyword"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "property float x\nend_header\n", "given twice"},
  };
  for (const auto& [text, why] : bad) {
    const InputError e = expect_input_error([&] { ply_header(text); });
    EXPECT_THAT(e.what(), HasSubstr(why)) << text;
  }
}

TEST(PlyHeader, TruncatedBinaryIsRejectedBeforePcl) {
  const std::string text =
      "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  const PlyHeader h = ply_header(text);
  EXPECT_NO_THROW(check_ply_size(h, h.header_bytes + 120, "t.ply"));
  const InputError e = expect_input_error([&] { check_ply_size(h, h.header_bytes + 119, "t.ply"); });
  EXPECT_THAT(e.what(), HasSubstr("truncated"));
}

// ---------------------------------------------------------------------------------------------
// Strict bodies: every token a number, every row the header's width, exactly the header's count

const char* kAsciiPcdHeader =  // 11 lines: the data starts on line 12
    "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
    "TYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n";
const char* kAsciiPlyHeader =  // 7 lines: the data starts on line 8
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float "
    "z\n"
    "end_header\n";

InputError read_error(const TempDir& dir, const std::string& name, const std::string& content) {
  const auto p = dir.write(name, content);
  InputError e = expect_input_error([&] { read_range_map(p.string()); });
  EXPECT_EQ(e.file(), p.string()) << name;
  return e;
}

TEST(RangeMapIo, AsciiGoodFilesStillRead) {
  const TempDir dir;
  // Blank lines and CR LF in PCD data are skipped as PCL does; '+', exponents, an underflow to 0
  // (PCL's stream parsing turned that whole row into 0 0 0).
  const auto pcd =
      dir.write("good.pcd", std::string(kAsciiPcdHeader) + "1 2 3\r\n\n+4 5e0 6\n  \n7 8 1e-50\n");
  const RangeMap m = read_range_map(pcd.string());
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m.points.col(1), Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(m.points.col(2), Eigen::Vector3f(7, 8, 0));
  const auto ply = dir.write("good.ply", std::string(kAsciiPlyHeader) + "1 2 3\n4 5 6\n7 8 9\n\n");
  EXPECT_EQ(read_range_map(ply.string()).points.col(2), Eigen::Vector3f(7, 8, 9));
  // A face element after the vertices, with its lists.
  const auto faces = dir.write(
      "faces.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(read_range_map(faces.string()).size(), 3u);
}

// Stanford's scans are organised by a range_grid: PCL's PLYReader gives each grid cell's first
// vertex, in grid order (empty cells are NaN points, dropped); the ascii reader does the same.
TEST(RangeMapIo, AsciiPlyRangeGridOrdersThePoints) {
  const TempDir dir;
  const std::string header =
      "ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 2\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\nelement range_grid 4\n"
      "property list uchar int vertex_indices\nend_header\n1 1 1\n2 2 2\n3 3 3\n";
  const RangeMap m =
      read_range_map(dir.write("grid.ply", header + "1 2\n0\n2 0 1\n1 1\n").string());
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m.points.col(0), Eigen::Vector3f(3, 3, 3));
  EXPECT_EQ(m.points.col(1), Eigen::Vector3f(1, 1, 1));
  EXPECT_EQ(m.points.col(2), Eigen::Vector3f(2, 2, 2));
  const InputError e = read_error(dir, "bad_index.ply", header + "1 2\n0\n1 3\n1 1\n");
  EXPECT_EQ(e.line(), 17);
  EXPECT_THAT(e.message(), HasSubstr("names vertex 3"));
  // obj_info's grid size must be the grid's (or, without one, the vertices'): PCL sizes its cloud
  // by it, and asserts (aborts) when it is smaller.
  std::string small = header;
  small.replace(small.find("num_rows 2"), 10, "num_rows 1");
  const InputError o = read_error(dir, "small.ply", small + "1 2\n0\n2 0 1\n1 1\n");
  EXPECT_THAT(o.message(), HasSubstr("num_cols x num_rows (2 x 1) is not the 4 range_grid rows"));
  EXPECT_EQ(o.line(), 4);
  const std::string binary =
      "ply\nformat binary_little_endian 1.0\nobj_info num_cols 1\nobj_info num_rows 1\nelement "
      "vertex 2\n"
      "property float x\nproperty float y\nproperty float z\nend_header\n" +
      std::string(24, '\0');
  read_error(dir, "binary_small.ply", binary);
}

// PLY's camera element in PCL's layout: the origin, then the rows of R. The values are what
// PCL 1.13's PLYWriter (use_camera) writes for origin (0.1, 0.2, 0.3) and R = Rz(0.3) Rx(0.2).
const Eigen::Isometry3d kPclCameraPose = Eigen::Translation3d(0.1, 0.2, 0.3) *
                                         Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                         Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX());
const char* const kPclCameraRow =
    "0.1 0.2 0.30000001 0.95533645 -0.28962952 0.05871081 0.29552025 0.93629336 -0.18979606 0 "
    "0.19866934 0.9800666 0 0 0 0 0 2 1 0 0\n";
std::string ascii_ply_with_camera(const std::string& camera_count, const std::string& rows,
                                  const std::string& grid = "") {
  std::string h =
      "ply\nformat ascii 1.0\ncomment PCL generated\nelement vertex 2\n"
      "property float x\nproperty float y\nproperty float z\n" +
      grid + "element face 0\nelement camera " + camera_count + "\n";
  for (const char* p : {"view_px", "view_py", "view_pz", "x_axisx", "x_axisy", "x_axisz", "y_axisx",
                        "y_axisy", "y_axisz", "z_axisx", "z_axisy", "z_axisz", "focal", "scalex",
                        "scaley", "centerx", "centery"})
    h += std::string("property float ") + p + "\n";
  h += "property int viewportx\nproperty int viewporty\nproperty float k1\nproperty float k2\n";
  return h + "end_header\n1 2 3\n4 5 6\n" + rows;
}

double pose_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

TEST(PlyCamera, PclsAsciiCameraIsTheSensorPose) {
  const TempDir dir;
  RangeMap m =
      read_range_map(dir.write("cam.ply", ascii_ply_with_camera("1", kPclCameraRow)).string());
  ASSERT_EQ(m.size(), 2u);
  EXPECT_LT(pose_difference(m.T_map_sensor, kPclCameraPose), 1e-7);
  EXPECT_LT(
      (m.T_map_sensor.linear().transpose() * m.T_map_sensor.linear() - Eigen::Matrix3d::Identity())
          .cwiseAbs()
          .maxCoeff(),
      4e-15);  // made orthonormal
  // An organised file (a range_grid, one empty cell) keeps it too.
  const std::string grid =
      "obj_info num_cols 3\nobj_info num_rows 1\nelement range_grid 3\nproperty list uchar int "
      "vertex_indices\n";
  m = read_range_map(
      dir.write("grid.ply",
                ascii_ply_with_camera("1", "1 1\n0\n1 0\n" + std::string(kPclCameraRow), grid))
          .string());
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.points.col(0), Eigen::Vector3f(4, 5, 6));
  EXPECT_LT(pose_difference(m.T_map_sensor, kPclCameraPose), 1e-7);
}

TEST(PlyCamera, AxesThatAreNotARotationAreAnInputError) {
  const TempDir dir;
  const auto with_row = [&](const std::string& file, const std::string& row) {
    return dir.write(file, ascii_ply_with_camera("1", row)).string();
  };
  const std::string rest = " 0 0 0 0 0 2 1 0 0\n";
  const std::string axes = "PLY camera axes (x_axis*, y_axis*, z_axis*) are not a rotation";
  EXPECT_EQ(
      read_error(dir, "scaled.ply", ascii_ply_with_camera("1", "0 0 0 2 0 0 0 2 0 0 0 2" + rest))
          .message(),
      axes + " (max |R R^T - I| 3)");
  EXPECT_EQ(
      read_error(dir, "mirror.ply", ascii_ply_with_camera("1", "0 0 0 1 0 0 0 1 0 0 0 -1" + rest))
          .message(),
      axes + " (max |R R^T - I| 0, det < 0)");
  EXPECT_EQ(
      read_error(dir, "nan.ply", ascii_ply_with_camera("1", "nan 0 0 1 0 0 0 1 0 0 0 1" + rest))
          .message(),
      "PLY camera element has a non-finite value");
  // All zero is an element left unset; two cameras, or one without every axis, hold no pose.
  EXPECT_TRUE(read_range_map(with_row("zero.ply", "0 0 0 0 0 0 0 0 0 0 0 0" + rest))
                  .T_map_sensor.isApprox(Eigen::Isometry3d::Identity(), 0.0));
  const std::string two = ascii_ply_with_camera("2", std::string(kPclCameraRow) + kPclCameraRow);
  EXPECT_TRUE(read_range_map(dir.write("two.ply", two).string())
                  .T_map_sensor.isApprox(Eigen::Isometry3d::Identity(), 0.0));
  std::string partial = ascii_ply_with_camera("1", kPclCameraRow);
  partial.replace(partial.find("property float z_axisz"), 22, "property float w_axisz");
  EXPECT_TRUE(read_range_map(dir.write("partial.ply", partial).string())
                  .T_map_sensor.isApprox(Eigen::Isometry3d::Identity(), 0.0));
}

// A byte-swapped copy of a scalar (big-endian files on this little-endian machine).
template <typename T>
std::string big_endian_bytes(T v) {
  std::string b(reinterpret_cast<const char*>(&v), sizeof v);
  return std::string(b.rbegin(), b.rend());
}

// Binary, big-endian, double-precision axes after a face list (the camera's start is found by
// reading the list's counts), and a camera property that is not a pose value in between.
TEST(PlyCamera, BinaryBigEndianDoubleCameraAfterAListIsRead) {
  const TempDir dir;
  std::string h =
      "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nelement camera 1\n"
      "property double view_px\nproperty double view_py\nproperty double view_pz\n"
      "property short viewportx\n";
  for (const char* p : {"x_axisx", "x_axisy", "x_axisz", "y_axisx", "y_axisy", "y_axisz", "z_axisx",
                        "z_axisy", "z_axisz"})
    h += std::string("property double ") + p + "\n";
  h += "end_header\n";
  std::string body;
  for (const float v : {1.f, 2.f, 3.f, 4.f, 5.f, 6.f}) body += big_endian_bytes(v);
  body += '\3';
  for (const std::int32_t v : {0, 1, 1}) body += big_endian_bytes(v);
  const Eigen::Isometry3d T = kPclCameraPose;
  for (int k = 0; k < 3; ++k) body += big_endian_bytes(T.translation()(k));
  body += big_endian_bytes(std::int16_t{-640});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) body += big_endian_bytes(T.linear()(r, c));  // rows of R
  const RangeMap m = read_range_map(dir.write("be.ply", h + body).string());
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.points.col(1), Eigen::Vector3f(4, 5, 6));
  EXPECT_LT(pose_difference(m.T_map_sensor, T), 1e-15);
  EXPECT_THAT(read_error(dir, "be_short.ply", h + body.substr(0, body.size() - 1)).message(),
              HasSubstr("truncated"));
}

TEST(RangeMapIo, AsciiGarbledTokensAreErrorsWithTheirLine) {
  const TempDir dir;
  InputError e =
      read_error(dir, "garbled.pcd", std::string(kAsciiPcdHeader) + "1 2 3\nabc def ghi\n4 5 6\n");
  EXPECT_EQ(e.line(), 13);
  EXPECT_THAT(e.message(), HasSubstr("field 'x': 'abc' is not a number"));
  e = read_error(dir, "suffix.pcd", std::string(kAsciiPcdHeader) + "1 2 3\n4 5.5q 6\n4 5 6\n");
  EXPECT_EQ(e.line(), 13);
  EXPECT_THAT(e.message(), HasSubstr("'5.5q'"));
  e = read_error(dir, "garbled.ply",
                 std::string(kAsciiPlyHeader) + "1 2 3\n-0.06 abc 0.04\n4 5 6\n");
  EXPECT_EQ(e.line(), 9);
  EXPECT_THAT(e.message(), HasSubstr("property 'y' of element 'vertex': 'abc' is not a number"));
  // Integer fields take integers in their type's range.
  e = read_error(
      dir, "int.pcd",
      "FIELDS x y z label\nSIZE 4 4 4 1\nTYPE F F F U\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 256\n");
  EXPECT_EQ(e.line(), 7);
  EXPECT_THAT(e.message(), HasSubstr("out of range"));
  e = read_error(
      dir, "intf.pcd",
      "FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F I\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 1.5\n");
  EXPECT_THAT(e.message(), HasSubstr("'1.5' is not an integer"));
  // A face index list that is garbled.
  e = read_error(
      dir, "face.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n3 0 x 2\n");
  EXPECT_EQ(e.line(), 11);
}

TEST(RangeMapIo, AsciiShortAndLongRowsAreErrors) {
  const TempDir dir;
  InputError e = read_error(dir, "short.pcd", std::string(kAsciiPcdHeader) + "1 2\n3 4 5\n6 7 8\n");
  EXPECT_EQ(e.line(), 12);
  EXPECT_THAT(e.message(), HasSubstr("has 2 values"));
  e = read_error(dir, "long.pcd", std::string(kAsciiPcdHeader) + "1 2 3\n3 4 5 6\n6 7 8\n");
  EXPECT_EQ(e.line(), 13);
  EXPECT_THAT(e.message(), HasSubstr("has 4 values"));
  e = read_error(dir, "short.ply", std::string(kAsciiPlyHeader) + "1 2 3\n3.25 4.25\n6 7 8\n");
  EXPECT_EQ(e.line(), 9);
  e = read_error(dir, "long.ply", std::string(kAsciiPlyHeader) + "1 2 3\n3 4 5\n6 7 8 9\n");
  EXPECT_EQ(e.line(), 10);
  e = read_error(dir, "blank.ply", std::string(kAsciiPlyHeader) + "1 2 3\n\n6 7 8\n4 5 6\n");
  EXPECT_EQ(e.line(), 9);
}

TEST(RangeMapIo, AsciiRowsBeyondOrShortOfTheHeaderCountAreErrors) {
  const TempDir dir;
  InputError e =
      read_error(dir, "more.pcd", std::string(kAsciiPcdHeader) + "1 2 3\n4 5 6\n7 8 9\n10 11 12\n");
  EXPECT_EQ(e.line(), 15);  // where the extra data starts
  EXPECT_THAT(e.message(), HasSubstr("goes on after the 3 points"));
  e = read_error(dir, "fewer.pcd", std::string(kAsciiPcdHeader) + "1 2 3\n4 5 6\n");
  EXPECT_THAT(e.message(), HasSubstr("truncated"));
  EXPECT_GT(e.line(), 0);
  e = read_error(dir, "more.ply", std::string(kAsciiPlyHeader) + "1 2 3\n4 5 6\n7 8 9\n10 11 12\n");
  EXPECT_EQ(e.line(), 11);
  EXPECT_THAT(e.message(), HasSubstr("goes on after"));
  e = read_error(dir, "fewer.ply", std::string(kAsciiPlyHeader) + "1 2 3\n4 5 6\n");
  EXPECT_THAT(e.message(), HasSubstr("truncated"));
}

TEST(RangeMapIo, BinaryPcdWithTrailingDataIsAnError) {
  const TempDir dir;
  const std::string pcd = binary_pcd("x y z", 2, {1, 2, 3, 4, 5, 6});
  // PCL's own writer leaves zero padding (up to a page) after the data: accepted.
  EXPECT_EQ(read_range_map(dir.write("pad.pcd", pcd + std::string(4000, '\0')).string()).size(),
            2u);
  // Data the header does not count: a third point, or junk.
  const float extra[3] = {7, 8, 9};
  InputError e =
      read_error(dir, "point.pcd", pcd + std::string(reinterpret_cast<const char*>(extra), 12));
  EXPECT_THAT(e.message(), HasSubstr("longer than its header says: 12 bytes"));
  e = read_error(dir, "junk.pcd", pcd + std::string(100, '\0') + "GARBAGE");
  EXPECT_THAT(e.message(), HasSubstr("longer than its header says"));
  e = read_error(dir, "zeros.pcd", pcd + std::string(70000, '\0'));
  EXPECT_THAT(e.message(), HasSubstr("longer than its header says"));
  // Shorter than the header says: truncated, as before.
  e = read_error(dir, "short.pcd", pcd.substr(0, pcd.size() - 1));
  EXPECT_THAT(e.message(), HasSubstr("truncated"));
}

TEST(RangeMapIo, BinaryPlyWithTrailingDataIsAnError) {
  const TempDir dir;
  const float xyz[6] = {1, 2, 3, 4, 5, 6};
  const std::string body(reinterpret_cast<const char*>(xyz), sizeof xyz);
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  EXPECT_EQ(read_range_map(dir.write("good.ply", header + body).string()).size(), 2u);
  InputError e = read_error(dir, "more.ply", header + body + std::string(12, '\1'));
  EXPECT_THAT(e.message(), HasSubstr("longer than its header says: 12 bytes"));
  e = read_error(dir, "short.ply", header + body.substr(0, 20));
  EXPECT_THAT(e.message(), HasSubstr("truncated"));
  // With a face list, sized by reading its counts.
  std::string faces =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n" +
      body;
  const std::int32_t idx[3] = {0, 1, 1};
  faces += '\3';
  faces.append(reinterpret_cast<const char*>(idx), sizeof idx);
  EXPECT_EQ(read_range_map(dir.write("faces.ply", faces).string()).size(), 2u);
  e = read_error(dir, "faces_more.ply", faces + "X");
  EXPECT_THAT(e.message(), HasSubstr("longer than its header says: 1 bytes"));
  e = read_error(dir, "faces_short.ply", faces.substr(0, faces.size() - 1));
  EXPECT_THAT(e.message(), HasSubstr("truncated"));
  // The header API without a stream still checks what it can.
  std::istringstream in(faces);
  const PlyHeader h = parse_ply_header(in, "f.ply");
  EXPECT_NO_THROW(check_ply_size(h, faces.size() + 5, "f.ply"));
  EXPECT_THROW(check_ply_size(h, faces.size() + 5, "f.ply", &in), InputError);
}

TEST(PcdHeader, DuplicateFieldIsAnError) {
  std::string text = kGoodHeader;
  text.replace(text.find("FIELDS x y z rgb"), 16, "FIELDS x y z x");
  const InputError e = expect_input_error([&] { parse(text, "dup.pcd"); });
  EXPECT_THAT(e.message(), HasSubstr("field 'x' given twice"));
  EXPECT_EQ(e.line(), 3);
  // PCL's padding fields may repeat.
  const PcdHeader pad =
      parse("FIELDS x y z _ _\nSIZE 4 4 4 1 1\nTYPE F F F U U\nWIDTH 1\nPOINTS 1\nDATA binary\n");
  EXPECT_EQ(pad.fields.size(), 5u);
  // And through the reader.
  const TempDir dir;
  read_error(dir, "dup.pcd", binary_pcd("x y z x", 1, {1, 2, 3, 4}));
}

TEST(RangeMapIo, NegativeOrNaNSigmaIsAnError) {
  const TempDir dir;
  // Binary: the point is named (0-based, file order).
  InputError e =
      read_error(dir, "neg.pcd",
                 binary_pcd("x y z sigma", 3, {1, 2, 3, 0.01f, 4, 5, 6, -0.01f, 7, 8, 9, 0.02f}));
  EXPECT_THAT(e.message(), HasSubstr("sigma of point 1 (0-based) is -0.01"));
  e = read_error(dir, "nan.pcd", binary_pcd("x y z sigma", 2, {1, 2, 3, 0.01f, 4, 5, 6, kNaNf}));
  EXPECT_THAT(e.message(), HasSubstr("sigma of point 1 (0-based) is nan"));
  // Ascii PCD and PLY: the row's line.
  e = read_error(dir, "neg_ascii.pcd",
                 "FIELDS x y z sigma\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 2\nPOINTS 2\nDATA ascii\n1 "
                 "2 3 0.1\n4 5 6 -1\n");
  EXPECT_EQ(e.line(), 8);
  EXPECT_THAT(e.message(), HasSubstr("sigma is -1"));
  e = read_error(dir, "nan_ascii.ply",
                 "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                 "property float z\nproperty float sigma\nend_header\n1 2 3 nan\n");
  EXPECT_EQ(e.line(), 9);
  // Zero is a degenerate but valid deviation (exact model points); a non-finite point's sigma
  // goes with the point.
  const RangeMap m = read_range_map(
      dir.write("ok.pcd",
                binary_pcd("x y z sigma", 3, {1, 2, 3, 0, kNaNf, 5, 6, kNaNf, 7, 8, 9, 0.5f}))
          .string());
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.sigma, (std::vector<float>{0.f, 0.5f}));
}

TEST(RangeMapIo, EmptyOrGarbledPlyGetsPlyMessages) {
  const TempDir dir;
  InputError e = read_error(dir, "empty.ply", "");
  EXPECT_THAT(e.message(), HasSubstr("PLY"));
  EXPECT_THAT(e.message(), Not(HasSubstr("PCD")));
  e = read_error(dir, "EMPTY.PLY", "");
  EXPECT_THAT(e.message(), HasSubstr("PLY"));
  e = read_error(dir, "text.ply", "hello\n");
  EXPECT_THAT(e.message(), HasSubstr("not a PLY file"));
  e = read_error(dir, "empty.pcd", "");
  EXPECT_THAT(e.message(), HasSubstr("PCD"));
}

TEST(RangeMapIo, ErrorsQuotingBinaryGarbageStayPrintable) {
  const TempDir dir;
  std::mt19937_64 rng(7);
  for (const std::string name : {"garbage.pcd", "garbage.ply"}) {
    for (int trial = 0; trial < 20; ++trial) {
      std::string noise(300, '\0');
      for (char& c : noise) c = static_cast<char>(rng() & 0xff);
      if (name == "garbage.ply") noise = "ply\nformat ascii 1.0\n" + noise;
      for (char& c : noise) {
        if (c == '\n') c = 'x';  // one long first line (the header line quoted)
      }
      const InputError e = read_error(dir, name, noise);
      const std::string what = e.what();
      for (const char c : what) {
        ASSERT_TRUE(c >= 0x20 && c <= 0x7e)
            << name << ": byte " << int(static_cast<unsigned char>(c)) << " in " << what;
      }
      EXPECT_LT(e.message().size(), 120u) << what;
    }
  }
}

}  // namespace
}  // namespace roverkit::io
