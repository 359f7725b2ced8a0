// Range maps from the simulator's true depth for a simulated dataset (issue 5's error budget): at
// each pose of DATASET/groundtruth.tum the renderer's depth of the left camera (every `stride`-th
// pixel) becomes a range map in the rover frame, filtered like stereo2range's hazcam config (5 m
// depth, heights -0.5..1.5 m) and with stereo's sigma model (z^2 sigma_d / (f b), sigma_d 0.4 px
// on the rectified rig). OUT becomes a dataset with those maps and DATASET's odometry, ground
// truth, rig, rover and dataset.yaml, so that `register --dataset OUT` registers perfect maps and
// the difference to DATASET's own registration.csv is the stereo's share of the error
// (scripts/experiments/registration_floor). Optional disparity noise (white, or blurred over a
// window) shows what a given stereo error does to registration. A plain program; no timing.
//   bench_truth_maps DATASET OUT [--world W.yaml] [--stride N] [--noise-px S] [--noise-blur W]
//     W: the world the dataset was driven in (default data/worlds/pit.yaml); N: 2; S: 0; W: 1.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/io/trajectory_io.hpp"
#include "roverkit/sim/stereo_renderer.hpp"
#include "roverkit/sim/world.hpp"
#include "roverkit/sim/world_config.hpp"
#include "roverkit/stereo/rectification.hpp"

namespace {

using namespace roverkit;
namespace fs = std::filesystem;

constexpr double kSigmaDisparityPx = 0.4;  // data/configs/stereo-hazcam.yaml
constexpr double kMaxDepthM = 5.0;         // ... max_range (depth z)
constexpr double kMinHeightM = -0.5, kMaxHeightM = 1.5;

int usage() {
  std::fprintf(stderr,
               "usage: bench_truth_maps DATASET OUT [--world W.yaml] [--stride N] [--noise-px S] "
               "[--noise-blur W]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return usage();
  const fs::path dataset = argv[1], out = argv[2];
  std::string world_path = std::string(ROVERKIT_DATA_DIR) + "/worlds/pit.yaml";
  int stride = 2, blur = 1;
  double noise_px = 0.0;
  for (int i = 3; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--world") == 0)
      world_path = argv[i + 1];
    else if (std::strcmp(argv[i], "--stride") == 0)
      stride = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--noise-px") == 0)
      noise_px = std::atof(argv[i + 1]);
    else if (std::strcmp(argv[i], "--noise-blur") == 0)
      blur = std::atoi(argv[i + 1]);
    else
      return usage();
  }
  if (stride < 1 || blur < 1 || !(noise_px >= 0.0)) return usage();
  try {
    const sim::World world(sim::read_world_config(world_path));
    const camera::StereoRig rig = camera::read_stereo_rig((dataset / "rig.yaml").string());
    const sim::StereoRenderer renderer(world, rig);
    const stereo::RectifiedRig rect =
        stereo::build_rectification(rig, stereo::RectificationOptions{});
    const double fb = rect.f_px * rect.baseline_m;  // disparity d = f b / z [px]
    const Trajectory truth = io::read_tum((dataset / "groundtruth.tum").string());
    fs::create_directories(out / "maps");
    for (const char* f :
         {"dataset.yaml", "odometry.csv", "groundtruth.tum", "rig.yaml", "rover.yaml"})
      fs::copy_file(dataset / f, out / f, fs::copy_options::overwrite_existing);
    std::size_t total = 0;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const sim::RenderedView view = renderer.render_view(sim::RigSide::kLeft, truth.poses[k], 1);
      cv::Mat noise(view.depth.size(), CV_32F, cv::Scalar(0));
      if (noise_px > 0.0) {
        cv::RNG rng(1000 + k);
        rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
        if (blur > 1) {
          cv::blur(noise, noise, cv::Size(blur, blur));
          cv::Scalar mean, sd;
          cv::meanStdDev(noise, mean, sd);
          noise /= sd[0];
        }
        noise *= noise_px;
      }
      std::vector<Eigen::Vector3f> points;
      std::vector<float> sigma;
      for (int v = 0; v < view.depth.rows; v += stride) {
        for (int u = 0; u < view.depth.cols; u += stride) {
          double z = static_cast<double>(view.depth.at<float>(v, u));
          if (!std::isfinite(z) || z <= 0.0) continue;  // the sky
          if (noise_px > 0.0) {
            const double d = fb / z + static_cast<double>(noise.at<float>(v, u));
            if (d < 1.0) continue;  // stereo2range's min_valid_disparity
            z = fb / d;
          }
          const Eigen::Vector3d ray = rig.left.model->ray(Eigen::Vector2d(u, v));
          const Eigen::Vector3d p_camera = ray * (z / ray.z());
          const Eigen::Vector3d p_rover = rig.left.T_rover_camera * p_camera;
          if (z > kMaxDepthM || p_rover.z() < kMinHeightM || p_rover.z() > kMaxHeightM) continue;
          points.push_back(p_rover.cast<float>());
          sigma.push_back(static_cast<float>(z * z * kSigmaDisparityPx / fb));
        }
      }
      RangeMap map;
      map.points.resize(3, static_cast<Eigen::Index>(points.size()));
      for (std::size_t i = 0; i < points.size(); ++i)
        map.points.col(static_cast<Eigen::Index>(i)) = points[i];
      map.sigma = std::move(sigma);
      map.T_map_sensor = rig.left.T_rover_camera;  // the rays, and sigma along them, start there
      io::write_range_map(
          map, (out / "maps" / (io::step_stem(static_cast<long long>(k)) + ".pcd")).string());
      total += points.size();
    }
    std::printf(
        "bench_truth_maps: %zu maps from the true depth (stride %d, noise %.2f px, blur %d), "
        "%.0f points each on average, in %s\n",
        truth.size(), stride, noise_px, blur,
        static_cast<double>(total) / static_cast<double>(std::max<std::size_t>(1, truth.size())),
        (out / "maps").string().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_truth_maps: %s\n", e.what());
    return 1;
  }
  return 0;
}
