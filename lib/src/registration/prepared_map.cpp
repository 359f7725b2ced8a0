// A range map prepared once for several registrations (prepared_map.hpp).
#include <algorithm>
#include <cmath>
#include <utility>

#include "prepared_map_impl.hpp"
#include "roverkit/core/error.hpp"

namespace roverkit::registration {

namespace {

/// Keeps the points of `cloud` (and their sigma) for which keep(i, m) holds, in order, where m
/// points are kept so far (columns [0, m) already compacted); returns how many went.
template <class Keep>
std::size_t keep_points(SigmaCloud& cloud, Keep&& keep) {
  const Eigen::Index n = cloud.points.cols();
  Eigen::Index m = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!keep(i, m)) continue;
    if (m != i) {
      cloud.points.col(m) = cloud.points.col(i);
      if (!cloud.sigma.empty())
        cloud.sigma[static_cast<std::size_t>(m)] = cloud.sigma[static_cast<std::size_t>(i)];
    }
    ++m;
  }
  if (m == n) return 0;
  cloud.points.conservativeResize(3, m);
  if (!cloud.sigma.empty()) cloud.sigma.resize(static_cast<std::size_t>(m));
  return static_cast<std::size_t>(n - m);
}

/// Drops kFarOutlierFactor's far outliers from `cloud` in place, keeping the order; returns how
/// many. The median centre and radius come from at most 4096 evenly strided points (exact for
/// smaller clouds), so this costs well under a millisecond on a 100k-point map.
std::size_t drop_far_outliers(SigmaCloud& cloud) {
  const Eigen::Index n = cloud.points.cols();
  if (n < 10) return 0;
  const Eigen::Index stride = std::max<Eigen::Index>(1, n / 4096);
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(n / stride + 1));
  const auto median = [&v]() {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  Eigen::Vector3d centre;
  for (int a = 0; a < 3; ++a) {
    v.clear();
    for (Eigen::Index i = 0; i < n; i += stride) v.push_back(cloud.points(a, i));
    centre[a] = median();
  }
  v.clear();
  for (Eigen::Index i = 0; i < n; i += stride) v.push_back((cloud.points.col(i) - centre).norm());
  const double limit = kFarOutlierFactor * median();
  if (!(limit > 0.0)) return 0;  // at least half the points at the centre: nothing to measure by
  return keep_points(cloud, [&](Eigen::Index i, Eigen::Index) {
    return (cloud.points.col(i) - centre).norm() <= limit;
  });
}

/// Drops exact duplicates (a scan that repeats its points) from a cloud in Morton order, where
/// equal points sit in one run of same-cell points: each point is compared with the kWindow
/// before it. Returns how many went; keeps the order.
std::size_t drop_duplicates(SigmaCloud& cloud) {
  constexpr Eigen::Index kWindow = 8;
  return keep_points(cloud, [&](Eigen::Index i, Eigen::Index m) {
    for (Eigen::Index j = std::max<Eigen::Index>(0, m - kWindow); j < m; ++j)
      if (cloud.points.col(j) == cloud.points.col(i)) return false;
    return true;
  });
}

}  // namespace

SigmaCloud usable_points(const RangeMap& map, double min_range_m, double max_range_m,
                         std::size_t* far_points) {
  SigmaCloud out;
  out.sensor_origin = map.T_map_sensor.translation();
  out.points.resize(3, map.points.cols());
  const bool has_sigma = map.has_sigma();
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < map.points.cols(); ++i) {
    const Eigen::Vector3d p = map.points.col(i).cast<double>();
    if (!p.allFinite() || !((p - out.sensor_origin).norm() >= min_range_m)) continue;
    if (max_range_m > 0.0 && !(p.norm() <= max_range_m)) continue;
    out.points.col(n++) = p;
    if (has_sigma) out.sigma.push_back(static_cast<double>(map.sigma[static_cast<std::size_t>(i)]));
  }
  out.points.conservativeResize(3, n);
  const bool sigma_ok = std::all_of(out.sigma.begin(), out.sigma.end(),
                                    [](double s) { return std::isfinite(s) && s > 0.0; });
  if (!sigma_ok) out.sigma.clear();
  const std::size_t far = drop_far_outliers(out);
  if (far_points != nullptr) *far_points = far;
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
  SigmaCloud all = spatially_ordered(registration::usable_points(
      *m.source, options.min_range_m, options.max_range_m, &m.far_points));
  m.duplicate_points = drop_duplicates(all);
  m.all = std::make_shared<const SigmaCloud>(std::move(all));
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
std::size_t PreparedMap::far_points() const { return impl_->far_points; }
std::size_t PreparedMap::duplicate_points() const { return impl_->duplicate_points; }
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
