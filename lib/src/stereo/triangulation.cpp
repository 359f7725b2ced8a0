#include "roverkit/stereo/triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <tuple>
#include <vector>

#include "roverkit/core/error.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::stereo {
namespace {
/// A positive length that a float (the map's storage) holds as a normal number.
bool representable(double v) {
  return v >= static_cast<double>(std::numeric_limits<float>::min()) &&
         v <= static_cast<double>(std::numeric_limits<float>::max());
}
}  // namespace

void RangeOptions::check() const {
  const auto need = [](bool ok, const char* what) {
    if (!ok) throw InputError(what);
  };
  need(sigma_disparity_px > 0.0 && std::isfinite(sigma_disparity_px), "sigma_disparity_px must be > 0");
  need(min_disparity_px > 0.0 && std::isfinite(min_disparity_px), "min_disparity_px must be > 0");
  need(max_range_m > 0.0 && !std::isnan(max_range_m), "max_range_m must be > 0");
  need(max_sigma_m > 0.0 && !std::isnan(max_sigma_m), "max_sigma_m must be > 0");
  need(!std::isnan(min_height_m) && !std::isnan(max_height_m) && min_height_m < max_height_m,
       "min_height_m must be below max_height_m");
  need(voxel_size_m >= 0.0 && std::isfinite(voxel_size_m), "voxel_size_m must be >= 0");
  need(frame == "rover" || frame == "camera", "frame must be rover or camera");
}

Eigen::Isometry3d map_sensor_pose(const RectifiedRig& rig, const RangeOptions& options) {
  return options.frame == "rover" ? rig.T_rover_rect : Eigen::Isometry3d::Identity();
}

RangeMap triangulate_disparity(const cv::Mat& disparity, const cv::Mat& intensity,
                               const RectifiedRig& rig, const RangeOptions& o) {
  o.check();
  ROVERKIT_ASSERT(disparity.type() == CV_32FC1 && disparity.size() == rig.size,
                  "disparity must be CV_32FC1 of the rig's size");
  cv::Mat grey = intensity;
  if (intensity.channels() == 3) cv::cvtColor(intensity, grey, cv::COLOR_BGR2GRAY);
  ROVERKIT_ASSERT(grey.type() == CV_8UC1 && grey.size() == rig.size, "intensity must be 8-bit");
  const double fb = rig.f_px * rig.baseline_m;
  const bool rover = o.frame == "rover";
  // Row-major 3x3 and translation as plain numbers: the loop runs over every pixel.
  const Eigen::Matrix3d R = rover ? Eigen::Matrix3d(rig.T_rover_rect.linear()) : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d t = rover ? Eigen::Vector3d(rig.T_rover_rect.translation()) : Eigen::Vector3d::Zero();
  const double inv_f = 1.0 / rig.f_px, sigma_k = o.sigma_disparity_px / fb;
  const std::size_t expect = static_cast<std::size_t>(cv::countNonZero(disparity == disparity));
  // One allocation each, sized for every candidate pixel, trimmed at the end.
  RangeMap m;
  m.frame = rover ? "rover" : "camera";
  m.T_map_sensor = map_sensor_pose(rig, o);  // where the rays, and sigma along them, start
  m.points.resize(3, static_cast<Eigen::Index>(expect));
  m.intensity.resize(expect);
  m.sigma.resize(expect);
  float* xyz = m.points.data();
  std::size_t n = 0;
  for (int v = 0; v < disparity.rows; ++v) {
    const float* drow = disparity.ptr<float>(v);
    const std::uint8_t* vl = rig.valid_left.ptr<std::uint8_t>(v);
    const std::uint8_t* vr = rig.valid_right.ptr<std::uint8_t>(v);
    const std::uint8_t* g = grey.ptr<std::uint8_t>(v);
    const double yn = (v - rig.cy_px) * inv_f;  // y / z of the row
    for (int u = 0; u < disparity.cols; ++u) {
      const double d_match = static_cast<double>(drow[u]);
      if (!(d_match < 1e30) || !vl[u]) continue;  // +inf (invalid) and NaN
      const int u_right = static_cast<int>(std::floor(u - d_match + 0.5));
      if (u_right < 0 || u_right >= disparity.cols || !vr[u_right]) continue;  // black border
      const double d = d_match + rig.disparity_offset_px;
      if (!(d >= o.min_disparity_px)) continue;
      const double z = fb / d;
      if (z > o.max_range_m) continue;
      const double sigma = z * z * sigma_k;
      if (sigma > o.max_sigma_m) continue;
      // A depth or sigma that a float cannot hold (underflow to 0 or a subnormal, overflow) is
      // no measurement: an absurd f b put every point on the camera centre with sigma 0.
      if (!representable(z) || !representable(sigma)) continue;
      const double xc = (u - rig.cx_px) * inv_f * z, yc = yn * z;
      const double px = R(0, 0) * xc + R(0, 1) * yc + R(0, 2) * z + t.x();
      const double py = R(1, 0) * xc + R(1, 1) * yc + R(1, 2) * z + t.y();
      const double pz = R(2, 0) * xc + R(2, 1) * yc + R(2, 2) * z + t.z();
      if (rover && (pz < o.min_height_m || pz > o.max_height_m)) continue;
      if (!std::isfinite(static_cast<float>(px)) || !std::isfinite(static_cast<float>(py)) ||
          !std::isfinite(static_cast<float>(pz)))
        continue;
      xyz[3 * n] = static_cast<float>(px);
      xyz[3 * n + 1] = static_cast<float>(py);
      xyz[3 * n + 2] = static_cast<float>(pz);
      m.intensity[n] = static_cast<float>(g[u]);
      m.sigma[n] = static_cast<float>(sigma);
      ++n;
    }
  }
  m.points.conservativeResize(3, static_cast<Eigen::Index>(n));
  m.intensity.resize(n);
  m.sigma.resize(n);
  if (o.voxel_size_m > 0.0) return voxel_downsample(m, o.voxel_size_m);
  return m;
}

VoxelSizeError::VoxelSizeError(double voxel_size_m, double reach_m, const std::string& file)
    : InputError("voxel size " + io::format_double(voxel_size_m) +
                     " m is too small for the map's extent (a coordinate reaches " +
                     io::format_double(reach_m) + " m: voxel indices would pass 2^62)",
                 file),
      voxel_size_m_(voxel_size_m),
      reach_m_(reach_m) {}

RangeMap voxel_downsample(const RangeMap& map, double voxel) {
  ROVERKIT_ASSERT(voxel > 0.0, "voxel size must be > 0");
  if (map.size() > 0) {
    // Every voxel index floor(p / voxel) must fit the 64-bit keys: beyond, the conversion is
    // undefined and distinct points fall into one key (594 of 6347 points kept at 1e-20 m).
    const double reach = static_cast<double>(map.points.cwiseAbs().maxCoeff());
    if (!(reach / voxel < kMaxVoxelIndex)) {
      throw VoxelSizeError(voxel, reach);
    }
  }
  using Key = std::tuple<std::int64_t, std::int64_t, std::int64_t>;
  std::vector<std::pair<Key, std::size_t>> keyed(map.size());
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Eigen::Vector3d p = map.points.col(static_cast<Eigen::Index>(i)).cast<double>();
    keyed[i] = {Key{static_cast<std::int64_t>(std::floor(p.x() / voxel)),
                    static_cast<std::int64_t>(std::floor(p.y() / voxel)),
                    static_cast<std::int64_t>(std::floor(p.z() / voxel))},
                i};
  }
  std::sort(keyed.begin(), keyed.end());
  RangeMap out;
  out.frame = map.frame;
  out.T_map_sensor = map.T_map_sensor;
  std::vector<float> xyz;
  for (std::size_t a = 0; a < keyed.size();) {
    std::size_t b = a;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double si = 0.0, ss = 0.0;
    while (b < keyed.size() && keyed[b].first == keyed[a].first) {
      const std::size_t i = keyed[b].second;
      sum += map.points.col(static_cast<Eigen::Index>(i)).cast<double>();
      if (map.has_intensity()) si += static_cast<double>(map.intensity[i]);
      if (map.has_sigma()) ss += static_cast<double>(map.sigma[i]);
      ++b;
    }
    const double n = static_cast<double>(b - a);
    const Eigen::Vector3d c = sum / n;
    xyz.insert(xyz.end(), {static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())});
    if (map.has_intensity()) out.intensity.push_back(static_cast<float>(si / n));
    // The mean sigma, not sigma / sqrt(n): stereo errors of neighbouring pixels are correlated.
    if (map.has_sigma()) out.sigma.push_back(static_cast<float>(ss / n));
    a = b;
  }
  out.points = Eigen::Map<const Eigen::Matrix3Xf>(xyz.data(), 3, static_cast<Eigen::Index>(xyz.size() / 3));
  return out;
}

}  // namespace roverkit::stereo
