// Surface fans on a k-D tree (methods.md 2.1, "What the paper leaves open").
#include "roverkit/registration/surface_fans.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <numeric>
#include <thread>

#include "roverkit/core/error.hpp"
#include "roverkit/core/ordered_parallel.hpp"
#include "roverkit/registration/point_to_triangle.hpp"

namespace roverkit::registration {
namespace {

// A monotonic stand-in for atan2(y, x) on [0, 4): sorts directions by angle without atan2.
double pseudo_angle(double x, double y) {
  const double s = std::abs(x) + std::abs(y);
  if (!(s > 0.0)) return 0.0;
  const double r = x / s;  // in [-1, 1]
  return y >= 0.0 ? 1.0 - r : 3.0 + r;
}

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
  // Neighbours of point i: neighbours[i * k .. i * k + neighbour_count[i]).
  std::vector<std::uint32_t> neighbours;
  std::vector<std::uint8_t> neighbour_count;
  std::size_t k = 0;
  double median_spacing = 0.0;
  SurfaceMatch match_at(const Eigen::Vector3d& q, std::uint32_t i, double d2,
                        bool face_normal) const;
  /// A face between every two angularly consecutive neighbours of point i.
  bool fan_closed(std::size_t i) const { return offsets[i + 1] - offsets[i] == neighbour_count[i]; }
};

SurfaceFans::SurfaceFans(const Eigen::Matrix3Xd& points, const SurfaceFanOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.neighbours >= 2 && options.neighbours <= 64))
    throw InputError("surface fans: neighbours must be in [2, 64]");
  if (!(options.normal_neighbours >= options.neighbours && options.normal_neighbours <= 64))
    throw InputError("surface fans: normal_neighbours must be in [neighbours, 64]");
  if (!(options.max_edge_factor > 0.0)) throw InputError("surface fans: max_edge_factor must be > 0");
  if (!(options.min_area_factor >= 0.0)) throw InputError("surface fans: min_area_factor must be >= 0");
  if (options.threads < 0) throw InputError("surface fans: threads must be >= 0");
  const std::size_t n = static_cast<std::size_t>(points.cols());
  const std::size_t k = static_cast<std::size_t>(options.neighbours);
  if (n < k + 1) throw InputError("surface fans: too few points");
  if (n > std::numeric_limits<std::uint32_t>::max()) throw InputError("surface fans: too many points");
  if (!points.allFinite()) throw InputError("surface fans: non-finite points");

  Impl& m = *impl_;
  m.points = points;
  m.normals.resize(3, points.cols());
  m.adaptor.pts = &m.points;
  m.tree = std::make_unique<KdTree>(3, m.adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  m.offsets.assign(n + 1, 0);

  m.k = k;
  m.neighbours.assign(n * k, 0);
  m.neighbour_count.assign(n, 0);
  std::vector<double> nn_dist(n, 0.0);
  const std::size_t kn = std::max(k, static_cast<std::size_t>(options.normal_neighbours));

  // Points [begin, end): their neighbours, normals and nearest distances go straight into the
  // shared arrays (each point writes only its own entries), their faces into `faces` in point
  // order with face_count[i] = the faces of point i.
  const auto build = [&](std::size_t begin, std::size_t end,
                         std::vector<std::pair<std::uint32_t, std::uint32_t>>& faces,
                         std::vector<std::uint32_t>& face_count) {
    std::vector<std::uint32_t> idx(kn + 1);
    std::vector<double> d2(kn + 1);
    std::vector<std::uint32_t> pca;
    pca.reserve(kn);
    std::vector<std::uint32_t> nb;
    std::vector<double> nb_dist, sorted_dist;
    nb.reserve(k);
    nb_dist.reserve(k);
    sorted_dist.reserve(k);
    std::vector<std::pair<double, std::uint32_t>> by_angle;
    by_angle.reserve(k);
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d p = m.points.col(static_cast<Eigen::Index>(i));
      const std::size_t found = m.tree->knnSearch(p.data(), kn + 1, idx.data(), d2.data());
      nb.clear();
      nb_dist.clear();
      pca.clear();
      for (std::size_t j = 0; j < found; ++j) {
        // The point itself, and its duplicates: a twin at distance 0 would make a zero edge and
        // a zero spacing (scans that repeat their points).
        if (idx[j] == i || !(d2[j] > 0.0)) continue;
        if (pca.size() == kn) break;
        pca.push_back(idx[j]);
        if (nb.size() == k) continue;
        nb.push_back(idx[j]);
        nb_dist.push_back(std::sqrt(d2[j]));
      }
      nn_dist[i] = nb_dist.empty() ? 0.0 : nb_dist.front();
      std::copy(nb.begin(), nb.end(), m.neighbours.begin() + static_cast<long>(i * k));
      m.neighbour_count[i] = static_cast<std::uint8_t>(nb.size());

      // PCA normal of p and its normal_neighbours.
      Eigen::Vector3d mean = p;
      for (std::uint32_t j : pca) mean += m.points.col(j);
      mean /= static_cast<double>(pca.size() + 1);
      Eigen::Matrix3d cov = (p - mean) * (p - mean).transpose();
      for (std::uint32_t j : pca) {
        const Eigen::Vector3d d = m.points.col(j) - mean;
        cov += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov);  // closed form: the iterative solver dominated the build
      const Eigen::Vector3d normal = eig.eigenvectors().col(0);
      m.normals.col(static_cast<Eigen::Index>(i)) = normal;
      const Eigen::Vector3d e1 = eig.eigenvectors().col(2);
      const Eigen::Vector3d e2 = normal.cross(e1);

      // Local spacing: the median distance to the neighbours.
      sorted_dist.assign(nb_dist.begin(), nb_dist.end());
      std::nth_element(sorted_dist.begin(),
                       sorted_dist.begin() + static_cast<long>(sorted_dist.size() / 2),
                       sorted_dist.end());
      const double spacing = sorted_dist.empty() ? 0.0 : sorted_dist[sorted_dist.size() / 2];
      const double max_edge = options.max_edge_factor * spacing;
      const double min_area = options.min_area_factor * spacing * spacing;

      // Sort the neighbours by angle about the normal; consecutive pairs (wrapping) form faces.
      by_angle.clear();
      for (std::uint32_t j : nb) {
        const Eigen::Vector3d d = m.points.col(j) - p;
        by_angle.emplace_back(pseudo_angle(d.dot(e1), d.dot(e2)), j);
      }
      std::sort(by_angle.begin(), by_angle.end());
      const std::size_t nf = by_angle.size();
      const std::size_t faces_before = faces.size();
      for (std::size_t f = 0; nf >= 2 && f < nf; ++f) {
        const std::uint32_t a = by_angle[f].second;
        const std::uint32_t b = by_angle[(f + 1) % nf].second;
        // The pair spans less than half a turn about p (counter-clockwise from a to b about the
        // normal), else it does not wrap around p: no face.
        const Eigen::Vector3d da = m.points.col(a) - p, db = m.points.col(b) - p;
        if (!(da.cross(db).dot(normal) > 0.0)) continue;
        const Eigen::Vector3d pa = m.points.col(a), pb = m.points.col(b);
        if ((pa - p).norm() > max_edge || (pb - p).norm() > max_edge || (pb - pa).norm() > max_edge)
          continue;  // occlusion edge
        const double area = 0.5 * (pa - p).cross(pb - p).norm();
        if (!(area > min_area)) continue;  // sliver or degenerate
        faces.emplace_back(a, b);
      }
      face_count[i] = static_cast<std::uint32_t>(faces.size() - faces_before);
    }
  };

  // Contiguous chunks, one per thread, their faces joined in point order: the fans do not
  // depend on the thread count. Below 2048 points a chunk costs more to start than it saves.
  const std::size_t chunks = std::max<std::size_t>(
      1, std::min<std::size_t>(static_cast<std::size_t>(worker_count(options.threads)), n / 1024));
  std::vector<std::uint32_t> face_count(n, 0);
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> chunk_faces(chunks);
  const auto chunk_begin = [&](std::size_t c) { return n * c / chunks; };
  if (chunks == 1) {
    chunk_faces[0].reserve(n * k);
    build(0, n, chunk_faces[0], face_count);
  } else {
    std::vector<std::thread> pool;
    pool.reserve(chunks - 1);
    for (std::size_t c = 1; c < chunks; ++c)
      pool.emplace_back([&, c] {
        chunk_faces[c].reserve((chunk_begin(c + 1) - chunk_begin(c)) * k);
        build(chunk_begin(c), chunk_begin(c + 1), chunk_faces[c], face_count);
      });
    chunk_faces[0].reserve(chunk_begin(1) * k);
    build(0, chunk_begin(1), chunk_faces[0], face_count);
    for (std::thread& t : pool) t.join();
  }
  std::size_t total_faces = 0;
  for (const auto& f : chunk_faces) total_faces += f.size();
  m.faces.reserve(total_faces);
  for (auto& f : chunk_faces) m.faces.insert(m.faces.end(), f.begin(), f.end());
  for (std::size_t i = 0; i < n; ++i) m.offsets[i + 1] = m.offsets[i] + face_count[i];
  // The median over points with a distinct nearest neighbour: duplicated points (some scans
  // repeat every point) would otherwise make it 0. 0 when every point has a twin.
  std::vector<double> sorted;
  sorted.reserve(n);
  for (double d : nn_dist)
    if (d > 0.0) sorted.push_back(d);
  const std::size_t ns = sorted.size();
  if (ns > 0) {
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(ns / 2), sorted.end());
    m.median_spacing = sorted[ns / 2];
  }
}

SurfaceFans::~SurfaceFans() = default;
SurfaceFans::SurfaceFans(SurfaceFans&&) noexcept = default;
SurfaceFans& SurfaceFans::operator=(SurfaceFans&&) noexcept = default;

SurfaceMatch SurfaceFans::Impl::match_at(const Eigen::Vector3d& q, std::uint32_t i, double d2,
                                         bool face_normal) const {
  SurfaceMatch out;
  out.nearest = i;
  const Eigen::Vector3d p = points.col(i);
  out.point = p;
  out.normal = normals.col(i);
  out.distance_m = std::sqrt(d2);
  double best = std::numeric_limits<double>::infinity();
  std::uint32_t best_face = 0;
  for (std::uint32_t f = offsets[i]; f < offsets[i + 1]; ++f) {
    const auto [a, b] = faces[f];
    const TriangleClosestPoint c = closest_point_and_region(q, p, points.col(a), points.col(b));
    const double e = (c.point - q).squaredNorm();
    if (e < best) {
      best = e;
      best_face = f;
      out.point = c.point;
      out.on_face = true;
      // At p2 itself (vertex A) the query is inside when p2's fan closes around it.
      out.interior = c.region == TriangleRegion::kFace || c.region == TriangleRegion::kEdgeAB ||
                     c.region == TriangleRegion::kEdgeCA ||
                     (c.region == TriangleRegion::kVertexA && fan_closed(i));
    }
  }
  if (out.on_face) {
    out.distance_m = std::sqrt(best);
    if (face_normal) {
      const auto [a, b] = faces[best_face];
      out.normal = triangle_normal(p, points.col(a), points.col(b));  // of the closest face only
    }
  }
  return out;
}

SurfaceMatch SurfaceFans::closest(const Eigen::Vector3d& q, bool face_normal) const {
  std::uint32_t i = 0;
  double d2 = 0.0;
  impl_->tree->knnSearch(q.data(), 1, &i, &d2);
  return impl_->match_at(q, i, d2, face_normal);
}

SurfaceMatch SurfaceFans::closest_from(const Eigen::Vector3d& q, std::size_t hint,
                                       bool face_normal) const {
  const Impl& m = *impl_;
  ROVERKIT_ASSERT(hint < size(), "hint out of range");
  std::uint32_t i = static_cast<std::uint32_t>(hint);
  double d2 = (m.points.col(i) - q).squaredNorm();
  for (int move = 0; move < 32; ++move) {
    std::uint32_t best = i;
    const std::uint32_t* nb = m.neighbours.data() + static_cast<std::size_t>(i) * m.k;
    for (std::uint8_t j = 0; j < m.neighbour_count[i]; ++j) {
      const double e = (m.points.col(nb[j]) - q).squaredNorm();
      if (e < d2) {
        d2 = e;
        best = nb[j];
      }
    }
    if (best == i) return m.match_at(q, i, d2, face_normal);
    i = best;
  }
  return closest(q, face_normal);
}

std::size_t SurfaceFans::size() const { return static_cast<std::size_t>(impl_->points.cols()); }
const Eigen::Matrix3Xd& SurfaceFans::points() const { return impl_->points; }
const Eigen::Matrix3Xd& SurfaceFans::normals() const { return impl_->normals; }
std::size_t SurfaceFans::face_count() const { return impl_->faces.size(); }
bool SurfaceFans::near_open_fan(std::size_t i) const {
  const Impl& m = *impl_;
  ROVERKIT_ASSERT(i < size(), "fan index out of range");
  if (!m.fan_closed(i)) return true;
  const std::uint32_t* nb = m.neighbours.data() + i * m.k;
  for (std::uint8_t j = 0; j < m.neighbour_count[i]; ++j)
    if (!m.fan_closed(nb[j])) return true;
  return false;
}
std::vector<std::pair<std::uint32_t, std::uint32_t>> SurfaceFans::fan(std::size_t i) const {
  ROVERKIT_ASSERT(i < size(), "fan index out of range");
  return {impl_->faces.begin() + impl_->offsets[i], impl_->faces.begin() + impl_->offsets[i + 1]};
}
double SurfaceFans::median_spacing_m() const { return impl_->median_spacing; }

}  // namespace roverkit::registration
