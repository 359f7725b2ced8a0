// Voxel centroids for the registration pyramid (methods.md 2.3 item 1).
#include "roverkit/registration/voxel_pyramid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "roverkit/core/error.hpp"

namespace roverkit::registration {

SigmaCloud voxel_centroids(const SigmaCloud& cloud, double voxel_m) {
  ROVERKIT_ASSERT(voxel_m > 0.0 && std::isfinite(voxel_m), "voxel size must be > 0");
  const Eigen::Index n = cloud.points.cols();
  SigmaCloud out;
  if (n == 0) return out;
  const Eigen::Vector3d lo = cloud.points.rowwise().minCoeff();
  // 21 bits per axis: 2M voxels along each; coarser grids than that are clamped (never reached
  // for voxels >= 1e-6 of the extent).
  const double inv = 1.0 / voxel_m;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const double cell = std::floor((cloud.points(a, i) - lo[a]) * inv);
      const std::uint64_t c = static_cast<std::uint64_t>(std::min(cell, 2097151.0));
      key = (key << 21) | c;
    }
    keyed[static_cast<std::size_t>(i)] = {key, static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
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
