// A range map prepared once for several registrations (prepared_map.hpp).
#include <algorithm>
#include <cmath>
#include <utility>

#include "prepared_map_impl.hpp"
#include "roverkit/core/error.hpp"

namespace roverkit::registration {

SigmaCloud usable_points(const RangeMap& map, double min_range_m, double max_range_m) {
  SigmaCloud out;
  out.points.resize(3, map.points.cols());
  const bool has_sigma = map.has_sigma();
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < map.points.cols(); ++i) {
    const Eigen::Vector3d p = map.points.col(i).cast<double>();
    if (!p.allFinite() || !(p.norm() >= min_range_m)) continue;
    if (max_range_m > 0.0 && !(p.norm() <= max_range_m)) continue;
    out.points.col(n++) = p;
    if (has_sigma) out.sigma.push_back(static_cast<double>(map.sigma[static_cast<std::size_t>(i)]));
  }
  out.points.conservativeResize(3, n);
  const bool sigma_ok = std::all_of(out.sigma.begin(), out.sigma.end(),
                                    [](double s) { return std::isfinite(s) && s > 0.0; });
  if (!sigma_ok) out.sigma.clear();
  return out;
}

double rms_radius(const Eigen::Matrix3Xd& points) {
  return points.cols() == 0 ? 0.0 : std::sqrt(points.colwise().squaredNorm().mean());
}

PreparedMap::PreparedMap(std::shared_ptr<const RangeMap> map, const RegistrationOptions& options)
    : impl_(std::make_unique<Impl>()) {
  ROVERKIT_ASSERT(map != nullptr, "PreparedMap needs a map");
  options.check();
  Impl& m = *impl_;
  m.source = std::move(map);
  m.min_range_m = options.min_range_m;
  m.max_range_m = options.max_range_m;
  m.voxel_m = options.voxel_m;
  m.normal_neighbours = options.normal_neighbours;
  // Morton order (spatially_ordered): on 200k-point clouds in random order the k-D tree
  // queries miss the cache; the result does not depend on the order beyond rounding.
  m.all = std::make_shared<const SigmaCloud>(spatially_ordered(
      registration::usable_points(*m.source, options.min_range_m, options.max_range_m)));
  m.finest = options.voxel_m == 0.0 || m.all->size() == 0
                 ? m.all
                 : std::make_shared<const SigmaCloud>(voxel_centroids(*m.all, options.voxel_m));
  if (m.all->size() > 0) {
    m.centroid = m.all->points.rowwise().mean();
    m.r_rms = rms_radius(m.all->points.colwise() - m.centroid);
  }
}

PreparedMap::~PreparedMap() = default;
PreparedMap::PreparedMap(PreparedMap&&) noexcept = default;
PreparedMap& PreparedMap::operator=(PreparedMap&&) noexcept = default;

const RangeMap& PreparedMap::map() const { return *impl_->source; }
std::size_t PreparedMap::usable_points() const {
  return static_cast<std::size_t>(impl_->all->size());
}

std::shared_ptr<const SigmaCloud> PreparedMap::Impl::cloud_locked(
    const std::vector<double>& chain) const {
  if (chain.empty()) return finest;
  Level& level = levels_[chain];
  if (!level.cloud) {
    const std::vector<double> below(chain.begin(), chain.end() - 1);
    level.cloud =
        std::make_shared<const SigmaCloud>(voxel_centroids(*cloud_locked(below), chain.back()));
  }
  return level.cloud;
}

std::shared_ptr<const SigmaCloud> PreparedMap::Impl::cloud(const std::vector<double>& chain) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cloud_locked(chain);
}

std::shared_ptr<const SurfaceFans> PreparedMap::Impl::fans(const std::vector<double>& chain,
                                                           int threads) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::shared_ptr<const SigmaCloud> c = cloud_locked(chain);
  Level& level = levels_[chain];
  if (!level.fans) {
    SurfaceFanOptions fo;
    // normal_neighbours at the finest level only: coarser levels need no better normals than
    // their fans' 6 neighbours give (and the larger k-NN query is the build's main cost).
    fo.normal_neighbours = chain.empty() ? normal_neighbours : fo.neighbours;
    fo.threads = threads;
    level.fans = std::make_shared<const SurfaceFans>(c->points.colwise() - centroid, fo);
  }
  return level.fans;
}

}  // namespace roverkit::registration
