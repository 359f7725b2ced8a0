#include "roverkit/evaluation/trajectory_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "roverkit/core/error.hpp"
#include "roverkit/io/image_io.hpp"

namespace roverkit::evaluation {

namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kRef(60, 60, 60), kEst(200, 90, 20),
    kErr(40, 40, 200);

// A "nice" tick step (1, 2 or 5 times a power of ten) for a span.
double tick_step(double span) {
  if (!(span > 0)) return 1.0;
  const double raw = span / 6.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

// Maps data coordinates into a pixel rectangle, optionally with equal axis scales.
struct Axes {
  cv::Rect box;
  double x0, x1, y0, y1;
  cv::Point to_px(double x, double y) const {
    const double u = box.x + (x - x0) / (x1 - x0) * box.width;
    const double v = box.y + box.height - (y - y0) / (y1 - y0) * box.height;
    return {static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v))};
  }
};

Axes make_axes(cv::Rect box, double x0, double x1, double y0, double y1, bool equal) {
  if (!(x1 > x0)) { x0 -= 0.5; x1 += 0.5; }
  if (!(y1 > y0)) { y0 -= 0.5; y1 += 0.5; }
  const double mx = 0.05 * (x1 - x0), my = 0.05 * (y1 - y0);
  x0 -= mx; x1 += mx; y0 -= my; y1 += my;
  if (equal) {
    const double sx = (x1 - x0) / box.width, sy = (y1 - y0) / box.height;
    if (sx > sy) {
      const double c = 0.5 * (y0 + y1), h = 0.5 * sx * box.height;
      y0 = c - h; y1 = c + h;
    } else {
      const double c = 0.5 * (x0 + x1), w = 0.5 * sy * box.width;
      x0 = c - w; x1 = c + w;
    }
  }
  return {box, x0, x1, y0, y1};
}

void draw_frame(cv::Mat& img, const Axes& a, const std::string& xlabel, const std::string& ylabel,
                const std::string& title) {
  const double sx = tick_step(a.x1 - a.x0), sy = tick_step(a.y1 - a.y0);
  for (double x = std::ceil(a.x0 / sx) * sx; x <= a.x1; x += sx) {
    const cv::Point p = a.to_px(x, a.y0);
    cv::line(img, {p.x, a.box.y}, {p.x, a.box.y + a.box.height}, kGrey, 1);
    cv::putText(img, label(x), {p.x - 12, a.box.y + a.box.height + 18}, cv::FONT_HERSHEY_SIMPLEX,
                0.4, kBlack, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(a.y0 / sy) * sy; y <= a.y1; y += sy) {
    const cv::Point p = a.to_px(a.x0, y);
    cv::line(img, {a.box.x, p.y}, {a.box.x + a.box.width, p.y}, kGrey, 1);
    cv::putText(img, label(y), {a.box.x - 50, p.y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kBlack, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, a.box, kBlack, 1);
  cv::putText(img, xlabel, {a.box.x + a.box.width / 2 - 20, a.box.y + a.box.height + 40},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, kBlack, 1, cv::LINE_AA);
  cv::putText(img, ylabel, {a.box.x - 55, a.box.y - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kBlack, 1,
              cv::LINE_AA);
  cv::putText(img, title, {a.box.x, a.box.y - 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, kBlack, 1,
              cv::LINE_AA);
}

void polyline(cv::Mat& img, const Axes& a, const std::vector<double>& xs,
              const std::vector<double>& ys, const cv::Scalar& colour, int thickness) {
  std::vector<cv::Point> pts;
  pts.reserve(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) pts.push_back(a.to_px(xs[i], ys[i]));
  if (pts.size() >= 2) cv::polylines(img, pts, false, colour, thickness, cv::LINE_AA);
}

}  // namespace

void write_trajectory_plot(const EvaluationReport& r, const PlotOptions& opt,
                           const std::string& path) {
  int ax = 0, ay = 1;
  if (opt.plane == "xy") { ax = 0; ay = 1; }
  else if (opt.plane == "xz") { ax = 0; ay = 2; }
  else if (opt.plane == "yz") { ax = 1; ay = 2; }
  else throw UsageError("unknown plot plane '" + opt.plane + "' (xy, xz, yz)");
  if (opt.width_px < 400 || opt.height_px < 300) throw UsageError("plot is too small");
  cv::Mat img(opt.height_px, opt.width_px, CV_8UC3, cv::Scalar(255, 255, 255));

  const auto n = static_cast<std::size_t>(r.ref_positions.cols());
  std::vector<double> rx(n), ry(n), ex(n), ey(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<Eigen::Index>(i);
    rx[i] = r.ref_positions(ax, c);
    ry[i] = r.ref_positions(ay, c);
    ex[i] = r.est_positions(ax, c);
    ey[i] = r.est_positions(ay, c);
  }
  const auto mm = [](const std::vector<double>& a, const std::vector<double>& b, double& lo, double& hi) {
    lo = std::min(*std::min_element(a.begin(), a.end()), *std::min_element(b.begin(), b.end()));
    hi = std::max(*std::max_element(a.begin(), a.end()), *std::max_element(b.begin(), b.end()));
  };
  double x0, x1, y0, y1;
  mm(rx, ex, x0, x1);
  mm(ry, ey, y0, y1);
  const int half = opt.width_px / 2;
  const cv::Rect left_box(80, 70, half - 120, opt.height_px - 140);
  const Axes top = make_axes(left_box, x0, x1, y0, y1, true);
  const std::string axes_name = std::string(1, "xyz"[ax]) + " [m]";
  draw_frame(img, top, axes_name, std::string(1, "xyz"[ay]) + " [m]",
             opt.title.empty() ? "paths, top view" : opt.title);
  polyline(img, top, rx, ry, kRef, 2);
  polyline(img, top, ex, ey, kEst, 2);
  cv::circle(img, top.to_px(rx.front(), ry.front()), 5, kBlack, 2, cv::LINE_AA);
  cv::putText(img, "reference", {left_box.x + 10, left_box.y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              kRef, 1, cv::LINE_AA);
  cv::putText(img, "estimate (aligned)", {left_box.x + 10, left_box.y + 40},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, kEst, 1, cv::LINE_AA);

  const cv::Rect right_box(half + 80, 70, half - 120, opt.height_px - 140);
  const double t0 = r.stamps.front(), t1 = r.stamps.back();
  const double emax = *std::max_element(r.errors_m.begin(), r.errors_m.end());
  Axes err = make_axes(right_box, t0, t1, 0.0, emax > 0 ? emax : 1.0, false);
  err.y0 = 0.0;
  char title[128];
  std::snprintf(title, sizeof title, "position error: rmse %.4g m, max %.4g m", r.ate.rmse, emax);
  draw_frame(img, err, "timestamp", "error [m]", title);
  polyline(img, err, r.stamps, r.errors_m, kErr, 2);

  io::write_png(img, path);
}

}  // namespace roverkit::evaluation
