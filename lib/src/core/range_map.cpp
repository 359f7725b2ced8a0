#include "roverkit/core/range_map.hpp"

#include <cmath>

#include "roverkit/core/error.hpp"

namespace roverkit {

void RangeMap::check_consistent() const {
  ROVERKIT_ASSERT(intensity.empty() || intensity.size() == size(), "intensity size");
  ROVERKIT_ASSERT(sigma.empty() || sigma.size() == size(), "sigma size");
}

bool RangeMap::is_finite(std::size_t i) const {
  return points.col(static_cast<Eigen::Index>(i)).allFinite() &&
         (intensity.empty() || std::isfinite(intensity[i])) && (sigma.empty() || std::isfinite(sigma[i]));
}

std::size_t RangeMap::remove_non_finite() {
  check_consistent();
  std::size_t kept = 0;
  const std::size_t n = size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<Eigen::Index>(i);
    if (!is_finite(i)) continue;
    if (kept != i) {
      points.col(static_cast<Eigen::Index>(kept)) = points.col(c);
      if (has_intensity()) intensity[kept] = intensity[i];
      if (has_sigma()) sigma[kept] = sigma[i];
    }
    ++kept;
  }
  points.conservativeResize(3, static_cast<Eigen::Index>(kept));
  if (has_intensity()) intensity.resize(kept);
  if (has_sigma()) sigma.resize(kept);
  return n - kept;
}

RangeMap RangeMap::transformed(const Eigen::Isometry3d& T_new_map) const {
  RangeMap out = *this;
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    out.points.col(i) = (T_new_map * points.col(i).cast<double>()).cast<float>();
  out.T_map_sensor = T_new_map * T_map_sensor;  // the same sensor, in the new frame
  return out;
}

}  // namespace roverkit
