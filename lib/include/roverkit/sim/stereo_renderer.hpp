#pragma once
/// @file Ray-cast stereo rendering of the simulated world (issue 3): each pixel's ray, from the
/// rig's camera model (lens distortion included), is cast against the terrain and the objects;
/// Lambertian shading under sky light and an optional sun with shadows; then the camera's gain,
/// offset, seeded read noise and 8-bit quantisation. The depth of every pixel is kept as ground
/// truth for tests and benchmarks.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/sim/render_options.hpp"
#include "roverkit/sim/world.hpp"

namespace roverkit::sim {

enum class RigSide { kLeft = 0, kRight = 1 };

struct RenderedView {
  cv::Mat image;  ///< CV_8UC1, the rig camera's size
  cv::Mat depth;  ///< CV_32FC1: z of the hit in the camera optical frame (m); +inf for the sky
};

struct RenderedPair {
  RenderedView left;
  RenderedView right;
};

class StereoRenderer {
 public:
  /// Precomputes every pixel's ray (camera frame) from the rig's models. The world must outlive
  /// the renderer.
  StereoRenderer(const World& world, camera::StereoRig rig, RenderOptions options = {});
  /// The world is kept by reference: a temporary one would dangle.
  StereoRenderer(const World&& world, camera::StereoRig rig, RenderOptions options = {}) = delete;

  /// Both views from the rover's true pose; noise is drawn from `noise_seed` (one seed per frame
  /// gives the same images whatever was rendered before).
  RenderedPair render(const Eigen::Isometry3d& T_map_rover, std::uint64_t noise_seed) const;
  RenderedView render_view(RigSide side, const Eigen::Isometry3d& T_map_rover,
                           std::uint64_t noise_seed) const;

  const camera::StereoRig& rig() const { return rig_; }
  const RenderOptions& options() const { return options_; }

 private:
  struct RayTable {
    int width = 0, height = 0;
    std::vector<Eigen::Vector3f> ray;   // unit, camera frame, per pixel (row-major)
    std::vector<float> footprint_rad;   // angular size of the pixel
  };
  static RayTable make_table(const camera::CameraModel& model);

  const World& world_;
  camera::StereoRig rig_;
  RenderOptions options_;
  RayTable table_[2];
};

}  // namespace roverkit::sim
