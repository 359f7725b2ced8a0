// Unit tests of stereo::compute_disparity (methods.md §1.3, §1.4, §1.6): a synthetic
// fronto-parallel plane at a known subpixel disparity, the invalid conventions (+inf, the left
// band), the left band matched on padded images, the explicit left-right check, the thread scope,
// options from YAML, and bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/io/yaml.hpp"
#include "roverkit/stereo/matcher.hpp"
#include "roverkit/stereo/rectification.hpp"
#include "roverkit/stereo/stereo_pipeline.hpp"

namespace roverkit::stereo {
namespace {

using roverkit::testing::expect_input_error;

constexpr int kSuper = 4;  // supersampling of the synthetic texture

/// A rectified pair of a fronto-parallel textured plane at disparity `d_px` (a multiple of
/// 1/kSuper): a smooth random texture at kSuper× resolution, the right view shifted by
/// kSuper·d_px there (x_right = x_left - d), both box-filtered down, so the shift is exact.
void plane_pair(int width, int height, double d_px, int channels, cv::Mat& left, cv::Mat& right,
                unsigned seed = 7) {
  const int shift = static_cast<int>(std::lround(d_px * kSuper));
  const int big_w = (width + 8) * kSuper + shift, big_h = height * kSuper;
  cv::Mat noise(big_h, big_w, CV_32FC(channels));
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0.0), cv::Scalar::all(255.0));
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.2 * kSuper);
  cv::normalize(noise.reshape(1), noise, 0, 255, cv::NORM_MINMAX);
  noise = noise.reshape(channels);
  const cv::Mat l_big = noise(cv::Rect(0, 0, width * kSuper, big_h));
  const cv::Mat r_big = noise(cv::Rect(shift, 0, width * kSuper, big_h));  // right(x) = left(x + d)
  cv::Mat lf, rf;
  cv::resize(l_big, lf, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  cv::resize(r_big, rf, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  lf.convertTo(left, CV_8U);
  rf.convertTo(right, CV_8U);
}

struct Stats {
  int valid = 0, outside_band = 0;
  double median_abs_err = 0, rms_correct = 0;  // px; rms over pixels within 1 px
};

/// Over columns [band, u_end) (u_end -1: to the last column).
Stats plane_stats(const cv::Mat& d, double truth, int band, int u_end = -1) {
  Stats s;
  std::vector<double> err;
  double sse = 0;
  int correct = 0;
  if (u_end < 0) u_end = d.cols;
  for (int v = 0; v < d.rows; ++v)
    for (int u = band; u < u_end; ++u) {
      ++s.outside_band;
      const float x = d.at<float>(v, u);
      if (!std::isfinite(x)) continue;
      ++s.valid;
      const double e = static_cast<double>(x) - truth;
      err.push_back(std::abs(e));
      if (std::abs(e) <= 1.0) {
        sse += e * e;
        ++correct;
      }
    }
  if (!err.empty()) {
    std::nth_element(err.begin(), err.begin() + static_cast<long>(err.size() / 2), err.end());
    s.median_abs_err = err[err.size() / 2];
  }
  s.rms_correct = correct ? std::sqrt(sse / correct) : std::nan("");
  return s;
}

TEST(Matcher, PlaneAtKnownSubpixelDisparity) {
  for (const int channels : {1, 3}) {
    for (const char* mode : {"sgbm", "sgbm_3way", "hh", "hh4"}) {
      cv::Mat left, right;
      plane_pair(256, 160, 12.25, channels, left, right);
      MatcherOptions o;
      o.mode = mode;
      o.num_disparities = 32;
      const cv::Mat d = compute_disparity(left, right, o);
      ASSERT_EQ(d.type(), CV_32FC1);
      ASSERT_EQ(d.size(), left.size());
      const Stats s = plane_stats(d, 12.25, o.num_disparities);
      SCOPED_TRACE(std::string(mode) + " cn=" + std::to_string(channels));
      EXPECT_GT(s.valid, 0.9 * s.outside_band);
      EXPECT_LT(s.median_abs_err, 0.1);
      EXPECT_LT(s.rms_correct, 0.25);  // methods.md §1.7's subpixel goal, for the record
      RecordProperty(std::string("subpixel_rms_px_") + mode + "_cn" + std::to_string(channels),
                     std::to_string(s.rms_correct));
      std::printf(
          "[ info ] plane d=12.25 %s cn=%d: valid %.1f %%, median |err| %.3f px, "
          "subpixel RMS %.3f px\n",
          mode, channels, 100.0 * s.valid / s.outside_band, s.median_abs_err, s.rms_correct);
    }
  }
}

TEST(Matcher, InvalidPixelsArePositiveInfinityAndTheLeftBandIsInvalid) {
  cv::Mat left, right;
  plane_pair(200, 120, 9.5, 1, left, right);
  for (const int min_d : {0, 4}) {
    MatcherOptions o;
    o.min_disparity = min_d;
    o.num_disparities = 16;
    const cv::Mat d = compute_disparity(left, right, o);
    int inf = 0;
    for (int v = 0; v < d.rows; ++v)
      for (int u = 0; u < d.cols; ++u) {
        const float x = d.at<float>(v, u);
        ASSERT_FALSE(std::isnan(x)) << u << "," << v;
        if (u < min_d + o.num_disparities) {
          ASSERT_TRUE(std::isinf(x) && x > 0) << "band pixel " << u << "," << v << " = " << x;
        }
        if (std::isinf(x)) {
          ASSERT_GT(x, 0.0f);
          ++inf;
        } else {
          // SGBM's invalid value (min_d - 1) never shows through as a finite disparity.
          ASSERT_GE(x, static_cast<float>(min_d)) << u << "," << v;
          ASSERT_LT(x, static_cast<float>(min_d + o.num_disparities)) << u << "," << v;
        }
      }
    EXPECT_GE(inf, (min_d + o.num_disparities) * d.rows);
  }
}

// match_left_band: the band SGBM leaves out comes back where the right image sees its match
// (u - d >= block / 2), within 0.2 px, the rest of the image as without it; where the right image
// does not see the match, the band stays invalid.
TEST(Matcher, LeftBandMatchesWhereTheRightImageSeesIt) {
  cv::Mat left, right;
  const double truth = 12.25;
  plane_pair(256, 160, truth, 1, left, right);
  for (const bool vertical_symmetric : {false, true}) {
    for (const bool lr_check : {false, true}) {
      SCOPED_TRACE(std::string("vertical_symmetric ") + (vertical_symmetric ? "on" : "off") +
                   ", lr_check " + (lr_check ? "on" : "off"));
      MatcherOptions o;
      o.num_disparities = 32;
      o.vertical_symmetric = vertical_symmetric;
      o.left_right_check = lr_check;
      const Stats without =
          plane_stats(compute_disparity(left, right, o), truth, o.num_disparities);
      o.match_left_band = true;
      const cv::Mat d = compute_disparity(left, right, o);
      ASSERT_EQ(d.size(), left.size());
      const int half = o.block_size / 2;
      // The band's columns whose match's block lies inside the right image.
      const int first_seen = static_cast<int>(std::ceil(truth)) + half;
      int band_seen = 0;
      for (int v = 0; v < d.rows; ++v)
        for (int u = 0; u < o.num_disparities; ++u) {
          const float x = d.at<float>(v, u);
          ASSERT_FALSE(std::isnan(x));
          if (u >= first_seen) ++band_seen;
          if (!std::isfinite(x)) {
            ASSERT_GT(x, 0.0f);
            continue;
          }
          // Never a match into the padding.
          ASSERT_GE(static_cast<double>(u - half), static_cast<double>(x)) << u << "," << v;
        }
      const Stats band = plane_stats(d, truth, 0, o.num_disparities);
      const int band_valid = band.valid;
      ASSERT_GT(band_valid, 0.85 * band_seen);
      // SGBM's paths that enter from the padding leave the band's parabola fits a little rougher
      // (0.125 against 0.0625 px here); the subpixel refinement takes both further.
      const double band_median = band.median_abs_err;
      EXPECT_LT(band_median, 0.2);
      // Outside the band, as good as without the option.
      const Stats s = plane_stats(d, truth, o.num_disparities);
      EXPECT_GT(s.valid, 0.95 * without.valid);
      EXPECT_LE(s.median_abs_err, without.median_abs_err + 0.02);
      std::printf(
          "[ info ] left band (vsym %d, lr %d): %d of %d band pixels the right image sees "
          "valid, median |err| %.3f px (outside the band %.3f, without the option %.3f)\n",
          vertical_symmetric, lr_check, band_valid, band_seen, band_median, s.median_abs_err,
          without.median_abs_err);
    }
  }
}

TEST(Matcher, ExplicitLeftRightCheckOnlyRemovesPixels) {
  // A plane at 10 px with a square in front at 20 px. Left columns 110..119 of the square's rows
  // are background hidden from the right camera by the square: the check should drop them.
  cv::Mat left, right, fl, fr;
  plane_pair(240, 160, 10.0, 1, left, right, 3);
  plane_pair(240, 160, 20.0, 1, fl, fr, 4);
  const cv::Rect square(120, 40, 60, 60);
  const cv::Rect square_right = square - cv::Point(20, 0);
  fl(square).copyTo(left(square));
  fr(square_right).copyTo(right(square_right));
  MatcherOptions o;
  o.num_disparities = 32;
  const cv::Mat plain = compute_disparity(left, right, o);
  o.left_right_check = true;
  const cv::Mat checked = compute_disparity(left, right, o);
  int kept = 0, kept_right = 0, occluded_plain = 0, occluded_checked = 0;
  for (int v = 0; v < plain.rows; ++v)
    for (int u = o.num_disparities; u < plain.cols; ++u) {
      const float a = plain.at<float>(v, u), b = checked.at<float>(v, u);
      const bool occluded = v >= square.y && v < square.br().y && u >= 110 && u < 120;
      occluded_plain += occluded && std::isfinite(a) ? 1 : 0;
      occluded_checked += occluded && std::isfinite(b) ? 1 : 0;
      if (!std::isfinite(b)) continue;
      ASSERT_EQ(a, b) << u << "," << v;  // the same left pass: kept pixels are unchanged
      ++kept;
      const float truth = square.contains({u, v}) ? 20.0f : 10.0f;
      kept_right += std::abs(b - truth) <= 1.0f ? 1 : 0;
    }
  EXPECT_GT(kept, plain.rows * (plain.cols - 32) * 8 / 10);
  EXPECT_GT(kept_right, kept * 98 / 100);
  EXPECT_LE(occluded_checked, occluded_plain);
  EXPECT_LT(occluded_checked, 10 * square.height / 4);  // most of the hidden strip is invalid
  std::printf("[ info ] hidden strip valid: %d without, %d with the explicit check (of %d)\n",
              occluded_plain, occluded_checked, 10 * square.height);
}

TEST(Matcher, ThreadsOptionIsScopedToTheCall) {
  cv::Mat left, right;
  plane_pair(160, 96, 8.0, 1, left, right);
  const int before = cv::getNumThreads();
  MatcherOptions o;
  o.num_disparities = 16;
  o.threads = 1;
  compute_disparity(left, right, o);
  EXPECT_EQ(cv::getNumThreads(), before);
  o.threads = 2;
  const cv::Mat two = compute_disparity(left, right, o);
  EXPECT_EQ(cv::getNumThreads(), before);
  o.threads = 1;
  const cv::Mat one = compute_disparity(left, right, o);
  EXPECT_EQ(cv::norm(one != two, cv::NORM_L1), 0.0);  // same output whatever the thread count
}

TEST(Matcher, SizeMismatchNamesBothSizes) {
  const cv::Mat a(480, 640, CV_8UC1, cv::Scalar(0)), b(240, 320, CV_8UC1, cv::Scalar(0));
  const InputError e = expect_input_error([&] { compute_disparity(a, b, MatcherOptions{}); });
  EXPECT_EQ(e.message(), "left and right images differ in size (640x480 vs 320x240)");
}

TEST(Matcher, TypeMismatchAndNon8BitImagesAreInputErrors) {
  const cv::Mat grey(100, 200, CV_8UC1, cv::Scalar(0)), colour(100, 200, CV_8UC3, cv::Scalar(0));
  const cv::Mat deep(100, 200, CV_16UC1, cv::Scalar(0));
  MatcherOptions o;
  o.num_disparities = 16;
  EXPECT_NE(expect_input_error([&] { compute_disparity(grey, colour, o); }).message().find("type"),
            std::string::npos);
  EXPECT_NE(expect_input_error([&] { compute_disparity(deep, deep, o); }).message().find("8-bit"),
            std::string::npos);
  EXPECT_NE(expect_input_error([&] { compute_disparity(cv::Mat(), cv::Mat(), o); })
                .message()
                .find("empty"),
            std::string::npos);
}

// The pipeline takes a pair of one bit depth (a 16-bit image is scaled to 8 bits, an 8-bit one is
// not: a 16-bit left with an 8-bit right was matched as it came), 8 or 16 bits, grey or colour;
// the error names the image at fault (the right one for a mismatch).
TEST(StereoPipeline, PairOfOneMatchableDepthAndChannelCount) {
  const cv::Size size(64, 32);
  const cv::Mat g8(size, CV_8UC1, cv::Scalar(7)), g16(size, CV_16UC1, cv::Scalar(700));
  EXPECT_NO_THROW(check_pair(g8, g8, "l.png", "r.png"));
  EXPECT_NO_THROW(check_pair(g16, g16, "l.png", "r.png"));
  const auto expect = [](const std::function<void()>& f, const std::string& file,
                         const std::string& message) {
    const InputError e = roverkit::testing::expect_input_error(f);
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.message(), message);
  };
  expect([&] { check_pair(g16, g8, "l.png", "r.png"); }, "r.png",
         "left and right images differ in bit depth (16-bit and 8-bit)");
  expect([&] { check_pair(g8, g16, "l.png", "r.png"); }, "r.png",
         "left and right images differ in bit depth (8-bit and 16-bit)");
  const cv::Mat f32(size, CV_32FC1, cv::Scalar(0.5f)), c4(size, CV_8UC4, cv::Scalar::all(9));
  expect([&] { check_pair(f32, f32, "l.pfm", "r.pfm"); }, "l.pfm",
         "stereo images must be 8- or 16-bit, not 32-bit float");
  expect([&] { check_pair(g8, f32, "l.png", "r.pfm"); }, "r.pfm",
         "stereo images must be 8- or 16-bit, not 32-bit float");
  expect([&] { check_pair(c4, c4, "l.png", "r.png"); }, "l.png",
         "stereo images must be grey or colour (1 or 3 channels), not 4 channels");
  const cv::Mat c3(size, CV_8UC3, cv::Scalar::all(9));
  expect([&] { check_pair(g8, c3, "l.png", "r.png"); }, "r.png",
         "left and right images differ in channels (1 and 3)");
  // process() checks the pair before any work.
  const StereoPipeline pipeline(from_rectified(size, 100.0, 0.1), StereoOptions{});
  expect([&] { pipeline.process(g16, g8, "l.png", "r.png"); }, "r.png",
         "left and right images differ in bit depth (16-bit and 8-bit)");
}

TEST(Matcher, DisparityRangeWiderThanTheImageIsAnInputError) {
  const cv::Mat img(100, 64, CV_8UC1, cv::Scalar(0));
  MatcherOptions o;
  o.block_size = 5;
  o.num_disparities = 64;  // leaves no column to match
  const InputError e = expect_input_error([&] { compute_disparity(img, img, o); });
  EXPECT_NE(e.message().find("the disparity range [0, 64) leaves 0 of 64 columns"),
            std::string::npos)
      << e.message();
  // block_size/2 = 2 columns left: still nondeterministic in OpenCV, still refused.
  const cv::Mat img66(100, 66, CV_8UC1, cv::Scalar(0));
  expect_input_error([&] { compute_disparity(img66, img66, o); });
  // Three columns are more than block_size/2: accepted.
  const cv::Mat img67(100, 67, CV_8UC1, cv::Scalar(0));
  EXPECT_NO_THROW(compute_disparity(img67, img67, o));
  // check_matchable, which callers run before matching, draws the same line.
  expect_input_error([&] { check_matchable(o, cv::Size(66, 100)); });
  EXPECT_NO_THROW(check_matchable(o, cv::Size(67, 100)));
  // ... and for rows: more than block_size/2 of them.
  expect_input_error([&] { check_matchable(o, cv::Size(200, 2)); });
  EXPECT_NO_THROW(check_matchable(o, cv::Size(200, 3)));
}

TEST(MatcherOptions, ResolvedPenaltiesAreSgbmsDefaults) {
  MatcherOptions o;
  o.block_size = 5;
  EXPECT_EQ(o.resolved_p1(1), 8 * 25);
  EXPECT_EQ(o.resolved_p2(3), 32 * 3 * 25);
  o.p1 = 7;
  o.p2 = 9;
  EXPECT_EQ(o.resolved_p1(3), 7);
  EXPECT_EQ(o.resolved_p2(1), 9);
}

TEST(MatcherOptions, CheckNamesTheKey) {
  struct Case {
    const char* key;
    void (*set)(MatcherOptions&);
  };
  const Case cases[] = {
      {"num_disparities", [](MatcherOptions& o) { o.num_disparities = 20; }},
      {"num_disparities", [](MatcherOptions& o) { o.num_disparities = 0; }},
      {"num_disparities", [](MatcherOptions& o) { o.num_disparities = -16; }},
      {"block_size", [](MatcherOptions& o) { o.block_size = 4; }},
      {"block_size", [](MatcherOptions& o) { o.block_size = 33; }},
      {"mode", [](MatcherOptions& o) { o.mode = "bm"; }},
      {"p1", [](MatcherOptions& o) { o.p1 = -1; }},
      {"p2", [](MatcherOptions& o) { o.p1 = 100, o.p2 = 50; }},
      {"pre_filter_cap", [](MatcherOptions& o) { o.pre_filter_cap = 14; }},
      {"pre_filter_cap", [](MatcherOptions& o) { o.pre_filter_cap = 64; }},
      {"disp12_max_diff", [](MatcherOptions& o) { o.disp12_max_diff = 0; }},
      {"min_disparity", [](MatcherOptions& o) { o.min_disparity = 5000; }},
      {"uniqueness_ratio", [](MatcherOptions& o) { o.uniqueness_ratio = 101; }},
      {"speckle_window_size", [](MatcherOptions& o) { o.speckle_window_size = -1; }},
      {"speckle_range", [](MatcherOptions& o) { o.speckle_range = -1; }},
      {"lr_max_diff", [](MatcherOptions& o) { o.lr_max_diff = std::nan(""); }},
      {"lr_max_diff", [](MatcherOptions& o) { o.lr_max_diff = 0.0; }},
      {"lr_max_diff", [](MatcherOptions& o) { o.lr_max_diff = INFINITY; }},
      {"threads", [](MatcherOptions& o) { o.threads = -1; }},
  };
  EXPECT_NO_THROW(MatcherOptions{}.check());
  for (const Case& c : cases) {
    MatcherOptions o;
    c.set(o);
    const InputError e = expect_input_error([&] { o.check(); });
    EXPECT_NE(e.message().find(std::string("'") + c.key + "'"), std::string::npos)
        << c.key << ": " << e.message();
    // compute_disparity checks its options first.
    const cv::Mat img(64, 128, CV_8UC1, cv::Scalar(0));
    expect_input_error([&] { compute_disparity(img, img, o); });
  }
  MatcherOptions o;
  o.num_disparities = 20;
  EXPECT_NE(expect_input_error([&] { o.check(); }).message().find("multiple of 16"),
            std::string::npos);
}

TEST(MatcherOptions, P2NotAboveTheDefaultP1IsRefused) {
  // p1 left at its default 8·cn·bs² = 200 for grey bs5; p2 = 150 is not above it.
  MatcherOptions o;
  o.block_size = 5;
  o.p2 = 150;
  o.num_disparities = 16;
  const cv::Mat img(64, 128, CV_8UC1, cv::Scalar(0));
  const InputError e = expect_input_error([&] { compute_disparity(img, img, o); });
  EXPECT_NE(e.message().find("'p2'"), std::string::npos) << e.message();
}

TEST(MatcherOptions, ReadFromYaml) {
  io::YamlMap m(io::load_yaml_string("mode: hh\nblock_size: 7\nnum_disparities: 32\n"
                                     "left_right_check: true\nlr_max_diff: 0.5\nthreads: 0\n"
                                     "match_left_band: true\n",
                                     "matcher.yaml"),
                "matcher.yaml");
  const MatcherOptions o = read_matcher_options(m);
  EXPECT_EQ(o.mode, "hh");
  EXPECT_EQ(o.block_size, 7);
  EXPECT_EQ(o.num_disparities, 32);
  EXPECT_TRUE(o.left_right_check);
  EXPECT_EQ(o.lr_max_diff, 0.5);
  EXPECT_EQ(o.threads, 0);
  EXPECT_TRUE(o.match_left_band);
  EXPECT_EQ(o.uniqueness_ratio, MatcherOptions{}.uniqueness_ratio);  // defaults kept

  io::YamlMap empty(io::load_yaml_string("{}", "e.yaml"), "e.yaml");
  EXPECT_EQ(read_matcher_options(empty).mode, MatcherOptions{}.mode);
}

TEST(MatcherOptions, YamlErrorsNameTheFileAndKey) {
  const auto read = [](const std::string& text) {
    io::YamlMap m(io::load_yaml_string(text, "m.yaml"), "m.yaml");
    return read_matcher_options(m);
  };
  InputError e = expect_input_error([&] { read("num_disparities: 40\n"); });
  EXPECT_NE(e.message().find("'num_disparities'"), std::string::npos) << e.message();
  EXPECT_EQ(e.file(), "m.yaml");
  e = expect_input_error([&] { read("lr_max_diff: .nan\n"); });
  EXPECT_NE(e.message().find("lr_max_diff"), std::string::npos) << e.message();
  EXPECT_EQ(e.file(), "m.yaml");
  e = expect_input_error([&] { read("blocksize: 5\n"); });
  EXPECT_NE(e.message().find("blocksize"), std::string::npos) << e.message();
  e = expect_input_error([&] { read("block_size: 5.5\n"); });
  EXPECT_NE(e.message().find("block_size"), std::string::npos) << e.message();
}

}  // namespace
}  // namespace roverkit::stereo
