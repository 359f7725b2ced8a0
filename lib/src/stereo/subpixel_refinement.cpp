// Gauss-Newton subpixel refinement of SGBM disparities (methods.md §1.4).
#include "roverkit/stereo/subpixel_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "roverkit/core/error.hpp"

namespace roverkit::stereo {
namespace {

cv::Mat grey_float(const cv::Mat& image) {
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  cv::Mat out;
  grey.convertTo(out, CV_32F);
  return out;
}

}  // namespace

void RefinementOptions::check() const {
  if (!(window >= 3 && window <= 31 && window % 2 == 1))
    throw InputError("window must be odd and in [3, 31] px");
  if (!(iterations >= 1 && iterations <= 20)) throw InputError("iterations must be in [1, 20]");
  if (!(max_change_px > 0.0) || !std::isfinite(max_change_px))
    throw InputError("max_change_px must be > 0 and finite");
}

cv::Mat refine_disparity(const cv::Mat& disparity, const cv::Mat& left_rect,
                         const cv::Mat& right_rect, const RefinementOptions& options) {
  options.check();
  ROVERKIT_ASSERT(disparity.type() == CV_32FC1, "disparity must be CV_32FC1");
  ROVERKIT_ASSERT(left_rect.size() == disparity.size() && right_rect.size() == disparity.size(),
                  "disparity and images differ in size");
  const cv::Mat L = grey_float(left_rect), R = grey_float(right_rect);
  // d R / dx, central differences along the rectified rows.
  cv::Mat Rx(R.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < R.rows; ++y) {
    const float* r = R.ptr<float>(y);
    float* g = Rx.ptr<float>(y);
    for (int x = 1; x + 1 < R.cols; ++x) g[x] = 0.5f * (r[x + 1] - r[x - 1]);
  }
  cv::Mat out = disparity.clone();
  const int h = options.window / 2;
  const double n = static_cast<double>(options.window * options.window);
  std::vector<double> lz(
      static_cast<std::size_t>(options.window * options.window));  // left, zero-mean
  for (int v = h; v + h < disparity.rows; ++v) {
    for (int u = h; u + h < disparity.cols; ++u) {
      const double d0 = static_cast<double>(disparity.at<float>(v, u));
      if (!std::isfinite(d0)) continue;
      // The window's slant: disparity d(u + i, v + j) = d + gx i + gy j.
      double gx = 0.0, gy = 0.0;
      if (options.slanted) {
        // Across the window's own extent: SGBM's disparities are too noisy and too quantised for
        // a slope between neighbours (a start off by 0.3 px every few pixels: 0.12 px after
        // refinement with neighbour slopes, 0.05 without).
        const double up = static_cast<double>(disparity.at<float>(v - h, u));
        const double down = static_cast<double>(disparity.at<float>(v + h, u));
        const double left = static_cast<double>(disparity.at<float>(v, u - h));
        const double right = static_cast<double>(disparity.at<float>(v, u + h));
        if (std::isfinite(up) && std::isfinite(down)) gy = (down - up) / (2.0 * h);
        if (std::isfinite(left) && std::isfinite(right)) gx = (right - left) / (2.0 * h);
        if (std::abs(gx) > 1.0) gx = 0.0;  // a depth edge, not a slope
        if (std::abs(gy) > 1.0) gy = 0.0;
      }
      // The left window, zero-mean, once.
      double ml = 0.0;
      std::size_t k = 0;
      for (int j = -h; j <= h; ++j) {
        const float* lrow = L.ptr<float>(v + j);
        for (int i = -h; i <= h; ++i) {
          lz[k] = static_cast<double>(lrow[u + i]);
          ml += lz[k++];
        }
      }
      ml /= n;
      for (double& l : lz) l -= ml;
      const double dx = 1.0 - gx;  // x advances by this per window column
      double d = d0;
      bool ok = true;
      for (int it = 0; it < options.iterations && ok; ++it) {
        // One pass: with r the right window at d and g its x-derivative, the zero-mean SSD's
        // gradient is sum (lz - (r - mean r)) (g - mean g) = sum lz g - (sum r g - n mean r mean g)
        // (sum lz = 0), and its Gauss-Newton curvature sum g^2 - n mean g^2.
        double sr = 0.0, sg = 0.0, slg = 0.0, srg = 0.0, sgg = 0.0;
        k = 0;
        for (int j = -h; j <= h; ++j) {
          const double x_row = u - d - gy * j;  // x = u + i - (d + gx i + gy j) at i = 0
          // The row's first and last samples inside the image, so none of its taps checks.
          if (!(std::min(x_row - h * dx, x_row + h * dx) >= 1.0 &&
                std::max(x_row - h * dx, x_row + h * dx) < R.cols - 2.0)) {
            ok = false;
            break;
          }
          const float* rrow = R.ptr<float>(v + j);
          const float* grow = Rx.ptr<float>(v + j);
          for (int i = -h; i <= h; ++i, ++k) {
            const double x = x_row + i * dx;
            const int x0 = static_cast<int>(x);  // x >= 1: truncation is the floor
            const float f = static_cast<float>(x - x0);
            const float r = rrow[x0] + f * (rrow[x0 + 1] - rrow[x0]);
            const float g = grow[x0] + f * (grow[x0 + 1] - grow[x0]);
            sr += static_cast<double>(r);
            sg += static_cast<double>(g);
            slg += lz[k] * static_cast<double>(g);
            srg += static_cast<double>(r * g);
            sgg += static_cast<double>(g * g);
          }
        }
        if (!ok) break;
        const double num = slg - (srg - sr * sg / n);  // d e / d d = +g
        const double den = sgg - sg * sg / n;
        if (!(den > 1e-6 * n)) {  // no texture along the row: nothing to refine on
          ok = false;
          break;
        }
        const double step = std::max(-0.5, std::min(0.5, -num / den));
        d += step;
        if (std::abs(step) < 0.005) break;
      }
      if (ok && std::abs(d - d0) < options.max_change_px)
        out.at<float>(v, u) = static_cast<float>(d);
    }
  }
  return out;
}

}  // namespace roverkit::stereo
