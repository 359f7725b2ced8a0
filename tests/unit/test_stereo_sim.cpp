// The range sigma model on a simulated hazcam pair with known depth (methods.md §1.5-1.6): range
// errors against the renderer's ground truth are of the size the per-point sigma predicts. The
// full statistics over more poses are in tests/bench/bench_stereo_sim.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/sim/stereo_renderer.hpp"
#include "roverkit/sim/world.hpp"
#include "roverkit/sim/world_config.hpp"
#include "roverkit/stereo/stereo_pipeline.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::stereo {
namespace {

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(StereoSigma, SimulatedRangeErrorsMatchThePredictedSigma) {
  const std::string data = ROVERKIT_DATA_DIR;
  const sim::World world = sim::World::from_file(data + "/worlds/pit.yaml");
  const camera::StereoRig rig = camera::read_stereo_rig(data + "/rigs/hazcam.yaml");
  const sim::StereoRenderer renderer(world, rig, sim::RenderOptions{});
  StereoOptions options;
  RectifiedRig rect = build_rectification(rig, options.rectification);
  options.matcher.num_disparities = ground_num_disparities(rect);
  EXPECT_GE(options.matcher.num_disparities, 160);  // the hazcam sees the ground at 0.15 m
  const StereoPipeline pipeline(std::move(rect), options);
  const sim::RenderedPair pair = renderer.render(Eigen::Isometry3d::Identity(), 42);
  const StereoResult r = pipeline.process(pair.left.image, pair.right.image, "left", "right");
  ASSERT_GT(r.map.size(), 50000u);

  const Eigen::Isometry3d T_cam_rover = rig.left.T_rover_camera.inverse();
  const Eigen::Isometry3d T_rect_rover = pipeline.rig().T_rover_rect.inverse();
  std::size_t checked = 0, within2 = 0;
  std::vector<double> near_norm;  // error / sigma, true range under 1 m
  for (std::size_t i = 0; i < r.map.size(); ++i) {
    const Eigen::Vector3d p = r.map.points.col(static_cast<Eigen::Index>(i)).cast<double>();
    const Eigen::Vector3d pc = T_cam_rover * p;
    Eigen::Vector2d px;
    if (!rig.left.model->project(pc, px)) continue;
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    if (u < 1 || v < 1 || u >= pair.left.depth.cols - 1 || v >= pair.left.depth.rows - 1) continue;
    // Nearest-pixel truth, away from depth edges.
    const double z0 = pair.left.depth.at<float>(v, u);
    const double z1 = pair.left.depth.at<float>(v, u + 1), z2 = pair.left.depth.at<float>(v + 1, u);
    if (!std::isfinite(z0) || std::abs(z1 - z0) > 0.05 * z0 || std::abs(z2 - z0) > 0.05 * z0) continue;
    // The truth on this point's own ray: scale by the depth ratio at the (rounded) pixel, which
    // holds to first order; the pixel rounding adds at most a depth gradient's half pixel.
    const Eigen::Vector3d ray = rig.left.model->ray(Eigen::Vector2d(u, v));
    const double z_true = z0;
    const double range_est = pc.norm(), range_true = z_true / ray.z();
    const double sigma_r = static_cast<double>(r.map.sigma[i]) * range_est / (T_rect_rover * p).z();
    // Skip where rounding to the pixel moves the truth by more than sigma (steep depth gradient).
    const double gradient = std::max(std::abs(z1 - z0), std::abs(z2 - z0)) / ray.z();
    if (0.5 * gradient > sigma_r) continue;
    const double e = range_est - range_true;
    ++checked;
    if (std::abs(e) <= 2.0 * sigma_r + 0.5 * gradient) ++within2;
    if (range_true < 1.0) near_norm.push_back(std::abs(e) / sigma_r);
  }
  ASSERT_GT(checked, 20000u);
  const double share = static_cast<double>(within2) / static_cast<double>(checked);
  EXPECT_GT(share, 0.85) << "share of points within 2 predicted sigma";
  // Near the rover (most points) the robust spread of error / sigma is near 1 (|e| median of a
  // unit Gaussian is 0.674).
  ASSERT_GT(near_norm.size(), 10000u);
  const double med = median(near_norm);
  EXPECT_GT(med, 0.674 * 0.5);
  EXPECT_LT(med, 0.674 * 1.6);
  RecordProperty("within_2_sigma", std::to_string(share));
  RecordProperty("near_median_abs_error_over_sigma", std::to_string(med));
}

// SGBM's top-down paths bias the ground's disparity (MatcherOptions::vertical_symmetric): on
// the pit made level (no relief, rocks or objects: the ground a plane slanted in v), the median
// depth error of the points 1-2 m away, signed, falls with the upside-down second pass.
TEST(StereoSigma, VerticalSymmetricMatchingRemovesTheGroundBias) {
  const std::string data = ROVERKIT_DATA_DIR;
  sim::WorldConfig wc = sim::read_world_config(data + "/worlds/pit.yaml");
  wc.terrain.rms_height_m = 0.0;
  wc.rocks.density_per_m2 = 0.0;
  wc.objects.clear();
  const sim::World world(wc);
  const camera::StereoRig rig = camera::read_stereo_rig(data + "/rigs/hazcam.yaml");
  const sim::StereoRenderer renderer(world, rig, sim::RenderOptions{});
  const sim::RenderedPair pair = renderer.render(Eigen::Isometry3d::Identity(), 42);
  const Eigen::Isometry3d T_cam_rover = rig.left.T_rover_camera.inverse();
  const auto median_far_error = [&](bool symmetric, std::size_t& n) {
    StereoOptions options;
    options.matcher.vertical_symmetric = symmetric;
    RectifiedRig rect = build_rectification(rig, options.rectification);
    options.matcher.num_disparities = ground_num_disparities(rect);
    const StereoPipeline pipeline(std::move(rect), options);
    const StereoResult r = pipeline.process(pair.left.image, pair.right.image, "left", "right");
    std::vector<double> err;
    for (std::size_t i = 0; i < r.map.size(); ++i) {
      const Eigen::Vector3d pc =
          T_cam_rover * r.map.points.col(static_cast<Eigen::Index>(i)).cast<double>();
      Eigen::Vector2d px;
      if (!rig.left.model->project(pc, px)) continue;
      // Bilinear truth: on a plane, depth is smooth in the pixel.
      const int u = static_cast<int>(std::floor(px.x())), v = static_cast<int>(std::floor(px.y()));
      if (u < 0 || v < 0 || u + 1 >= pair.left.depth.cols || v + 1 >= pair.left.depth.rows)
        continue;
      const double a = px.x() - u, b = px.y() - v;
      const auto z = [&](int vv, int uu) {
        return static_cast<double>(pair.left.depth.at<float>(vv, uu));
      };
      const double z_true = (1 - b) * ((1 - a) * z(v, u) + a * z(v, u + 1)) +
                            b * ((1 - a) * z(v + 1, u) + a * z(v + 1, u + 1));
      if (!std::isfinite(z_true) || z_true < 1.0 || z_true >= 2.0) continue;
      err.push_back(pc.z() - z_true);  // depth error at the pixel [m]
    }
    n = err.size();
    return median(err);
  };
  std::size_t n_plain = 0, n_sym = 0;
  const double plain = median_far_error(false, n_plain), sym = median_far_error(true, n_sym);
  ASSERT_GT(n_plain, 3000u);
  ASSERT_GT(n_sym, 3000u);
  std::printf(
      "[ info ] depth error 1-2 m, median: sgbm_3way %.1f mm (%zu points), vertical-symmetric "
      "%.1f mm (%zu points)\n",
      1e3 * plain, n_plain, 1e3 * sym, n_sym);
  EXPECT_LT(std::abs(sym), 0.005);
  EXPECT_LT(std::abs(sym), 0.5 * std::abs(plain));
}

}  // namespace
}  // namespace roverkit::stereo
