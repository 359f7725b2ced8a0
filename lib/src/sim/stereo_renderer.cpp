#include "roverkit/sim/stereo_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "roverkit/core/error.hpp"
#include "roverkit/core/ordered_parallel.hpp"

namespace roverkit::sim {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Counter-based: the noise of a pixel depends only on (seed, camera, pixel), so frames are
// reproducible in any order and rows could be rendered on several threads. Box-Muller on two
// 53-bit uniforms (portable, unlike std::normal_distribution).
double gaussian(std::uint64_t key) {
  const std::uint64_t a = splitmix64(key);
  const std::uint64_t b = splitmix64(a ^ 0xA0761D6478BD642FULL);
  const double u1 = (static_cast<double>(a >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  const double u2 = static_cast<double>(b >> 11) * (1.0 / 9007199254740992.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

void require(bool ok, const char* key, const char* what) {
  if (!ok) throw InputError(std::string("'sim.cameras.") + key + "' " + what);
}

}  // namespace

void RenderOptions::check() const {
  require(max_range_m > 0.0 && max_range_m <= 1000.0, "max_range_m", "must be in (0, 1000] m");
  require(ambient >= 0.0 && ambient <= 10.0, "ambient", "must be in [0, 10]");
  require(sun_strength >= 0.0 && sun_strength <= 10.0, "sun_strength", "must be in [0, 10]");
  require(exposure > 0.0 && exposure <= 100.0, "exposure", "must be in (0, 100]");
  require(sky_level >= 0.0 && sky_level <= 1.0, "sky_level", "must be in [0, 1]");
  require(noise_std_dn >= 0.0 && noise_std_dn <= 50.0, "noise_std_dn", "must be in [0, 50] DN");
  require(left_gain > 0.0 && left_gain <= 10.0, "left_gain", "must be in (0, 10]");
  require(right_gain > 0.0 && right_gain <= 10.0, "right_gain", "must be in (0, 10]");
  require(std::abs(right_offset_dn) <= 100.0, "right_offset_dn", "must be in [-100, 100] DN");
}

StereoRenderer::RayTable StereoRenderer::make_table(const camera::CameraModel& model) {
  RayTable t;
  t.width = model.width();
  t.height = model.height();
  const std::size_t n = static_cast<std::size_t>(t.width) * static_cast<std::size_t>(t.height);
  t.ray.resize(n);
  t.footprint_rad.resize(n);
  for (int v = 0; v < t.height; ++v) {
    for (int u = 0; u < t.width; ++u) {
      const Eigen::Vector3d r = model.ray(Eigen::Vector2d(u, v));
      // Angular size: the angle to the ray half a pixel right and half a pixel down, combined.
      const Eigen::Vector3d ru = model.ray(Eigen::Vector2d(u + 0.5, v));
      const Eigen::Vector3d rv = model.ray(Eigen::Vector2d(u, v + 0.5));
      const double du = 2.0 * std::acos(std::clamp(r.dot(ru), -1.0, 1.0));
      const double dv = 2.0 * std::acos(std::clamp(r.dot(rv), -1.0, 1.0));
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(t.width) +
                            static_cast<std::size_t>(u);
      t.ray[i] = r.cast<float>();
      t.footprint_rad[i] = static_cast<float>(std::sqrt(du * dv));
    }
  }
  return t;
}

StereoRenderer::StereoRenderer(const World& world, camera::StereoRig rig, RenderOptions options)
    : world_(world), rig_(std::move(rig)), options_(options) {
  options_.check();
  table_[0] = make_table(*rig_.left.model);
  table_[1] = make_table(*rig_.right.model);
}

RenderedPair StereoRenderer::render(const Eigen::Isometry3d& T_map_rover,
                                    std::uint64_t noise_seed) const {
  RenderedPair p;
  p.left = render_view(RigSide::kLeft, T_map_rover, noise_seed);
  p.right = render_view(RigSide::kRight, T_map_rover, noise_seed);
  return p;
}

RenderedView StereoRenderer::render_view(RigSide side, const Eigen::Isometry3d& T_map_rover,
                                         std::uint64_t noise_seed) const {
  const int s = static_cast<int>(side);
  const RayTable& table = table_[s];
  const camera::RigCamera& cam = side == RigSide::kLeft ? rig_.left : rig_.right;
  const Eigen::Isometry3d T_map_camera = T_map_rover * cam.T_rover_camera;
  const Eigen::Matrix3d R = T_map_camera.linear();
  const Eigen::Vector3d origin = T_map_camera.translation();
  const std::optional<Eigen::Vector3d> sun = world_.terrain().sun_direction();
  const double gain = side == RigSide::kLeft ? options_.left_gain : options_.right_gain;
  const double offset = side == RigSide::kLeft ? 0.0 : options_.right_offset_dn;
  const double sky_dn = options_.sky_level * 255.0;
  const std::uint64_t frame_key = splitmix64(noise_seed * 2 + static_cast<std::uint64_t>(s));
  constexpr float kInf = std::numeric_limits<float>::infinity();

  RenderedView out;
  out.image.create(table.height, table.width, CV_8UC1);
  out.depth.create(table.height, table.width, CV_32FC1);
  // Bands of rows on every core: each pixel depends only on its ray and its noise key, so the
  // image is the same whatever the split (drive-rover: 2x on two cores).
  constexpr int kBandRows = 8;
  const int bands = (table.height + kBandRows - 1) / kBandRows;
  ordered_parallel(
      static_cast<std::size_t>(bands), 0,
      [&](std::size_t band) {
        SceneHit hit;
        const int v_end = std::min(table.height, (static_cast<int>(band) + 1) * kBandRows);
        for (int v = static_cast<int>(band) * kBandRows; v < v_end; ++v) {
          std::uint8_t* img = out.image.ptr<std::uint8_t>(v);
          float* depth = out.depth.ptr<float>(v);
          for (int u = 0; u < table.width; ++u) {
            const std::size_t i =
                static_cast<std::size_t>(v) * static_cast<std::size_t>(table.width) +
                static_cast<std::size_t>(u);
            const Eigen::Vector3d ray_c = table.ray[i].cast<double>();
            const Eigen::Vector3d dir = R * ray_c;
            double dn = sky_dn;
            if (world_.intersect(origin, dir, options_.max_range_m, table.footprint_rad[i], hit)) {
              depth[u] = static_cast<float>(hit.t_m * ray_c.z());
              double light = options_.ambient;
              if (sun) {
                const double cos_sun = hit.normal.dot(*sun);
                if (cos_sun > 0.0) {
                  // Start the shadow ray a little off the surface, so it does not hit its own cell.
                  const bool shadowed =
                      options_.shadows &&
                      world_.occluded(hit.point + 2e-3 * hit.normal, *sun, options_.max_range_m);
                  if (!shadowed) light += options_.sun_strength * cos_sun;
                }
              }
              dn = hit.albedo * light * options_.exposure * 255.0;
            } else {
              depth[u] = kInf;
            }
            dn = gain * dn + offset +
                 options_.noise_std_dn * gaussian(frame_key ^ (i * 0x9E3779B97F4A7C15ULL));
            img[u] = static_cast<std::uint8_t>(std::clamp(std::lround(dn), 0L, 255L));
          }
        }
        return 0;
      },
      [](std::size_t, int) {});
  return out;
}

}  // namespace roverkit::sim
