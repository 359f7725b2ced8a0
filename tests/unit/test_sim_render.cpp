// The stereo renderer against geometry it must reproduce: known 3D points land on the pixels the
// rig's camera model predicts, the rendered depth equals the analytic ray-plane intersection, and
// the noise, gain and determinism behave as configured.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/sim/stereo_renderer.hpp"
#include "roverkit/sim/triangle_mesh.hpp"
#include "roverkit/sim/world.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::sim {
namespace {

camera::StereoRig hazcam() {
  return camera::read_stereo_rig(std::string(ROVERKIT_DATA_DIR) + "/rigs/hazcam.yaml");
}

/// Level (or tilted) bare ground: no relief, no rocks, no soil, uniform albedo.
WorldConfig plain_world(double albedo, double slope_dzdx = 0.0) {
  WorldConfig c;
  c.terrain.size_m = 12.0;
  c.terrain.rms_height_m = 0.0;
  c.terrain.slope_dzdx = slope_dzdx;
  c.rocks.density_per_m2 = 0.0;
  c.soil.patches = 0;
  c.texture.base_albedo = albedo;
  c.texture.contrast = 0.0;
  c.sun.enabled = false;
  return c;
}

RenderOptions exact_options() {
  RenderOptions o;
  o.noise_std_dn = 0.0;
  o.right_gain = 1.0;
  o.right_offset_dn = 0.0;
  o.sky_level = 0.0;
  o.shadows = false;
  return o;
}

TEST(Render, KnownPointsLandOnThePixelsTheModelPredicts) {
  // Small bright plates facing the camera on black ground under a black sky: the centroid of each
  // plate's image is where the camera model projects the plate's centre.
  World world(plain_world(0.0));
  const camera::StereoRig rig = hazcam();
  const Eigen::Isometry3d T_map_rover = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d T_map_cam = T_map_rover * rig.left.T_rover_camera;
  // Plate centres in the left camera frame (m), all above the ground (the optical axis meets it
  // 0.35 m out): the image centre, and out towards the strongly distorted wide-angle edges.
  const std::vector<Eigen::Vector3d> centres = {
      {0.0, 0.0, 0.25}, {0.3, -0.1, 0.3}, {-0.3, -0.2, 0.3}, {0.5, -0.5, 0.6}, {-0.7, -0.4, 0.5}};
  double worst_px = 0.0;
  for (const Eigen::Vector3d& p_cam : centres) {
    Eigen::Vector2d predicted;
    ASSERT_TRUE(rig.left.model->project(p_cam, predicted));
    ASSERT_TRUE(rig.left.model->in_image(predicted));
    // A 24 mm square plate, 1 mm thick, perpendicular to the line of sight.
    Eigen::Isometry3d T_cam_plate = Eigen::Isometry3d::Identity();
    T_cam_plate.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), p_cam.normalized())
                               .toRotationMatrix();
    T_cam_plate.translation() = p_cam;
    World w = world;
    w.add_object("plate", make_box(Eigen::Vector3d(0.024, 0.024, 0.001), 1.0f), T_map_cam * T_cam_plate);
    RenderOptions o = exact_options();
    o.ambient = 1.0;
    const StereoRenderer renderer(w, rig, o);
    const RenderedView view = renderer.render_view(RigSide::kLeft, T_map_rover, 1);
    // Centroid of the plate's pixels, found by depth (only the plate is nearer than 3 m here
    // where the ground is black; use brightness for the weights).
    double su = 0.0, sv = 0.0, sw = 0.0;
    for (int v = 0; v < view.image.rows; ++v) {
      for (int u = 0; u < view.image.cols; ++u) {
        const double w_px = view.image.at<std::uint8_t>(v, u);
        su += w_px * u;
        sv += w_px * v;
        sw += w_px;
      }
    }
    ASSERT_GT(sw, 0.0) << "plate not visible at " << p_cam.transpose();
    const Eigen::Vector2d centroid(su / sw, sv / sw);
    worst_px = std::max(worst_px, (centroid - predicted).norm());
    // Exactly the pixels whose model ray meets the plate's front face are the plate's: the
    // centroid above is limited by pixel quantisation (a plate near the wide-angle edge covers a
    // few pixels), this is not. Rays within 0.1 mm of the square's edge may go either way.
    const Eigen::Isometry3d T_plate_cam = T_cam_plate.inverse();
    int plate_pixels = 0, mismatches = 0;
    for (int v = 0; v < view.image.rows; ++v) {
      for (int u = 0; u < view.image.cols; ++u) {
        const Eigen::Vector3d ray = rig.left.model->ray(Eigen::Vector2d(u, v));
        const Eigen::Vector3d origin_p = T_plate_cam.translation();
        const Eigen::Vector3d d = T_plate_cam.linear() * ray;
        if (!(d.z() > 0.0)) continue;
        const double t = (-0.0005 - origin_p.z()) / d.z();  // front face z = -0.5 mm, facing the camera
        const Eigen::Vector3d q = origin_p + t * d;
        const double margin = 0.012 - std::max(std::abs(q.x()), std::abs(q.y()));
        const bool hits = margin > 0.0;
        const bool rendered = view.image.at<std::uint8_t>(v, u) > 0 &&
                              std::abs(static_cast<double>(view.depth.at<float>(v, u)) - t * ray.z()) < 1e-4;
        plate_pixels += hits ? 1 : 0;
        if (hits != rendered && std::abs(margin) > 1e-4) ++mismatches;
      }
    }
    EXPECT_GT(plate_pixels, 3);
    EXPECT_EQ(mismatches, 0) << "plate at " << p_cam.transpose();
    EXPECT_LT((centroid - predicted).norm(), 0.5)
        << "plate at " << p_cam.transpose() << ": centroid " << centroid.transpose()
        << ", model " << predicted.transpose();
  }
  RecordProperty("worst_centroid_error_px", std::to_string(worst_px));
}

TEST(Render, DepthEqualsTheAnalyticRayPlaneIntersection) {
  for (const double slope : {0.0, 0.1}) {
    World world(plain_world(0.3, slope));
    const camera::StereoRig rig = hazcam();
    const StereoRenderer renderer(world, rig, exact_options());
    Eigen::Isometry3d T_map_rover = Eigen::Isometry3d::Identity();
    T_map_rover.translation() = Eigen::Vector3d(0.3, -0.2, 0.0);
    for (const RigSide side : {RigSide::kLeft, RigSide::kRight}) {
      const camera::RigCamera& cam = side == RigSide::kLeft ? rig.left : rig.right;
      const RenderedView view = renderer.render_view(side, T_map_rover, 3);
      const Eigen::Isometry3d T_map_cam = T_map_rover * cam.T_rover_camera;
      // The plane z = slope x (the relief is 0 at the origin).
      const Eigen::Vector3d n(-slope, 0.0, 1.0);
      int checked = 0, sky = 0;
      double worst = 0.0;
      for (int v = 0; v < view.depth.rows; v += 3) {
        for (int u = 0; u < view.depth.cols; u += 3) {
          const Eigen::Vector3d ray = cam.model->ray(Eigen::Vector2d(u, v));
          const Eigen::Vector3d d = T_map_cam.linear() * ray;
          const Eigen::Vector3d o = T_map_cam.translation();
          const double denom = n.dot(d);
          const double t = denom < 0.0 ? -n.dot(o) / denom : -1.0;
          const float rendered = view.depth.at<float>(v, u);
          if (t > 0.0 && t < renderer.options().max_range_m - 0.5) {
            const Eigen::Vector3d hit = o + t * d;
            if (std::abs(hit.x()) > 5.9 || std::abs(hit.y()) > 5.9) continue;  // off the map
            ASSERT_TRUE(std::isfinite(rendered)) << u << "," << v;
            worst = std::max(worst, std::abs(static_cast<double>(rendered) - t * ray.z()));
            ++checked;
          } else if (t < 0.0) {
            EXPECT_TRUE(std::isinf(rendered)) << u << "," << v;
            ++sky;
          }
        }
      }
      EXPECT_GT(checked, 10000);
      EXPECT_GT(sky, 100);  // the hazcams see the horizon
      EXPECT_LT(worst, 1e-3) << "slope " << slope;  // m (float depth, 1 cm grid solved exactly)
    }
  }
}

TEST(Render, NoiseGainAndDeterminism) {
  World world(plain_world(0.3));
  const camera::StereoRig rig = hazcam();
  RenderOptions o;
  o.sun_strength = 0.0;
  o.ambient = 1.0;
  o.noise_std_dn = 2.0;
  o.right_gain = 1.05;
  o.right_offset_dn = 3.0;
  const StereoRenderer renderer(world, rig, o);
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const RenderedPair a = renderer.render(T, 11);
  const RenderedPair b = renderer.render(T, 11);
  const RenderedPair c = renderer.render(T, 12);
  EXPECT_EQ(cv::norm(a.left.image, b.left.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.right.image, b.right.image, cv::NORM_INF), 0.0);
  // Independent noise between seeds: the difference has std 2 * sqrt(2) DN.
  cv::Mat diff;
  cv::subtract(a.left.image, c.left.image, diff, cv::noArray(), CV_32F);
  cv::Scalar mean, std;
  cv::meanStdDev(diff, mean, std);
  EXPECT_NEAR(std[0], 2.0 * std::sqrt(2.0), 0.1);
  // Ground only (rows in the lower half): albedo 0.3 x light 1 x exposure x 255, then the gain.
  const double expected_left = 0.3 * o.exposure * 255.0;
  const cv::Rect ground(100, 400, 440, 60);
  EXPECT_NEAR(cv::mean(a.left.image(ground))[0], expected_left, 0.5);
  EXPECT_NEAR(cv::mean(a.right.image(ground))[0], 1.05 * expected_left + 3.0, 0.5);
}

TEST(Render, TheTexturedPitHasContrastWhereStereoLooks) {
  // On the default world the ground in front of the rover is textured at pixel scale: the local
  // standard deviation in 7x7 windows is well above the read noise.
  World world(read_world_config(std::string(ROVERKIT_DATA_DIR) + "/worlds/pit.yaml"));
  const StereoRenderer renderer(world, hazcam(), RenderOptions{});
  const RenderedView view = renderer.render_view(RigSide::kLeft, Eigen::Isometry3d::Identity(), 5);
  cv::Mat f, mu, mu2;
  view.image.convertTo(f, CV_32F);
  cv::blur(f, mu, cv::Size(7, 7));
  cv::blur(f.mul(f), mu2, cv::Size(7, 7));
  cv::Mat sd;
  cv::sqrt(cv::max(mu2 - mu.mul(mu), 0.0), sd);
  const double median_sd = [&] {
    std::vector<float> v(sd(cv::Rect(40, 300, 560, 160)).clone().reshape(1, 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return static_cast<double>(v[v.size() / 2]);
  }();
  EXPECT_GT(median_sd, 3.0 * renderer.options().noise_std_dn);
}

}  // namespace
}  // namespace roverkit::sim
