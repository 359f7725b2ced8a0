// stereo2range on simulated hazcam pairs with known depth (issue 4): range maps against the
// renderer's ground-truth depth, the error distribution against the predicted sigma, the valid
// density, and the time of the whole path (rectify, match, filter, triangulate, write) beside raw
// OpenCV StereoSGBM on the same rectified pair, single thread, in the same run.
//   bench_stereo_sim [POSES] [flat]  (default 8 poses along the paper-35 route of the default pit;
//                                     `flat`: level ground without rocks, the same texture)
// Environment knobs for experiments (defaults: stereo2range's): MODE (sgbm, sgbm_3way, hh, hh4),
// NUM_DISP, RECT (opencv, generic), SIGMA_D [px], FINEST (texture scale [m]), CLEAN (no noise or
// gain difference), VSYM (1: vertical-symmetric), BAND (1: match_left_band), REFINE (subpixel
// refinement window, 0: off),
// SLANT (0: refinement windows not slanted).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/sim/stereo_renderer.hpp"
#include "roverkit/sim/world.hpp"
#include "roverkit/stereo/stereo_pipeline.hpp"

namespace {

using namespace roverkit;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// 1.4826 x the median absolute deviation from the median: the std of the Gaussian core.
double robust_std(const std::vector<double>& v) {
  const double med = median(v);
  std::vector<double> dev;
  dev.reserve(v.size());
  for (double e : v) dev.push_back(std::abs(e - med));
  return 1.4826 * median(dev);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

/// Bilinear depth at a pixel; NaN where any neighbour is the sky or a depth edge (> 5 %).
double depth_at(const cv::Mat& depth, const Eigen::Vector2d& px) {
  const int u0 = static_cast<int>(std::floor(px.x())), v0 = static_cast<int>(std::floor(px.y()));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= depth.cols || v0 + 1 >= depth.rows) return NAN;
  const double a = px.x() - u0, b = px.y() - v0;
  const double d00 = depth.at<float>(v0, u0), d01 = depth.at<float>(v0, u0 + 1);
  const double d10 = depth.at<float>(v0 + 1, u0), d11 = depth.at<float>(v0 + 1, u0 + 1);
  const double lo = std::min({d00, d01, d10, d11}), hi = std::max({d00, d01, d10, d11});
  if (!std::isfinite(hi) || hi > 1.05 * lo) return NAN;
  return (1 - a) * (1 - b) * d00 + a * (1 - b) * d01 + (1 - a) * b * d10 + a * b * d11;
}

}  // namespace

int main(int argc, char** argv) {
  const int poses = argc > 1 ? std::atoi(argv[1]) : 8;
  const std::string data = ROVERKIT_DATA_DIR;
  sim::WorldConfig wc = sim::read_world_config(data + "/worlds/pit.yaml");
  if (argc > 2 && std::string(argv[2]) == "flat") {
    wc.terrain.rms_height_m = 0.0;
    wc.rocks.density_per_m2 = 0.0;
    wc.objects.clear();
  }
  if (const char* f = std::getenv("FINEST")) wc.texture.finest_scale_m = std::atof(f);
  const sim::World world(wc);
  const camera::StereoRig rig = camera::read_stereo_rig(data + "/rigs/hazcam.yaml");
  sim::RenderOptions ro;
  if (std::getenv("CLEAN")) {
    ro.noise_std_dn = 0.0;
    ro.right_gain = 1.0;
    ro.right_offset_dn = 0.0;
  }
  const sim::StereoRenderer renderer(world, rig, ro);
  stereo::StereoOptions options;  // stereo2range's defaults
  if (const char* nd = std::getenv("NUM_DISP")) options.matcher.num_disparities = std::atoi(nd);
  if (const char* m = std::getenv("RECT")) options.rectification.method = m;
  if (const char* m = std::getenv("MODE")) options.matcher.mode = m;
  if (const char* v = std::getenv("VSYM")) options.matcher.vertical_symmetric = std::atoi(v) != 0;
  if (const char* b = std::getenv("BAND")) options.matcher.match_left_band = std::atoi(b) != 0;
  if (const char* sd = std::getenv("SIGMA_D")) options.range.sigma_disparity_px = std::atof(sd);
  if (const char* w = std::getenv("REFINE")) {  // subpixel refinement with this window (0: off)
    options.refinement.enabled = std::atoi(w) > 0;
    if (options.refinement.enabled) options.refinement.window = std::atoi(w);
  }
  if (const char* sl = std::getenv("SLANT")) options.refinement.slanted = std::atoi(sl) != 0;
  stereo::RectifiedRig built = stereo::build_rectification(rig, options.rectification);
  if (!std::getenv("NUM_DISP")) options.matcher.num_disparities = stereo::ground_num_disparities(built);
  const stereo::StereoPipeline pipeline(std::move(built), options);
  const stereo::RectifiedRig& rect = pipeline.rig();
  std::printf("rig: %s rectification, f %.1f px, baseline %.3f m; matcher %s, block %d, %d disparities; "
              "sigma_d %.2f px, max range %.1f m\n",
              rect.method.c_str(), rect.f_px, rect.baseline_m, options.matcher.mode.c_str(),
              options.matcher.block_size, options.matcher.num_disparities,
              options.range.sigma_disparity_px, options.range.max_range_m);

  std::vector<double> normalised, abs_err, t_path, t_sgbm;
  // Per range bin [0,1), [1,2), ... m: errors and predicted sigmas.
  std::vector<std::vector<double>> bin_err(6), bin_sigma(6);
  // At 0-1 and 1-2 m, per third of the image width (left, centre, right): a bias that changes
  // across the image warps each map, and registration turns that into yaw and sideways errors.
  std::vector<std::vector<double>> third_err[2] = {std::vector<std::vector<double>>(3),
                                                   std::vector<std::vector<double>>(3)};
  // At 0-1, 1-2 and 2-3 m: the left band (u < num_disparities, where SGBM matches only with
  // match_left_band) and the rest of the image.
  std::vector<double> band_err[3], rest_err[3], band_sigma[3], rest_sigma[3];
  std::size_t points = 0, checked = 0, within2 = 0, gross = 0;
  double density_sum = 0.0;
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() / "bench_stereo_sim";
  std::filesystem::create_directories(tmp);
  for (int k = 0; k < poses; ++k) {
    // Along a gentle left-hand arc from the start, like paper-35.
    const double s = 0.35 * k, phi = 0.18 * k;
    Eigen::Isometry3d T_map_rover = Eigen::Isometry3d::Identity();
    T_map_rover.linear() = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T_map_rover.translation() = Eigen::Vector3d(s * std::cos(0.5 * phi), s * std::sin(0.5 * phi),
                                                world.terrain().height(s, 0.0));
    const sim::RenderedPair pair = renderer.render(T_map_rover, 100 + static_cast<std::uint64_t>(k));

    // The whole path, as stereo2range runs it (the PNGs are already decoded: reading is I/O).
    const auto t0 = Clock::now();
    const stereo::StereoResult r = pipeline.process(pair.left.image, pair.right.image, "left", "right");
    io::write_range_map(r.map, (tmp / "map.pcd").string());
    t_path.push_back(ms_since(t0));
    // Raw SGBM alone on the same rectified pair, the same parameters, one thread.
    cv::Mat l, rr;
    stereo::rectify_pair(rect, pair.left.image, pair.right.image, l, rr);
    cv::setNumThreads(1);
    const int bs = options.matcher.block_size;
    cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(
        0, options.matcher.num_disparities, bs, 8 * bs * bs, 32 * bs * bs, 1, 63, 10, 100, 2,
        cv::StereoSGBM::MODE_SGBM);
    cv::Mat raw;
    const auto t1 = Clock::now();
    sgbm->compute(l, rr, raw);
    t_sgbm.push_back(ms_since(t1));

    if (std::getenv("BREAKDOWN")) {
      auto t = Clock::now();
      cv::Mat a, b;
      stereo::rectify_pair(rect, pair.left.image, pair.right.image, a, b);
      const double t_rect = ms_since(t);
      t = Clock::now();
      const cv::Mat d = stereo::compute_disparity(a, b, options.matcher);
      const double t_match = ms_since(t);
      t = Clock::now();
      const RangeMap m = stereo::triangulate_disparity(d, a, rect, options.range);
      const double t_tri = ms_since(t);
      t = Clock::now();
      io::write_range_map(m, (tmp / "map2.pcd").string());
      std::printf("breakdown: rectify %.1f, match %.1f, triangulate %.1f, write %.1f ms (%zu points)\n",
                  t_rect, t_match, t_tri, ms_since(t), m.size());
    }
    // Every point against the true depth along its own viewing ray from the left camera.
    const Eigen::Isometry3d T_cam_rover = rig.left.T_rover_camera.inverse();
    const Eigen::Vector3d c_rect = rect.T_rover_rect.translation();
    std::size_t valid_pixels = static_cast<std::size_t>(cv::countNonZero(rect.valid_left));
    density_sum += static_cast<double>(r.map.size()) / static_cast<double>(valid_pixels);
    points += r.map.size();
    for (std::size_t i = 0; i < r.map.size(); ++i) {
      const Eigen::Vector3d p = r.map.points.col(static_cast<Eigen::Index>(i)).cast<double>();
      const Eigen::Vector3d pc = T_cam_rover * p;
      Eigen::Vector2d px;
      if (!rig.left.model->project(pc, px)) continue;
      const double z_true = depth_at(pair.left.depth, px);
      if (!std::isfinite(z_true)) continue;
      // Range error along the ray; the predicted range sigma is sigma_z * r / z (methods.md §1.5).
      const double range_est = (p - c_rect).norm();
      const double range_true = range_est * z_true / pc.z();
      const double z_rect = (rect.T_rover_rect.inverse() * p).z();
      const double sigma_r = static_cast<double>(r.map.sigma[i]) * range_est / z_rect;
      const double e = range_est - range_true;
      ++checked;
      normalised.push_back(e / sigma_r);
      abs_err.push_back(std::abs(e));
      if (std::abs(e) <= 2.0 * sigma_r) ++within2;
      if (std::abs(e) > 10.0 * sigma_r) ++gross;
      const std::size_t bin = std::min<std::size_t>(5, static_cast<std::size_t>(range_true));
      bin_err[bin].push_back(e);
      bin_sigma[bin].push_back(sigma_r);
      const std::size_t third =
          std::min<std::size_t>(2, static_cast<std::size_t>(3.0 * px.x() / pair.left.depth.cols));
      if (bin <= 1) third_err[bin][third].push_back(e);
      if (bin <= 2) {
        const bool in_band = px.x() < options.matcher.num_disparities;
        (in_band ? band_err : rest_err)[bin].push_back(e);
        (in_band ? band_sigma : rest_sigma)[bin].push_back(sigma_r);
      }
    }
  }
  std::printf("\n%d simulated hazcam pairs (640x480, default pit): %zu points, %zu checked against the "
              "rendered depth\n", poses, points, checked);
  std::printf("  valid density: %.1f %% of the rectified valid pixels\n", 100.0 * density_sum / poses);
  std::printf("  within 2 predicted sigma of the true range: %.1f %%   (target >= 90 %%)\n",
              100.0 * static_cast<double>(within2) / static_cast<double>(checked));
  std::printf("  gross (> 10 sigma): %.2f %%; |error| median %.1f mm, p95 %.1f mm\n",
              100.0 * static_cast<double>(gross) / static_cast<double>(checked),
              1e3 * median(abs_err), 1e3 * percentile(abs_err, 0.95));
  std::printf("\n  range bin | points | error median | robust std (1.4826 MAD) | median sigma | std/sigma\n");
  for (std::size_t b = 0; b < bin_err.size(); ++b) {
    if (bin_err[b].size() < 50) continue;
    const double med = median(bin_err[b]);
    const double rstd = robust_std(bin_err[b]);
    const double ms = median(bin_sigma[b]);
    std::printf("  %zu-%zu m%s | %6zu | %8.1f mm | %8.1f mm | %8.1f mm | %5.2f\n", b, b + 1,
                b == 5 ? "+" : " ", bin_err[b].size(), 1e3 * med, 1e3 * rstd, 1e3 * ms, rstd / ms);
  }
  for (int b = 0; b < 2; ++b) {
    const auto& t = third_err[b];
    std::printf(
        "%s  %d-%d m by image third (left | centre | right): median error %.2f | %.2f | %.2f "
        "mm (%zu | %zu | %zu points)\n",
        b == 0 ? "\n" : "", b, b + 1, 1e3 * median(t[0]), 1e3 * median(t[1]), 1e3 * median(t[2]),
        t[0].size(), t[1].size(), t[2].size());
  }
  std::printf(
      "\n  left band u < %d px | rest of the image: median error, robust std, std / median "
      "sigma, points\n",
      options.matcher.num_disparities);
  for (int b = 0; b < 3; ++b) {
    if (band_err[b].size() < 50 || rest_err[b].size() < 50) continue;
    const double sb = robust_std(band_err[b]), sr = robust_std(rest_err[b]);
    std::printf("  %d-%d m: %.2f mm, %.1f mm, %.2f, %zu | %.2f mm, %.1f mm, %.2f, %zu\n", b, b + 1,
                1e3 * median(band_err[b]), 1e3 * sb, sb / median(band_sigma[b]), band_err[b].size(),
                1e3 * median(rest_err[b]), 1e3 * sr, sr / median(rest_sigma[b]),
                rest_err[b].size());
  }
  const double path = median(t_path), raw = median(t_sgbm);
  std::printf("\n  time per pair (median of %d), one thread: whole path %.1f ms, raw SGBM %.1f ms, "
              "ratio %.2f   (target <= 1.3)\n", poses, path, raw, path / raw);
  return 0;
}
