#include "roverkit/evaluation/disparity_metrics.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "roverkit/core/error.hpp"
#include "roverkit/io/image_io.hpp"

namespace roverkit::evaluation {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct PairFiles {
  const char* name;
  const char* left;
  const char* right;
  const char* gt;
  const char* gt_right;  // "" when the pair has none
  const char* mask;      // "" when the mask is derived from the GT
  double scale;          // disparity = value / scale
  int border_px;         // ignored frame around the image
  int num_disparities;   // methods.md §1.6 set-up
};

// shared/data/middlebury/README.md; methods.md §1.6.
const PairFiles kPairs[] = {
    {"tsukuba", "scene1.row3.col3.ppm", "scene1.row3.col4.ppm", "truedisp.row3.col3.pgm", "", "",
     16.0, 18, 16},
    {"venus", "im2.ppm", "im6.ppm", "disp2.pgm", "disp6.pgm", "", 8.0, 0, 32},
    {"teddy", "im2.ppm", "im6.ppm", "disp2.pgm", "disp6.pgm", "", 4.0, 0, 64},
    {"cones", "im2.png", "im6.png", "disp2.png", "disp6.png", "nonocc_mask_2b-t.png", 4.0, 0, 64},
};

cv::Mat read_gt(const std::string& path, double scale) {
  const cv::Mat raw = io::read_image(path);
  if (raw.type() != CV_8UC1) throw InputError("ground truth must be 8-bit grey", path);
  cv::Mat gt(raw.size(), CV_32FC1);
  for (int v = 0; v < raw.rows; ++v) {
    const unsigned char* r = raw.ptr<unsigned char>(v);
    float* g = gt.ptr<float>(v);
    for (int u = 0; u < raw.cols; ++u) {
      g[u] = r[u] == 0 ? kInf : static_cast<float>(r[u] / scale);
    }
  }
  return gt;
}

void check_same(const cv::Mat& a, const cv::Mat& b, const char* what_a, const char* what_b) {
  if (a.size() != b.size()) {
    throw InputError(std::string(what_a) + " and " + what_b + " differ in size (" +
                     std::to_string(a.cols) + "x" + std::to_string(a.rows) + " vs " +
                     std::to_string(b.cols) + "x" + std::to_string(b.rows) + ")");
  }
}

void check_disparity(const cv::Mat& d, const char* what) {
  if (d.empty() || d.type() != CV_32FC1) {
    throw InputError(std::string(what) + " must be a non-empty CV_32FC1 disparity map");
  }
}

void check_mask(const cv::Mat& m) {
  if (m.empty() || m.type() != CV_8UC1) throw InputError("the score mask must be CV_8UC1");
}

}  // namespace

const std::vector<std::string>& middlebury_pair_names() {
  static const std::vector<std::string> names = {"tsukuba", "venus", "teddy", "cones"};
  return names;
}

cv::Mat gt_nonoccluded_mask(const cv::Mat& gt, const cv::Mat& gt_right, double lr_tol_px) {
  check_disparity(gt, "the left ground truth");
  if (!gt_right.empty()) {
    check_disparity(gt_right, "the right ground truth");
    check_same(gt, gt_right, "the left ground truth", "the right ground truth");
  }
  if (!(lr_tol_px >= 0.0)) throw InputError("lr_tol_px must be >= 0");
  cv::Mat mask(gt.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < gt.rows; ++v) {
    const float* g = gt.ptr<float>(v);
    unsigned char* m = mask.ptr<unsigned char>(v);
    // Z-buffer along the row, scanned right to left: `nearest` is the smallest right-image
    // position u' - d(u') of any known pixel u' > u. A pixel further right that lands on or left
    // of u's position is nearer (its disparity is larger by more than u' - u) and hides u.
    double nearest = std::numeric_limits<double>::infinity();
    for (int u = gt.cols - 1; u >= 0; --u) {
      if (!std::isfinite(g[u])) continue;
      const double x = u - static_cast<double>(g[u]);
      const bool visible = x >= -0.5 && x < nearest;
      nearest = std::min(nearest, x);
      if (!visible) continue;
      if (!gt_right.empty()) {
        const int ur = static_cast<int>(std::lround(x));
        if (ur < 0 || ur >= gt.cols) continue;
        const float dr = gt_right.ptr<float>(v)[ur];
        if (!(std::abs(static_cast<double>(g[u]) - static_cast<double>(dr)) <= lr_tol_px)) continue;
      }
      m[u] = 255;
    }
  }
  return mask;
}

StereoBenchmarkPair load_middlebury_pair(const std::string& root, const std::string& name) {
  const PairFiles* f = nullptr;
  for (const PairFiles& p : kPairs)
    if (name == p.name) f = &p;
  if (!f) throw InputError("unknown Middlebury pair '" + name + "' (tsukuba, venus, teddy, cones)");
  const std::string dir = root + "/" + f->name + "/";
  StereoBenchmarkPair p;
  p.name = f->name;
  p.num_disparities = f->num_disparities;
  p.left = io::read_image(dir + f->left);
  p.right = io::read_image(dir + f->right);
  if (p.left.type() != CV_8UC3 || p.right.type() != CV_8UC3) {
    throw InputError("Middlebury images must be 8-bit colour", dir + f->left);
  }
  check_same(p.left, p.right, "the left image", "the right image");
  p.gt = read_gt(dir + f->gt, f->scale);
  check_same(p.left, p.gt, "the left image", "the ground truth");
  if (*f->gt_right) {
    p.gt_right = read_gt(dir + f->gt_right, f->scale);
    check_same(p.gt, p.gt_right, "the left ground truth", "the right ground truth");
  }
  if (*f->mask) {
    const cv::Mat file_mask = io::read_image(dir + f->mask);
    if (file_mask.depth() != CV_8U) throw InputError("mask must be 8-bit", dir + f->mask);
    check_same(p.gt, file_mask, "the ground truth", "the mask");
    cv::Mat m0;
    cv::extractChannel(file_mask, m0, 0);
    p.noc = cv::Mat(p.gt.size(), CV_8UC1, cv::Scalar(0));
    for (int v = 0; v < p.gt.rows; ++v)
      for (int u = 0; u < p.gt.cols; ++u)
        if (m0.at<unsigned char>(v, u) == 255 && std::isfinite(p.gt.at<float>(v, u)))
          p.noc.at<unsigned char>(v, u) = 255;
  } else {
    p.noc = gt_nonoccluded_mask(p.gt, p.gt_right, 1.0);
  }
  if (f->border_px > 0) {
    const int b = f->border_px;
    cv::Mat inner(p.noc.size(), CV_8UC1, cv::Scalar(0));
    inner(cv::Rect(b, b, p.noc.cols - 2 * b, p.noc.rows - 2 * b)).setTo(255);
    cv::bitwise_and(p.noc, inner, p.noc);
  }
  return p;
}

cv::Mat fill_invalid_background(const cv::Mat& disparity) {
  check_disparity(disparity, "the disparity");
  cv::Mat out = disparity.clone();
  for (int v = 0; v < out.rows; ++v) {
    float* d = out.ptr<float>(v);
    int last_valid = -1;  // column of the last valid pixel seen
    for (int u = 0; u <= out.cols; ++u) {
      if (u < out.cols && !std::isfinite(d[u])) continue;
      // [last_valid + 1, u) is a run of invalid pixels (possibly empty).
      if (u - last_valid > 1) {
        float fill = kInf;
        if (last_valid >= 0) fill = d[last_valid];
        if (u < out.cols) fill = std::min(fill, d[u]);
        for (int k = last_valid + 1; k < u; ++k) d[k] = fill;
      }
      last_valid = u;
    }
  }
  return out;
}

double bad_pixel_percent(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask,
                         double k_px) {
  check_disparity(disparity, "the disparity");
  check_disparity(gt, "the ground truth");
  check_mask(mask);
  check_same(disparity, gt, "the disparity", "the ground truth");
  check_same(gt, mask, "the ground truth", "the mask");
  std::size_t scored = 0, bad = 0;
  for (int v = 0; v < gt.rows; ++v) {
    const float* d = disparity.ptr<float>(v);
    const float* g = gt.ptr<float>(v);
    const unsigned char* m = mask.ptr<unsigned char>(v);
    for (int u = 0; u < gt.cols; ++u) {
      if (!m[u]) continue;
      ++scored;
      // NaN or inf fails the comparison and counts as bad.
      if (!(std::abs(static_cast<double>(d[u]) - static_cast<double>(g[u])) <= k_px)) ++bad;
    }
  }
  return scored ? 100.0 * static_cast<double>(bad) / static_cast<double>(scored)
                : std::numeric_limits<double>::quiet_NaN();
}

DisparityScore score_disparity(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask) {
  DisparityScore s;
  s.bad1_unfilled_pct = bad_pixel_percent(disparity, gt, mask, 1.0);  // checks the inputs
  s.bad2_unfilled_pct = bad_pixel_percent(disparity, gt, mask, 2.0);
  const cv::Mat filled = fill_invalid_background(disparity);
  s.bad1_pct = bad_pixel_percent(filled, gt, mask, 1.0);
  s.bad2_pct = bad_pixel_percent(filled, gt, mask, 2.0);
  std::size_t invalid = 0;
  for (int v = 0; v < gt.rows; ++v) {
    const float* d = disparity.ptr<float>(v);
    const unsigned char* m = mask.ptr<unsigned char>(v);
    for (int u = 0; u < gt.cols; ++u) {
      if (!m[u]) continue;
      ++s.pixels;
      if (!std::isfinite(d[u])) ++invalid;
    }
  }
  s.invalid_pct = s.pixels ? 100.0 * static_cast<double>(invalid) / static_cast<double>(s.pixels)
                           : std::numeric_limits<double>::quiet_NaN();
  return s;
}

}  // namespace roverkit::evaluation
