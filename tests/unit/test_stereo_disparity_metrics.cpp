// Unit tests of evaluation/disparity_metrics (methods.md §1.6): the KITTI background fill and
// bad-k on hand-made maps, the GT non-occluded mask on a hand-made row, the Middlebury loader
// (scales, masks), and a golden check of the whole scoring: OpenCV SGBM with methods.md §1.3's
// parameters must reproduce methods.md's Middlebury table within its ±0.5 points.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/evaluation/disparity_metrics.hpp"
#include "roverkit/stereo/matcher.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::evaluation {
namespace {

using roverkit::testing::expect_input_error;

constexpr float kInf = std::numeric_limits<float>::infinity();
const std::string kMiddlebury = std::string(ROVERKIT_SHARED_DATA_DIR) + "/middlebury";

cv::Mat row(const std::vector<float>& values) {
  cv::Mat m(1, static_cast<int>(values.size()), CV_32FC1);
  for (std::size_t i = 0; i < values.size(); ++i) m.at<float>(0, static_cast<int>(i)) = values[i];
  return m;
}

std::vector<float> values(const cv::Mat& m) {
  std::vector<float> v;
  for (int u = 0; u < m.cols; ++u) v.push_back(m.at<float>(0, u));
  return v;
}

TEST(DisparityFill, EachInvalidRunTakesTheSmallerNeighbour) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Leading run: only a right neighbour; inner runs: the smaller side; trailing: the left one.
  EXPECT_EQ(values(fill_invalid_background(row({kInf, kInf, 5, kInf, kInf, 3, 7, nan, 9, kInf}))),
            (std::vector<float>{5, 5, 5, 3, 3, 3, 7, 7, 9, 9}));
  EXPECT_EQ(values(fill_invalid_background(row({4, 6, 2}))), (std::vector<float>{4, 6, 2}));
  // A row with nothing valid stays invalid.
  const std::vector<float> empty = values(fill_invalid_background(row({kInf, kInf})));
  EXPECT_TRUE(std::isinf(empty[0]) && std::isinf(empty[1]));
  // Rows are independent.
  cv::Mat two(2, 3, CV_32FC1, cv::Scalar(kInf));
  two.at<float>(0, 0) = 1;
  two.at<float>(1, 2) = 2;
  const cv::Mat f = fill_invalid_background(two);
  EXPECT_EQ(f.at<float>(0, 2), 1.0f);
  EXPECT_EQ(f.at<float>(1, 0), 2.0f);
}

TEST(DisparityScore, BadKOnAHandMadeMap) {
  //            error:   0    0.9   1.5   2.5   inf  (masked out: 10)
  const cv::Mat gt = row({10, 10, 10, 10, 10, 10});
  const cv::Mat d = row({10, 10.9f, 11.5f, 7.5f, kInf, 20});
  cv::Mat mask(1, 6, CV_8UC1, cv::Scalar(255));
  mask.at<unsigned char>(0, 5) = 0;
  EXPECT_DOUBLE_EQ(bad_pixel_percent(d, gt, mask, 1.0), 60.0);  // 1.5, 2.5, inf
  EXPECT_DOUBLE_EQ(bad_pixel_percent(d, gt, mask, 2.0), 40.0);  // 2.5, inf
  EXPECT_DOUBLE_EQ(bad_pixel_percent(d, gt, mask, 3.0), 20.0);  // inf
  const DisparityScore s = score_disparity(d, gt, mask);
  EXPECT_EQ(s.pixels, 5u);
  EXPECT_DOUBLE_EQ(s.invalid_pct, 20.0);
  EXPECT_DOUBLE_EQ(s.bad1_unfilled_pct, 60.0);
  EXPECT_DOUBLE_EQ(s.bad2_unfilled_pct, 40.0);
  // Filled: the inf takes min(7.5, 20) = 7.5, an error of 2.5.
  EXPECT_DOUBLE_EQ(s.bad1_pct, 60.0);
  EXPECT_DOUBLE_EQ(s.bad2_pct, 40.0);
  // A difference of exactly k is not bad.
  EXPECT_DOUBLE_EQ(
      bad_pixel_percent(row({12}), row({10}), cv::Mat(1, 1, CV_8UC1, cv::Scalar(1)), 2.0), 0.0);
}

TEST(DisparityScore, MismatchedInputsAreInputErrors) {
  const cv::Mat a(4, 5, CV_32FC1, cv::Scalar(1)), b(4, 6, CV_32FC1, cv::Scalar(1));
  const cv::Mat m(4, 5, CV_8UC1, cv::Scalar(255));
  expect_input_error([&] { score_disparity(a, b, m); });
  expect_input_error([&] { score_disparity(a, a, cv::Mat(4, 5, CV_32FC1)); });
  expect_input_error([&] { score_disparity(cv::Mat(4, 5, CV_16SC1), a, m); });
}

TEST(GtMask, ZBufferAndLeftRightConsistency) {
  // Background at 2 px, a foreground step at 5 px from u = 6: left pixels 3..5 land on right
  // pixels 1..3, which the foreground (6 - 5 = 1 onwards) covers; u = 0, 1 land left of the image.
  const cv::Mat gt = row({2, 2, 2, 2, 2, 2, 5, 5, 5, 5, kInf, 2});
  const cv::Mat mask = gt_nonoccluded_mask(gt, cv::Mat());
  std::vector<int> visible;
  for (int u = 0; u < mask.cols; ++u) visible.push_back(mask.at<unsigned char>(0, u) ? 1 : 0);
  EXPECT_EQ(visible, (std::vector<int>{0, 0, 1, 0, 0, 0, 1, 1, 1, 1, 0, 1}));
  // With a right GT: u = 7 lands on right pixel 2, which says 3 px: |5 - 3| > 1 fails; u = 8
  // lands on 3 (4.5 px: agrees within 1); u = 11 lands on 9, unknown in the right GT: fails.
  const cv::Mat gt_right = row({5, 5, 3, 4.5f, 5, 5, 5, 5, 5, kInf, 2, 2});
  const cv::Mat lr = gt_nonoccluded_mask(gt, gt_right, 1.0);
  std::vector<int> agree;
  for (int u = 0; u < lr.cols; ++u) agree.push_back(lr.at<unsigned char>(0, u) ? 1 : 0);
  EXPECT_EQ(agree, (std::vector<int>{0, 0, 0, 0, 0, 0, 1, 0, 1, 1, 0, 0}));
}

TEST(Middlebury, LoadsScalesAndMasks) {
  const StereoBenchmarkPair t = load_middlebury_pair(kMiddlebury, "tsukuba");
  EXPECT_EQ(t.left.size(), cv::Size(384, 288));
  EXPECT_TRUE(t.gt_right.empty());
  double lo = 0, hi = 0;
  cv::minMaxLoc(t.gt(cv::Rect(18, 18, 384 - 36, 288 - 36)), &lo, &hi);
  EXPECT_EQ(lo, 5.0);  // README: integers {5, ..., 14}
  EXPECT_EQ(hi, 14.0);
  EXPECT_EQ(cv::countNonZero(t.noc(cv::Rect(0, 0, 384, 18))), 0);  // the border is not scored
  EXPECT_EQ(t.num_disparities, 16);

  const StereoBenchmarkPair c = load_middlebury_pair(kMiddlebury, "cones");
  EXPECT_EQ(cv::countNonZero(c.noc), 143926);  // README: the mask file's 255 pixels
  EXPECT_EQ(c.num_disparities, 64);
  const StereoBenchmarkPair v = load_middlebury_pair(kMiddlebury, "venus");
  cv::minMaxLoc(v.gt, &lo, &hi);
  EXPECT_EQ(lo, 3.0);  // README: 3.0-19.75 (÷8)
  EXPECT_EQ(hi, 19.75);
  EXPECT_FALSE(v.gt_right.empty());
  const StereoBenchmarkPair te = load_middlebury_pair(kMiddlebury, "teddy");
  cv::Mat known = te.gt < kInf;
  cv::minMaxLoc(te.gt, &lo, &hi, nullptr, nullptr, known);
  EXPECT_EQ(lo, 12.5);  // README: 12.5-52.75 (÷4)
  EXPECT_EQ(hi, 52.75);
  // The derived masks leave out the occlusions: a few % of the known pixels.
  const double noc_share = cv::countNonZero(te.noc) / static_cast<double>(cv::countNonZero(known));
  EXPECT_GT(noc_share, 0.80);
  EXPECT_LT(noc_share, 0.98);

  EXPECT_NE(
      expect_input_error([&] { load_middlebury_pair(kMiddlebury, "art"); }).message().find("art"),
      std::string::npos);
  expect_input_error([&] { load_middlebury_pair(kMiddlebury + "/nosuch", "venus"); });
}

// methods.md §1.6: SGBM bs5 with §1.3's parameters, bad-1 / bad-2 (filled, noc).
struct TableRow {
  const char* pair;
  double bad1, bad2;
};
constexpr TableRow kTable[] = {
    {"tsukuba", 4.6, 3.3}, {"venus", 2.5, 1.3}, {"teddy", 14.2, 8.9}, {"cones", 6.6, 5.2}};

stereo::MatcherOptions methods_options(int num_disparities) {
  stereo::MatcherOptions o;  // every field set, so the check does not move with the defaults
  o.mode = "sgbm";
  o.block_size = 5;
  o.p1 = 8 * 3 * 25;   // 8·cn·bs², colour
  o.p2 = 32 * 3 * 25;  // 32·cn·bs²
  o.min_disparity = 0;
  o.num_disparities = num_disparities;
  o.disp12_max_diff = 1;
  o.pre_filter_cap = 63;
  o.uniqueness_ratio = 10;
  o.speckle_window_size = 100;
  o.speckle_range = 2;
  o.left_right_check = false;
  o.threads = 1;
  return o;
}

TEST(Middlebury, MethodsTableIsReproducedWithinHalfAPoint) {
  for (const TableRow& r : kTable) {
    const StereoBenchmarkPair p = load_middlebury_pair(kMiddlebury, r.pair);
    const cv::Mat d =
        stereo::compute_disparity(p.left, p.right, methods_options(p.num_disparities));
    const DisparityScore s = score_disparity(d, p.gt, p.noc);
    EXPECT_NEAR(s.bad2_pct, r.bad2, 0.5) << r.pair;
    EXPECT_NEAR(s.bad1_pct, r.bad1, 0.5) << r.pair;
    std::printf(
        "[ info ] %-7s SGBM bs5: bad-1 %.2f (table %.1f), bad-2 %.2f (table %.1f), "
        "bad-2 unfilled %.2f, invalid %.2f %%\n",
        r.pair, s.bad1_pct, r.bad1, s.bad2_pct, r.bad2, s.bad2_unfilled_pct, s.invalid_pct);
  }
}

TEST(Middlebury, DefaultsAreNoWorseThanMethodsSgbm) {
  // Issue 4's target: compute_disparity with its defaults (num_disparities per pair) has a bad-2
  // no worse than SGBM with methods.md's parameters, on every pair.
  for (const TableRow& r : kTable) {
    const StereoBenchmarkPair p = load_middlebury_pair(kMiddlebury, r.pair);
    stereo::MatcherOptions o;
    o.num_disparities = p.num_disparities;
    const double ours =
        score_disparity(stereo::compute_disparity(p.left, p.right, o), p.gt, p.noc).bad2_pct;
    const double base = score_disparity(stereo::compute_disparity(
                                            p.left, p.right, methods_options(p.num_disparities)),
                                        p.gt, p.noc)
                            .bad2_pct;
    EXPECT_LE(ours, base + 1e-9) << r.pair;
  }
}

}  // namespace
}  // namespace roverkit::evaluation
