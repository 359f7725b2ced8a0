// Middlebury stereo benchmark (issue 4): raw OpenCV StereoSGBM with methods.md §1.3's parameters
// at block size 5 beside roverkit with its defaults, through stereo2range's --rectified path
// (stereo::StereoPipeline on from_rectified: match and triangulate, in the time), on tsukuba,
// venus, teddy and cones (numDisparities 16/32/64/64, colour input), scored as methods.md §1.6
// (evaluation/disparity_metrics.hpp); then a list of variants per pair (how the defaults were
// chosen: on all four pairs together), and a matcher-only timing on a 640x480 pair. Everything runs
// on one thread (cv::setNumThreads(1) for the raw calls, MatcherOptions::threads = 1 for roverkit).
// Times are the median of 5 runs. The figures of methods.md are printed beside ours. A plain
// program: it measures and prints, never asserts.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "roverkit/evaluation/disparity_metrics.hpp"
#include "roverkit/io/image_io.hpp"
#include "roverkit/stereo/matcher.hpp"
#include "roverkit/stereo/stereo_pipeline.hpp"

namespace {

using namespace roverkit;

constexpr int kRuns = 5;

// methods.md §1.6 table: SGBM bs5 bad-1, bad-2, bad-2 unfilled, invalid %, best variant; and the
// census-SGM bad-1 goals of §1.7.
struct Reference {
  const char* pair;
  double bad1, bad2, bad2_unfilled, invalid;
  const char* best_variant;
  double bad1_goal;
};
const Reference kReference[] = {
    {"tsukuba", 4.6, 3.3, 4.8, 2.1, "3WAY 2.7", 3.5},
    {"venus", 2.5, 1.3, 6.6, 5.7, "HH 0.96", 1.5},
    {"teddy", 14.2, 8.9, 16.8, 12.4, "3WAY 8.0", 8.0},
    {"cones", 6.6, 5.2, 12.2, 9.7, "bs3 4.8", 4.0},
};

double elapsed_ms(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// Median times [ms] of a and b over kRuns runs each, interleaved (a, b, a, b, ...) so that a
// change in the machine's load falls on both alike.
std::pair<double, double> median_ms(const std::function<void()>& a,
                                    const std::function<void()>& b) {
  std::vector<double> ta, tb;
  for (int i = 0; i < kRuns; ++i) {
    ta.push_back(elapsed_ms(a));
    tb.push_back(elapsed_ms(b));
  }
  return {median(ta), median(tb)};
}

// methods.md §1.3 exactly: MODE_SGBM, P1 = 8·cn·bs², P2 = 32·cn·bs², disp12MaxDiff 1,
// preFilterCap 63, uniquenessRatio 10, speckle 100 / 2, minDisparity 0.
cv::Ptr<cv::StereoSGBM> methods_sgbm(int num_disparities, int channels, int block_size = 5) {
  const int a = block_size * block_size;
  return cv::StereoSGBM::create(0, num_disparities, block_size, 8 * channels * a, 32 * channels * a,
                                1, 63, 10, 100, 2, cv::StereoSGBM::MODE_SGBM);
}

// Raw CV_16S ×16 -> px, +inf where SGBM wrote its invalid value (minDisparity - 1)·16.
cv::Mat raw_to_float(const cv::Mat& raw) {
  cv::Mat d(raw.size(), CV_32FC1);
  for (int v = 0; v < raw.rows; ++v)
    for (int u = 0; u < raw.cols; ++u) {
      const short r = raw.at<short>(v, u);
      d.at<float>(v, u) =
          r == -16 ? std::numeric_limits<float>::infinity() : static_cast<float>(r) / 16.0f;
    }
  return d;
}

// A fronto-parallel textured plane at disparity d_px (a multiple of 1/8): a smooth random
// texture at 8x resolution, the right view shifted by 8·d_px there, both box-filtered down, so the
// shift is exact (as in tests/unit/test_stereo_matcher.cpp). Colour, like the Middlebury pairs.
void plane_pair(double d_px, unsigned seed, cv::Mat& left, cv::Mat& right) {
  constexpr int kSuper = 8, kW = 256, kH = 128;
  const int shift = static_cast<int>(std::lround(d_px * kSuper));
  cv::Mat tex((kH)*kSuper, (kW + 8) * kSuper + shift, CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(tex, cv::RNG::UNIFORM, cv::Scalar::all(0.0), cv::Scalar::all(255.0));
  cv::GaussianBlur(tex, tex, cv::Size(0, 0), 1.2 * kSuper);
  cv::normalize(tex.reshape(1), tex, 0, 255, cv::NORM_MINMAX);
  tex = tex.reshape(3);
  cv::Mat lf, rf;
  cv::resize(tex(cv::Rect(0, 0, kW * kSuper, kH * kSuper)), lf, cv::Size(kW, kH), 0, 0,
             cv::INTER_AREA);
  cv::resize(tex(cv::Rect(shift, 0, kW * kSuper, kH * kSuper)), rf, cv::Size(kW, kH), 0, 0,
             cv::INTER_AREA);
  lf.convertTo(left, CV_8U);
  rf.convertTo(right, CV_8U);
}

// Subpixel RMS [px] over planes at 12, 12.125, ..., 12.875 px, on valid pixels within 1 px
// (methods.md §1.4: the tests measure the subpixel RMS on correct pixels).
double subpixel_rms(const std::function<cv::Mat(const cv::Mat&, const cv::Mat&)>& match) {
  double sse = 0;
  long n = 0;
  for (int k = 0; k < 8; ++k) {
    const double d = 12.0 + k / 8.0;
    cv::Mat left, right;
    plane_pair(d, 7 + static_cast<unsigned>(k), left, right);
    const cv::Mat disp = match(left, right);
    for (int v = 8; v < disp.rows - 8; ++v)
      for (int u = 40; u < disp.cols - 8; ++u) {
        const double e = static_cast<double>(disp.at<float>(v, u)) - d;
        if (!(std::abs(e) <= 1.0)) continue;  // invalid (inf) or wrong
        sse += e * e;
        ++n;
      }
  }
  return n ? std::sqrt(sse / static_cast<double>(n)) : std::nan("");
}

struct Variant {
  std::string name;
  stereo::MatcherOptions options;
};

// methods.md §1.3's set-up as MatcherOptions (colour: cn = 3).
stereo::MatcherOptions methods_options(int block_size = 5) {
  stereo::MatcherOptions o;
  o.mode = "sgbm";
  o.block_size = block_size;
  o.p1 = 8 * 3 * block_size * block_size;
  o.p2 = 32 * 3 * block_size * block_size;
  o.pre_filter_cap = 63;
  o.uniqueness_ratio = 10;
  o.disp12_max_diff = 1;
  o.speckle_window_size = 100;
  o.speckle_range = 2;
  return o;
}

// methods.md's variants of its set-up, then the chosen defaults with one change each.
std::vector<Variant> variants() {
  std::vector<Variant> v;
  auto methods = [&](const std::string& name,
                     const std::function<void(stereo::MatcherOptions&)>& f) {
    stereo::MatcherOptions o = methods_options();
    f(o);
    v.push_back({"M " + name, o});
  };
  methods("sgbm bs5", [](stereo::MatcherOptions&) {});
  methods("3way", [](stereo::MatcherOptions& o) { o.mode = "sgbm_3way"; });
  methods("hh", [](stereo::MatcherOptions& o) { o.mode = "hh"; });
  methods("hh4", [](stereo::MatcherOptions& o) { o.mode = "hh4"; });
  methods("bs3", [](stereo::MatcherOptions& o) { o = methods_options(3); });
  methods("bs7", [](stereo::MatcherOptions& o) { o = methods_options(7); });
  methods("lr", [](stereo::MatcherOptions& o) { o.left_right_check = true; });
  auto ours = [&](const std::string& name, const std::function<void(stereo::MatcherOptions&)>& f) {
    stereo::MatcherOptions o;
    f(o);
    v.push_back({"D " + name, o});
  };
  ours("defaults", [](stereo::MatcherOptions&) {});
  ours("sgbm", [](stereo::MatcherOptions& o) { o.mode = "sgbm"; });
  ours("hh", [](stereo::MatcherOptions& o) { o.mode = "hh"; });
  ours("hh4", [](stereo::MatcherOptions& o) { o.mode = "hh4"; });
  ours("speckle range 2", [](stereo::MatcherOptions& o) { o.speckle_range = 2; });
  ours("speckle 200", [](stereo::MatcherOptions& o) { o.speckle_window_size = 200; });
  ours("uniq 5", [](stereo::MatcherOptions& o) { o.uniqueness_ratio = 5; });
  ours("uniq 15", [](stereo::MatcherOptions& o) { o.uniqueness_ratio = 15; });
  ours("disp12 2", [](stereo::MatcherOptions& o) { o.disp12_max_diff = 2; });
  ours("bs3", [](stereo::MatcherOptions& o) { o.block_size = 3; });
  ours("bs7", [](stereo::MatcherOptions& o) { o.block_size = 7; });
  ours("P1 12cnbs2", [](stereo::MatcherOptions& o) { o.p1 = 12 * 3 * 25; });
  ours("P2 48cnbs2", [](stereo::MatcherOptions& o) { o.p2 = 48 * 3 * 25; });
  ours("pfc 31", [](stereo::MatcherOptions& o) { o.pre_filter_cap = 31; });
  ours("bs3 P1,P2 x1.5", [](stereo::MatcherOptions& o) {
    o.block_size = 3;
    o.p1 = 12 * 3 * 9;
    o.p2 = 48 * 3 * 9;
  });
  ours("bs3 P1 x1.5 pfc31", [](stereo::MatcherOptions& o) {
    o.block_size = 3;
    o.p1 = 12 * 3 * 9;
    o.p2 = 32 * 3 * 9;
    o.pre_filter_cap = 31;
  });
  ours("lr", [](stereo::MatcherOptions& o) { o.left_right_check = true; });
  return v;
}

}  // namespace

int main() try {
  cv::setNumThreads(1);
  const std::string root = std::string(ROVERKIT_SHARED_DATA_DIR) + "/middlebury";
  std::vector<evaluation::StereoBenchmarkPair> pairs;
  for (const std::string& name : evaluation::middlebury_pair_names())
    pairs.push_back(evaluation::load_middlebury_pair(root, name));

  std::printf(
      "# Middlebury 2001/2003, methods.md §1.6 scoring (noc, KITTI fill), one thread, "
      "median of %d runs\n",
      kRuns);
  const stereo::MatcherOptions defaults;
  std::printf(
      "# raw = OpenCV StereoSGBM, methods.md §1.3 parameters, bs5; roverkit = "
      "stereo2range --rectified path (StereoPipeline: match + triangulate), MatcherOptions defaults (mode %s, bs%d, P1 %s, P2 %s, "
      "preFilterCap %d, uniqueness %d, speckle %d/%d px, lr check %s) with the pair's "
      "num_disparities\n",
      defaults.mode.c_str(), defaults.block_size,
      defaults.p1 ? std::to_string(defaults.p1).c_str() : "8·cn·bs²",
      defaults.p2 ? std::to_string(defaults.p2).c_str() : "32·cn·bs²", defaults.pre_filter_cap,
      defaults.uniqueness_ratio, defaults.speckle_window_size, defaults.speckle_range,
      defaults.left_right_check ? "on" : "off");
  std::printf("%-8s %-9s %4s %7s %7s %9s %8s %8s %7s | %-27s %s\n", "pair", "matcher", "ndisp",
              "bad-1", "bad-2", "bad-2unf", "invalid", "ms", "ratio",
              "methods.md bad-1/2 unf (inv)", "best; bad-1 goal");
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const evaluation::StereoBenchmarkPair& p = pairs[i];
    const Reference& r = kReference[i];
    const cv::Ptr<cv::StereoSGBM> sgbm = methods_sgbm(p.num_disparities, p.left.channels());
    stereo::MatcherOptions o;
    o.num_disparities = p.num_disparities;
    // roverkit through stereo2range's --rectified path (no remap; triangulation included in the
    // time): the disparity it scores is the one stereo2range --disparity writes.
    stereo::StereoOptions so;
    so.matcher = o;
    const stereo::StereoPipeline pipeline(stereo::from_rectified(p.left.size(), 1000.0, 0.1), so);
    cv::Mat raw, ours;
    const auto [raw_ms, ours_ms] =
        median_ms([&] { sgbm->compute(p.left, p.right, raw); },
                  [&] { ours = pipeline.process(p.left, p.right, "left", "right").disparity; });
    const evaluation::DisparityScore rs =
        evaluation::score_disparity(raw_to_float(raw), p.gt, p.noc);
    const evaluation::DisparityScore os = evaluation::score_disparity(ours, p.gt, p.noc);

    std::printf(
        "%-8s %-9s %4d %7.2f %7.2f %9.2f %8.2f %8.1f %7s | %4.1f / %4.1f  %4.1f (%4.1f)   "
        "  %s; %.1f\n",
        p.name.c_str(), "raw bs5", p.num_disparities, rs.bad1_pct, rs.bad2_pct,
        rs.bad2_unfilled_pct, rs.invalid_pct, raw_ms, "1.00", r.bad1, r.bad2, r.bad2_unfilled,
        r.invalid, r.best_variant, r.bad1_goal);
    std::printf("%-8s %-9s %4d %7.2f %7.2f %9.2f %8.2f %8.1f %7.2f |\n", "", "roverkit",
                p.num_disparities, os.bad1_pct, os.bad2_pct, os.bad2_unfilled_pct, os.invalid_pct,
                ours_ms, ours_ms / raw_ms);
  }

  {
    const double raw_sub = subpixel_rms([](const cv::Mat& l, const cv::Mat& r) {
      cv::Mat raw;
      methods_sgbm(32, 3)->compute(l, r, raw);
      return raw_to_float(raw);
    });
    const double ours_sub = subpixel_rms([](const cv::Mat& l, const cv::Mat& r) {
      stereo::MatcherOptions o;
      o.num_disparities = 32;
      return stereo::compute_disparity(l, r, o);
    });
    std::printf(
        "subpixel RMS on synthetic colour planes at 12..12.875 px: raw bs5 %.3f px, "
        "roverkit %.3f px (methods.md goal <= 0.25)\n",
        raw_sub, ours_sub);
  }

  // Variants: bad-2 (filled) and time on each pair; means of bad-2, bad-2 unfilled and of the
  // share of wrong (> 2 px) pixels among the valid ones; the summed time.
  std::printf(
      "\n# variants: M = methods.md §1.3 set-up with one change, D = roverkit's defaults "
      "with one change; lr = explicit left-right check; bad-2 %% (ms, median of 3); means over "
      "the pairs of bad-2, bad-2 unfilled and wrong (> 2 px) among valid pixels; sub px = "
      "subpixel RMS on the synthetic planes\n");
  std::printf("%-20s", "variant");
  for (const auto& p : pairs) std::printf(" %16s", p.name.c_str());
  std::printf(" %6s %7s %8s %7s %6s\n", "bad-2", "unfill", "wrong|ok", "sum ms", "sub px");
  std::vector<double> best(pairs.size(), 1e9);
  std::vector<std::string> best_name(pairs.size());
  for (const Variant& var : variants()) {
    std::printf("%-20s", var.name.c_str());
    double sum2 = 0, sum_unfilled = 0, sum_wrong = 0, sum_ms = 0;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const auto& p = pairs[i];
      stereo::MatcherOptions o = var.options;
      o.num_disparities = p.num_disparities;
      cv::Mat d;
      std::vector<double> t;
      for (int k = 0; k < 3; ++k)
        t.push_back(elapsed_ms([&] { d = stereo::compute_disparity(p.left, p.right, o); }));
      const double ms = median(t);
      const evaluation::DisparityScore sc = evaluation::score_disparity(d, p.gt, p.noc);
      std::printf(" %6.2f (%6.1f)", sc.bad2_pct, ms);
      sum2 += sc.bad2_pct;
      sum_unfilled += sc.bad2_unfilled_pct;
      sum_wrong += 100.0 * (sc.bad2_unfilled_pct - sc.invalid_pct) / (100.0 - sc.invalid_pct);
      sum_ms += ms;
      if (sc.bad2_pct < best[i]) {
        best[i] = sc.bad2_pct;
        best_name[i] = var.name;
      }
    }
    const double n = static_cast<double>(pairs.size());
    const double sub = subpixel_rms([&](const cv::Mat& l, const cv::Mat& r) {
      stereo::MatcherOptions o = var.options;
      o.num_disparities = 32;
      return stereo::compute_disparity(l, r, o);
    });
    std::printf(" %6.2f %7.2f %8.2f %7.1f %6.3f\n", sum2 / n, sum_unfilled / n, sum_wrong / n,
                sum_ms, sub);
  }
  std::printf("%-20s", "best");
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    std::printf(" %s: %s %.2f;", pairs[i].name.c_str(), best_name[i].c_str(), best[i]);
  }
  std::printf("\n%-20s", "methods.md best");
  for (const Reference& r : kReference) std::printf(" %s: %s;", r.pair, r.best_variant);
  std::printf("\n");

  // Matcher-only timing at 640x480 with 64 disparities: the simulated hazcam pair of example-4
  // (not rectified, so the disparities mean nothing; only the time is of interest).
  const std::string frames = std::string(ROVERKIT_DATA_DIR) + "/datasets/example-4/frames/";
  const cv::Mat left = io::read_image(frames + "000000_left.png");
  const cv::Mat right = io::read_image(frames + "000000_right.png");
  const cv::Ptr<cv::StereoSGBM> sgbm = methods_sgbm(64, left.channels());
  stereo::MatcherOptions o;
  o.num_disparities = 64;
  cv::Mat raw, ours;
  const auto [raw_ms, ours_ms] =
      median_ms([&] { sgbm->compute(left, right, raw); },
                [&] { ours = stereo::compute_disparity(left, right, o); });
  std::printf("\n# 640x480 grey, 64 disparities (example-4 frame 0, unrectified: timing only)\n");
  std::printf("%-10s %8s %8s\n", "matcher", "ms", "ratio");
  std::printf("%-10s %8.1f %8.2f\n", "raw bs5", raw_ms, 1.0);
  std::printf("%-10s %8.1f %8.2f\n", "roverkit", ours_ms, ours_ms / raw_ms);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_stereo_middlebury: error: %s\n", e.what());
  return 1;
}
