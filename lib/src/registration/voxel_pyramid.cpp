// Voxel centroids for the registration pyramid (methods.md 2.3 item 1).
#include "roverkit/registration/voxel_pyramid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"

namespace roverkit::registration {
namespace {

// The 21 low bits of v spread to every third bit (for Morton codes).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

// Morton keys of the cells of edge `cell_m` that the points fall in (21 bits per axis from the
// cloud's minimum corner; coarser indices are clamped).
std::vector<std::pair<std::uint64_t, std::uint32_t>> morton_keys(const Eigen::Matrix3Xd& points, double cell_m) {
  const Eigen::Index n = points.cols();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(static_cast<std::size_t>(n));
  if (n == 0) return keyed;
  const Eigen::Vector3d lo = points.rowwise().minCoeff();
  const double inv = 1.0 / cell_m;
  for (Eigen::Index i = 0; i < n; ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const double c = std::floor((points(a, i) - lo[a]) * inv);
      key |= spread_bits(static_cast<std::uint64_t>(std::min(std::max(c, 0.0), 2097151.0))) << a;
    }
    keyed[static_cast<std::size_t>(i)] = {key, static_cast<std::uint32_t>(i)};
  }
  return keyed;
}

// Sorts morton_keys' output by key, equal keys in index order: what std::sort on the pairs gives
// (the indices come ascending), by a stable LSD radix sort over the keys' used bytes. On the
// 100k-point hazcam maps std::sort took a sixth of a registration.
void sort_by_key(std::vector<std::pair<std::uint64_t, std::uint32_t>>& keyed) {
  const std::size_t n = keyed.size();
  if (n < 512) {
    std::sort(keyed.begin(), keyed.end());
    return;
  }
  std::uint64_t most = 0;
  for (const auto& k : keyed) most |= k.first;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> buffer(n);
  for (int shift = 0; shift < 64 && (most >> shift) != 0; shift += 8) {
    std::size_t count[257] = {};
    for (const auto& k : keyed) ++count[((k.first >> shift) & 0xff) + 1];
    for (int d = 0; d < 256; ++d) count[d + 1] += count[d];
    for (const auto& k : keyed) buffer[count[(k.first >> shift) & 0xff]++] = k;
    keyed.swap(buffer);
  }
}

}  // namespace

SigmaCloud spatially_ordered(const SigmaCloud& cloud) {
  const Eigen::Index n = cloud.points.cols();
  if (n == 0) return cloud;
  const Eigen::Vector3d extent = cloud.points.rowwise().maxCoeff() - cloud.points.rowwise().minCoeff();
  const double cell = std::max(extent.maxCoeff(), 1e-12) / 1024.0;
  auto keyed = morton_keys(cloud.points, cell);
  sort_by_key(keyed);
  SigmaCloud out;
  out.sensor_origin = cloud.sensor_origin;
  out.points.resize(3, n);
  if (!cloud.sigma.empty()) out.sigma.resize(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < keyed.size(); ++k) {
    out.points.col(static_cast<Eigen::Index>(k)) = cloud.points.col(keyed[k].second);
    if (!cloud.sigma.empty()) out.sigma[k] = cloud.sigma[keyed[k].second];
  }
  return out;
}

SigmaCloud voxel_centroids(const SigmaCloud& cloud, double voxel_m) {
  ROVERKIT_ASSERT(voxel_m > 0.0 && std::isfinite(voxel_m), "voxel size must be > 0");
  const Eigen::Index n = cloud.points.cols();
  SigmaCloud out;
  out.sensor_origin = cloud.sensor_origin;
  if (n == 0) return out;
  // 21 bits of voxel index per axis: a wider cloud would merge the voxels past the last index.
  const double extent =
      (cloud.points.rowwise().maxCoeff() - cloud.points.rowwise().minCoeff()).maxCoeff();
  if (!(extent / voxel_m < 2097151.0)) {
    throw InputError(detail::concat("the map spans ", extent, " m, over 2^21 voxels of ", voxel_m,
                                    " m along an axis"));
  }
  // Morton order of the voxels: the output is spatially coherent (cache-friendly matching).
  auto keyed = morton_keys(cloud.points, voxel_m);
  sort_by_key(keyed);
  const bool has_sigma = !cloud.sigma.empty();
  out.points.resize(3, n);
  Eigen::Index m = 0;
  for (std::size_t a = 0; a < keyed.size();) {
    std::size_t b = a;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double ss = 0.0;
    while (b < keyed.size() && keyed[b].first == keyed[a].first) {
      sum += cloud.points.col(keyed[b].second);
      if (has_sigma) ss += cloud.sigma[keyed[b].second];
      ++b;
    }
    const double count = static_cast<double>(b - a);
    out.points.col(m++) = sum / count;
    if (has_sigma) out.sigma.push_back(ss / count);
    a = b;
  }
  out.points.conservativeResize(3, m);
  return out;
}

}  // namespace roverkit::registration
