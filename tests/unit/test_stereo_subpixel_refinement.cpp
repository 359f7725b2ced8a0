// Subpixel refinement (stereo/subpixel_refinement): a synthetic rectified pair with a known,
// slanted subpixel disparity, started from SGBM-like quantised values; invalid pixels and bad
// options.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/stereo/subpixel_refinement.hpp"

namespace roverkit::stereo {
namespace {

// A smooth random texture (blurred uniform noise), float, 0..255.
cv::Mat texture(int w, int h) {
  cv::Mat t(h, w, CV_32F);
  cv::RNG rng(7);
  rng.fill(t, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 5.0);  // about 1.2 px of the views: smooth at their scale
  cv::normalize(t, t, 20.0, 235.0, cv::NORM_MINMAX);
  return t;
}

// True disparity of a plane rising down the image like the hazcams' ground: 8 px at the top,
// about 0.05 px more every row, and a gentle slope across.
double true_disparity(int u, int v) { return 8.0 + 0.05 * v + 0.01 * u; }

struct Pair {
  cv::Mat left, right;  // 8-bit
};

// The left image samples the texture at x, the right one where the plane puts the same point:
// with d(x_l, v) = a + b x_l + c v, right pixel u sees x_l = (u + a + c v) / (1 - b). The texture
// is interpolated from a 4x finer image, so neither view is the source grid.
Pair make_pair(int w, int h) {
  const cv::Mat fine = texture(4 * w + 200, h);
  cv::Mat left(h, w, CV_32F), right(h, w, CV_32F);
  const auto sample = [&](double x, int v) {
    const double xs = 4.0 * x + 16.0;
    const int x0 = static_cast<int>(std::floor(xs));
    const double f = xs - x0;
    return static_cast<float>((1.0 - f) * static_cast<double>(fine.at<float>(v, x0)) +
                              f * static_cast<double>(fine.at<float>(v, x0 + 1)));
  };
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      left.at<float>(v, u) = sample(u, v);
      right.at<float>(v, u) = sample((u + 8.0 + 0.05 * v) / (1.0 - 0.01), v);
    }
  }
  Pair p;
  left.convertTo(p.left, CV_8U);
  right.convertTo(p.right, CV_8U);
  return p;
}

// The refined disparity's rms error against the truth, from a start off by up to 0.3 px.
void expect_refines(bool slanted, double max_rms_px) {
  SCOPED_TRACE(slanted ? "slanted windows" : "square windows");
  const int w = 200, h = 120;
  const Pair pair = make_pair(w, h);
  cv::Mat start(h, w, CV_32F), truth(h, w, CV_32F);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      truth.at<float>(v, u) = static_cast<float>(true_disparity(u, v));
      // SGBM-like start: the truth off by up to 0.3 px, locked to 1/4 px.
      const double off = 0.3 * std::sin(0.37 * u + 0.11 * v);
      start.at<float>(v, u) =
          static_cast<float>(std::round(4.0 * (true_disparity(u, v) + off)) / 4.0);
    }
  RefinementOptions o;
  o.enabled = true;
  o.slanted = slanted;
  const cv::Mat refined = refine_disparity(start, pair.left, pair.right, o);
  double e_start = 0.0, e_refined = 0.0;
  int count = 0, changed = 0;
  for (int v = 15; v < h - 15; ++v)
    for (int u = 30; u < w - 15; ++u) {
      e_start += std::pow(static_cast<double>(start.at<float>(v, u) - truth.at<float>(v, u)), 2);
      e_refined +=
          std::pow(static_cast<double>(refined.at<float>(v, u) - truth.at<float>(v, u)), 2);
      changed += refined.at<float>(v, u) != start.at<float>(v, u);
      ++count;
    }
  const double rms_start = std::sqrt(e_start / count), rms_refined = std::sqrt(e_refined / count);
  std::printf(
      "[ refine ] slanted %d: rms disparity error %.3f px -> %.3f px (%d of %d pixels moved)\n",
      int(slanted), rms_start, rms_refined, changed, count);
  EXPECT_GT(rms_start, 0.2);
  EXPECT_LT(rms_refined, max_rms_px);
  EXPECT_GT(changed, count * 9 / 10);
}

TEST(SubpixelRefinement, RecoversASlantedSubpixelDisparity) {
  // The slant comes from the start itself, whose 0.3 px errors vary over 17 px: it costs a little
  // here (0.07 against 0.05 px), where the plane is nearly fronto-parallel; on the hazcams'
  // ground it is what makes the refinement pay (docs/stereo.md).
  expect_refines(true, 0.08);
  expect_refines(false, 0.06);
}

TEST(SubpixelRefinement, InvalidPixelsAndTexturelessWindowsStayAsTheyWere) {
  const int w = 120, h = 60;
  const Pair pair = make_pair(w, h);
  cv::Mat start(h, w, CV_32F, cv::Scalar(10.0f));
  start.at<float>(30, 60) = std::numeric_limits<float>::infinity();
  start.at<float>(31, 60) = std::numeric_limits<float>::quiet_NaN();
  RefinementOptions o;
  o.enabled = true;
  const cv::Mat refined = refine_disparity(start, pair.left, pair.right, o);
  EXPECT_TRUE(std::isinf(refined.at<float>(30, 60)));
  EXPECT_TRUE(std::isnan(refined.at<float>(31, 60)));
  EXPECT_EQ(refined.at<float>(0, 0), 10.0f);  // the window would leave the image
  // A uniform pair has no texture to refine on.
  const cv::Mat flat(h, w, CV_8U, cv::Scalar(128));
  const cv::Mat same = refine_disparity(start, flat, flat, o);
  int moved = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const float a = same.at<float>(v, u), b = start.at<float>(v, u);
      moved += !(a == b || (std::isnan(a) && std::isnan(b)));
    }
  EXPECT_EQ(moved, 0);
}

TEST(SubpixelRefinement, OptionsAreChecked) {
  const cv::Mat d(10, 10, CV_32F, cv::Scalar(1.0f)), img(10, 10, CV_8U, cv::Scalar(0));
  const auto bad = [&](const char* what, auto set) {
    RefinementOptions o;
    set(o);
    SCOPED_TRACE(what);
    testing::expect_input_error([&] { o.check(); });
    testing::expect_input_error([&] { refine_disparity(d, img, img, o); });
  };
  bad("even window", [](RefinementOptions& o) { o.window = 8; });
  bad("window 1", [](RefinementOptions& o) { o.window = 1; });
  bad("iterations 0", [](RefinementOptions& o) { o.iterations = 0; });
  bad("max change 0", [](RefinementOptions& o) { o.max_change_px = 0.0; });
}

}  // namespace
}  // namespace roverkit::stereo
