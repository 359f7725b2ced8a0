// Surface fans on a k-D tree (methods.md 2.1, "What the paper leaves open").
#include "roverkit/registration/surface_fans.hpp"

#include <nanoflann.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "roverkit/core/error.hpp"
#include "roverkit/registration/point_to_triangle.hpp"

namespace roverkit::registration {
namespace {

constexpr double kPi = 3.14159265358979323846;

// nanoflann dataset adaptor over a 3xN column-major matrix.
struct CloudAdaptor {
  const Eigen::Matrix3Xd* pts = nullptr;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(pts->cols()); }
  double kdtree_get_pt(std::size_t idx, std::size_t dim) const {
    return (*pts)(static_cast<Eigen::Index>(dim), static_cast<Eigen::Index>(idx));
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*bb*/) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>,
                                                   CloudAdaptor, 3, std::uint32_t>;

}  // namespace

struct SurfaceFans::Impl {
  Eigen::Matrix3Xd points;
  Eigen::Matrix3Xd normals;
  CloudAdaptor adaptor;
  std::unique_ptr<KdTree> tree;
  // Fans: faces of point i are faces[offsets[i] .. offsets[i + 1]).
  std::vector<std::uint32_t> offsets;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> faces;
  double median_spacing = 0.0;
};

SurfaceFans::SurfaceFans(const Eigen::Matrix3Xd& points, const SurfaceFanOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.neighbours >= 2 && options.neighbours <= 64))
    throw InputError("surface fans: neighbours must be in [2, 64]");
  if (!(options.max_edge_factor > 0.0)) throw InputError("surface fans: max_edge_factor must be > 0");
  if (!(options.min_area_factor >= 0.0)) throw InputError("surface fans: min_area_factor must be >= 0");
  const std::size_t n = static_cast<std::size_t>(points.cols());
  const std::size_t k = static_cast<std::size_t>(options.neighbours);
  if (n < k + 1) throw InputError("surface fans: too few points");
  if (n > std::numeric_limits<std::uint32_t>::max()) throw InputError("surface fans: too many points");
  if (!points.allFinite()) throw InputError("surface fans: non-finite points");

  Impl& m = *impl_;
  m.points = points;
  m.normals.resize(3, points.cols());
  m.adaptor.pts = &m.points;
  m.tree = std::make_unique<KdTree>(3, m.adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  m.offsets.assign(n + 1, 0);
  m.faces.reserve(n * k);

  std::vector<double> nn_dist(n, 0.0);
  std::vector<std::uint32_t> idx(k + 1);
  std::vector<double> d2(k + 1);
  std::vector<std::uint32_t> nb;
  std::vector<double> nb_dist;
  std::vector<std::pair<double, std::uint32_t>> by_angle;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = m.points.col(static_cast<Eigen::Index>(i));
    const std::size_t found = m.tree->knnSearch(p.data(), k + 1, idx.data(), d2.data());
    nb.clear();
    nb_dist.clear();
    for (std::size_t j = 0; j < found; ++j) {
      if (idx[j] == i) continue;  // the point itself (duplicates stay as neighbours)
      if (nb.size() == k) break;
      nb.push_back(idx[j]);
      nb_dist.push_back(std::sqrt(d2[j]));
    }
    nn_dist[i] = nb_dist.empty() ? 0.0 : nb_dist.front();

    // PCA normal of p and its neighbours.
    Eigen::Vector3d mean = p;
    for (std::uint32_t j : nb) mean += m.points.col(j);
    mean /= static_cast<double>(nb.size() + 1);
    Eigen::Matrix3d cov = (p - mean) * (p - mean).transpose();
    for (std::uint32_t j : nb) {
      const Eigen::Vector3d d = m.points.col(j) - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Eigen::Vector3d normal = eig.eigenvectors().col(0);
    m.normals.col(static_cast<Eigen::Index>(i)) = normal;
    const Eigen::Vector3d e1 = eig.eigenvectors().col(2);
    const Eigen::Vector3d e2 = normal.cross(e1);

    // Local spacing: the median distance to the neighbours.
    std::vector<double> sorted = nb_dist;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                     sorted.end());
    const double spacing = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
    const double max_edge = options.max_edge_factor * spacing;
    const double min_area = options.min_area_factor * spacing * spacing;

    // Sort the neighbours by angle about the normal; consecutive pairs (wrapping) form faces.
    by_angle.clear();
    for (std::uint32_t j : nb) {
      const Eigen::Vector3d d = m.points.col(j) - p;
      by_angle.emplace_back(std::atan2(d.dot(e2), d.dot(e1)), j);
    }
    std::sort(by_angle.begin(), by_angle.end());
    const std::size_t nf = by_angle.size();
    for (std::size_t f = 0; nf >= 2 && f < nf; ++f) {
      const auto& [ang_a, a] = by_angle[f];
      const auto& [ang_b0, b] = by_angle[(f + 1) % nf];
      double gap = ang_b0 - ang_a;
      if (f + 1 == nf) gap += 2.0 * kPi;
      if (!(gap < kPi)) continue;  // the pair does not wrap around p: no face
      const Eigen::Vector3d pa = m.points.col(a), pb = m.points.col(b);
      if ((pa - p).norm() > max_edge || (pb - p).norm() > max_edge || (pb - pa).norm() > max_edge)
        continue;  // occlusion edge
      const double area = 0.5 * (pa - p).cross(pb - p).norm();
      if (!(area > min_area)) continue;  // sliver or degenerate
      m.faces.emplace_back(a, b);
    }
    m.offsets[i + 1] = static_cast<std::uint32_t>(m.faces.size());
  }
  std::vector<double> sorted = nn_dist;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(n / 2), sorted.end());
  m.median_spacing = sorted[n / 2];
}

SurfaceFans::~SurfaceFans() = default;
SurfaceFans::SurfaceFans(SurfaceFans&&) noexcept = default;
SurfaceFans& SurfaceFans::operator=(SurfaceFans&&) noexcept = default;

SurfaceMatch SurfaceFans::closest(const Eigen::Vector3d& q) const {
  const Impl& m = *impl_;
  std::uint32_t i = 0;
  double d2 = 0.0;
  m.tree->knnSearch(q.data(), 1, &i, &d2);
  SurfaceMatch out;
  out.nearest = i;
  const Eigen::Vector3d p = m.points.col(i);
  out.point = p;
  out.normal = m.normals.col(i);
  out.distance_m = std::sqrt(d2);
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t f = m.offsets[i]; f < m.offsets[i + 1]; ++f) {
    const auto [a, b] = m.faces[f];
    const TriangleClosestPoint c = closest_point_on_triangle(q, p, m.points.col(a), m.points.col(b));
    const double e = (c.point - q).squaredNorm();
    if (e < best) {
      best = e;
      out.point = c.point;
      out.normal = c.normal;
      out.on_face = true;
    }
  }
  if (out.on_face) out.distance_m = std::sqrt(best);
  return out;
}

std::size_t SurfaceFans::size() const { return static_cast<std::size_t>(impl_->points.cols()); }
const Eigen::Matrix3Xd& SurfaceFans::points() const { return impl_->points; }
const Eigen::Matrix3Xd& SurfaceFans::normals() const { return impl_->normals; }
std::size_t SurfaceFans::face_count() const { return impl_->faces.size(); }
std::vector<std::pair<std::uint32_t, std::uint32_t>> SurfaceFans::fan(std::size_t i) const {
  ROVERKIT_ASSERT(i < size(), "fan index out of range");
  return {impl_->faces.begin() + impl_->offsets[i], impl_->faces.begin() + impl_->offsets[i + 1]};
}
double SurfaceFans::median_spacing_m() const { return impl_->median_spacing; }

}  // namespace roverkit::registration
