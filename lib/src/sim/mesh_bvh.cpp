#include "roverkit/sim/mesh_bvh.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <string>

#include "roverkit/core/error.hpp"

// Speed, one core of the 2-core dev VM (busy; best of 5), Release, 640x480 rays from a camera 3 m
// away: science rover (1376 triangles, 610 inner nodes, depth 13) ~120-140 ns per hit ray (11
// nodes, 2.7 triangle tests), 7 ns per ray that passes the bounding sphere by (no division:
// most of a stereo pair's rays), ~25 ns per ray through the bounds that misses; lander (392)
// ~130 ns per hit; a 1280-triangle icosphere ~145-180 ns per hit. A textbook scalar one-box-per-
// node layout with float boxes was 1.3-1.7x slower on hits.

namespace roverkit::sim {
namespace {

constexpr int kBins = 16;            // SAH bins per axis
constexpr int kMaxLeaf = 4;          // triangles per leaf, at most
constexpr int kSahMaxDepth = 40;     // deeper than this: median splits (depth <= 40 + log2 n)
constexpr int kStackSize = 64;       // traversal stack; the tree is kept shallower than this
constexpr int kMaxTriangles = 1 << 22;
constexpr double kTraversalCost = 1.0;  // an inner node (two box tests) vs one triangle test

/// A ray set up once for all its box and triangle tests.
struct RayFrame {
  double o[3];
  double inv[3];       // 1 / dir, a zero component replaced by +-1e-300 (no 0 * inf = NaN)
  int far[3];          // per axis: 1 when the ray leaves a box through its max side (dir > 0)
  int kx, ky, kz;      // kz: dir's largest component; (kx, ky, kz) keeps the handedness
  double sx, sy, sz;   // shear taking the ray to the +z axis (Woop et al. 2013)
};

RayFrame make_ray(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  RayFrame r{};
  for (int k = 0; k < 3; ++k) {
    r.o[k] = o[k];
    double dk = d[k];
    if (!(std::abs(dk) >= 1e-300)) dk = std::signbit(dk) ? -1e-300 : 1e-300;
    r.inv[k] = 1.0 / dk;
    r.far[k] = dk > 0.0 ? 1 : 0;
  }
  int kz = 0;
  if (std::abs(d[1]) > std::abs(d[kz])) kz = 1;
  if (std::abs(d[2]) > std::abs(d[kz])) kz = 2;
  r.kz = kz;
  r.kx = (kz + 1) % 3;
  r.ky = (r.kx + 1) % 3;
  if (d[kz] < 0.0) std::swap(r.kx, r.ky);
  r.sz = r.inv[kz];  // |d[kz]| >= 1/sqrt(3) for a unit dir: never the 1e-300 stand-in
  r.sx = d[r.kx] * r.sz;
  r.sy = d[r.ky] * r.sz;
  return r;
}

/// Strict lexicographic order of two points: the canonical order of an edge's end points.
bool lexless(const double* p, const double* q) {
  if (p[0] != q[0]) return p[0] < q[0];
  if (p[1] != q[1]) return p[1] < q[1];
  return p[2] < q[2];
}

/// Bits of Triangle::order: the three edge functions U = e(c, b), V = e(a, c), W = e(b, a).
std::uint32_t edge_order(const double (&v)[3][3]) {
  return (lexless(v[2], v[1]) ? 1u : 0u) | (lexless(v[0], v[2]) ? 2u : 0u) | (lexless(v[1], v[0]) ? 4u : 0u);
}

/// 2-D edge function of the projected points p, q (twice the signed area of (0, p, q)).
inline double edge_raw(const double* p, const double* q) { return p[0] * q[1] - p[1] * q[0]; }

/// e(p, q), always evaluated with the end points in canonical order: e(q, p) is exactly -e(p, q).
inline double edge(const double* p, const double* q, bool canonical) {
  return canonical ? edge_raw(p, q) : -edge_raw(q, p);
}

/// Watertight ray-triangle test (file comment of mesh_bvh.hpp); 0 <= t <= t_max.
inline bool hit_triangle(const RayFrame& r, const double (&v)[3][3], std::uint32_t order,
                         double t_max, double& t) {
  double p[3][2], pz[3];
  for (int i = 0; i < 3; ++i) {
    const double ax = v[i][r.kx] - r.o[r.kx];
    const double ay = v[i][r.ky] - r.o[r.ky];
    const double az = v[i][r.kz] - r.o[r.kz];
    p[i][0] = ax - r.sx * az;
    p[i][1] = ay - r.sy * az;
    pz[i] = az;
  }
  const double u = edge(p[2], p[1], (order & 1u) != 0);
  const double w = edge(p[1], p[0], (order & 4u) != 0);
  if ((u < 0.0 && w > 0.0) || (u > 0.0 && w < 0.0)) return false;
  const double vv = edge(p[0], p[2], (order & 2u) != 0);
  if ((u < 0.0 || vv < 0.0 || w < 0.0) && (u > 0.0 || vv > 0.0 || w > 0.0)) return false;
  const double det = u + vv + w;
  if (det == 0.0) return false;  // edge-on, or degenerate
  t = (u * pz[0] + vv * pz[1] + w * pz[2]) * r.sz / det;
  return t >= 0.0 && t <= t_max;
}

/// Box corner padded outwards (1 nm plus 1e-9 of the coordinate): far beyond the rounding of the
/// slab test, so a ray that meets a triangle always meets its boxes.
double pad_down(double x) { return x - (1e-9 + 1e-9 * std::abs(x)); }
double pad_up(double x) { return x + (1e-9 + 1e-9 * std::abs(x)); }

double half_area(const Eigen::AlignedBox3d& b) {
  if (b.isEmpty()) return 0.0;
  const Eigen::Vector3d e = b.sizes();
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

int bin_of(double c, double lo, double scale) {
  const int k = static_cast<int>((c - lo) * scale);
  return std::min(std::max(k, 0), kBins - 1);
}

using Array2 = Eigen::Array2d;

/// Both children's boxes of a node at once: entry t of each (t0) and whether the ray's slab
/// interval overlaps [0, t_hi] (t0 <= t1). Branch-free: the ray knows which corner it meets first.
template <class Node>
inline void slab2(const Node& node, const RayFrame& r, double t_hi, Array2& t0, Array2& t1) {
  using Map = Eigen::Map<const Array2, Eigen::Aligned16>;
  const Array2 tx0 = (Map(node.box[r.far[0] ^ 1][0]) - r.o[0]) * r.inv[0];
  const Array2 tx1 = (Map(node.box[r.far[0]][0]) - r.o[0]) * r.inv[0];
  const Array2 ty0 = (Map(node.box[r.far[1] ^ 1][1]) - r.o[1]) * r.inv[1];
  const Array2 ty1 = (Map(node.box[r.far[1]][1]) - r.o[1]) * r.inv[1];
  const Array2 tz0 = (Map(node.box[r.far[2] ^ 1][2]) - r.o[2]) * r.inv[2];
  const Array2 tz1 = (Map(node.box[r.far[2]][2]) - r.o[2]) * r.inv[2];
  t0 = tx0.max(ty0).max(tz0.max(Array2::Zero()));
  t1 = tx1.min(ty1).min(tz1.min(Array2::Constant(t_hi)));
}

}  // namespace

namespace detail {
bool intersect_triangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                        const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c, double t_max, double& t) {
  const RayFrame r = make_ray(origin, dir);
  const double v[3][3] = {{a.x(), a.y(), a.z()}, {b.x(), b.y(), b.z()}, {c.x(), c.y(), c.z()}};
  return hit_triangle(r, v, edge_order(v), t_max, t);
}
}  // namespace detail

struct MeshBvh::Build {
  std::vector<Eigen::AlignedBox3d> box;   // per mesh triangle
  std::vector<Eigen::Vector3d> centroid;  // per mesh triangle
  std::vector<int> item;                  // mesh triangles, permuted into leaf order
};

/// A built subtree: an inner node's index, or a leaf (~first slot, count); and its bounds.
struct MeshBvh::Ref {
  std::int32_t code = 0;
  std::int32_t count = 0;
  Eigen::AlignedBox3d box;
};

MeshBvh::MeshBvh(TriangleMesh mesh) : mesh_(std::move(mesh)) {
  mesh_.check();
  bounds_ = mesh_.bounds();
  const std::size_t n = mesh_.triangles.size();
  if (n == 0) return;
  if (n > static_cast<std::size_t>(kMaxTriangles)) {
    throw InputError("MeshBvh: " + std::to_string(n) + " triangles, more than the 4194304 supported");
  }
  Build b;
  b.box.resize(n);
  b.centroid.resize(n);
  b.item.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i& t = mesh_.triangles[i];
    Eigen::AlignedBox3d box;
    for (int k = 0; k < 3; ++k) box.extend(mesh_.vertices[static_cast<std::size_t>(t[k])]);
    b.box[i] = box;
    b.centroid[i] = box.center();
    b.item[i] = static_cast<int>(i);
  }
  nodes_.reserve(n);
  const Ref root = build_node(b, 0, static_cast<int>(n), 0);
  root_leaf_count_ = root.count;
  tris_.resize(n);
  tri_index_.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    const int i = b.item[s];
    const Eigen::Vector3i& t = mesh_.triangles[static_cast<std::size_t>(i)];
    Triangle& tr = tris_[s];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = mesh_.vertices[static_cast<std::size_t>(t[k])];
      for (int j = 0; j < 3; ++j) tr.v[k][j] = p[j];
    }
    const Eigen::Vector3d a(tr.v[0][0], tr.v[0][1], tr.v[0][2]);
    const Eigen::Vector3d nn = (Eigen::Vector3d(tr.v[1][0], tr.v[1][1], tr.v[1][2]) - a)
                                   .cross(Eigen::Vector3d(tr.v[2][0], tr.v[2][1], tr.v[2][2]) - a);
    for (int j = 0; j < 3; ++j) tr.n[j] = nn[j];
    tr.order = edge_order(tr.v);
    tri_index_[s] = i;
  }
  centre_ = bounds_.center();
  radius_ = 0.5 * bounds_.sizes().norm() * (1.0 + 1e-12) + 1e-9;
}

MeshBvh::Ref MeshBvh::build_node(Build& b, int begin, int end, int depth) {
  ROVERKIT_ASSERT(depth < kStackSize, "MeshBvh too deep");
  Ref ref;
  Eigen::AlignedBox3d cb;
  for (int s = begin; s < end; ++s) {
    const auto i = static_cast<std::size_t>(b.item[static_cast<std::size_t>(s)]);
    ref.box.extend(b.box[i]);
    cb.extend(b.centroid[i]);
  }
  const Eigen::AlignedBox3d& bb = ref.box;
  depth_ = std::max(depth_, depth);
  const int n = end - begin;
  auto make_leaf = [&]() {
    ref.code = ~begin;
    ref.count = n;
    max_leaf_ = std::max(max_leaf_, n);
    return ref;
  };
  if (n == 1) return make_leaf();

  // Binned SAH over the centroids' extent on each axis.
  int best_axis = -1, best_split = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  const double parent_area = half_area(bb);
  if (depth < kSahMaxDepth && parent_area > 0.0) {
    for (int axis = 0; axis < 3; ++axis) {
      const double lo = cb.min()[axis], extent = cb.max()[axis] - lo;
      if (!(extent > 0.0)) continue;
      const double scale = kBins / extent;
      Eigen::AlignedBox3d bin_box[kBins];
      int bin_n[kBins] = {};
      for (int s = begin; s < end; ++s) {
        const auto i = static_cast<std::size_t>(b.item[static_cast<std::size_t>(s)]);
        const int k = bin_of(b.centroid[i][axis], lo, scale);
        bin_box[k].extend(b.box[i]);
        ++bin_n[k];
      }
      double right_area[kBins] = {};
      int right_n[kBins] = {};
      Eigen::AlignedBox3d acc;
      int count = 0;
      for (int k = kBins - 1; k > 0; --k) {
        acc.extend(bin_box[k]);
        count += bin_n[k];
        right_area[k] = half_area(acc);
        right_n[k] = count;
      }
      acc.setEmpty();
      count = 0;
      for (int k = 1; k < kBins; ++k) {
        acc.extend(bin_box[k - 1]);
        count += bin_n[k - 1];
        if (count == 0 || right_n[k] == 0) continue;
        const double cost = half_area(acc) * count + right_area[k] * right_n[k];
        if (cost < best_cost) {
          best_cost = cost;
          best_axis = axis;
          best_split = k;
        }
      }
    }
  }
  int mid = begin;
  if (best_axis >= 0) {
    const double split_cost = kTraversalCost + best_cost / parent_area;
    if (n <= kMaxLeaf && static_cast<double>(n) <= split_cost) return make_leaf();
    const double lo = cb.min()[best_axis];
    const double scale = kBins / (cb.max()[best_axis] - lo);
    auto first = b.item.begin() + begin, last = b.item.begin() + end;
    mid = static_cast<int>(std::partition(first, last, [&](int i) {
                             return bin_of(b.centroid[static_cast<std::size_t>(i)][best_axis], lo, scale) < best_split;
                           }) - b.item.begin());
  } else {
    if (n <= kMaxLeaf) return make_leaf();
    // No SAH split (centroids coincide, or deep): halve by centroid along the widest axis.
    Eigen::Index axis = 0;
    const Eigen::Vector3d extent = cb.sizes().maxCoeff() > 0.0 ? cb.sizes() : bb.sizes();
    extent.maxCoeff(&axis);
    mid = begin + n / 2;
    std::nth_element(b.item.begin() + begin, b.item.begin() + mid, b.item.begin() + end, [&](int i, int j) {
      const double ci = b.centroid[static_cast<std::size_t>(i)][axis];
      const double cj = b.centroid[static_cast<std::size_t>(j)][axis];
      return ci < cj || (ci == cj && i < j);
    });
  }
  const auto index = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  const Ref children[2] = {build_node(b, begin, mid, depth + 1), build_node(b, mid, end, depth + 1)};
  Node& node = nodes_[static_cast<std::size_t>(index)];
  for (int c = 0; c < 2; ++c) {
    for (int k = 0; k < 3; ++k) {
      node.box[0][k][c] = pad_down(children[c].box.min()[k]);
      node.box[1][k][c] = pad_up(children[c].box.max()[k]);
    }
    node.child[c] = children[c].code;
    node.count[c] = children[c].count;
  }
  ref.code = index;
  ref.count = 0;
  return ref;
}

template <bool kAnyHit>
bool MeshBvh::traverse(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max,
                       double& t_best, int& slot_best) const {
  if (tris_.empty()) return false;
  // Bounding sphere first: no division; a NaN anywhere fails these tests too.
  const Eigen::Vector3d c = centre_ - origin;
  const double tca = c.dot(dir);
  const double cc = c.squaredNorm();
  if (!(cc - tca * tca <= radius_ * radius_ + 1e-12 * cc) || !(tca >= -radius_) ||
      !(tca - radius_ <= t_max) || !(t_max >= 0.0)) {
    return false;
  }
  const RayFrame r = make_ray(origin, dir);
  t_best = t_max;
  slot_best = -1;
  int index_best = INT_MAX;
  // Tests a leaf's triangles; true when an any-hit query is answered.
  auto leaf = [&](std::int32_t code, std::int32_t count) {
    for (int s = ~code, e = ~code + count; s < e; ++s) {
      double t = 0.0;
      const Triangle& tr = tris_[static_cast<std::size_t>(s)];
      if (!hit_triangle(r, tr.v, tr.order, t_best, t)) continue;
      if (kAnyHit) {
        t_best = t;
        slot_best = s;
        return true;
      }
      const int i = tri_index_[static_cast<std::size_t>(s)];
      if (t < t_best || i < index_best) {  // t <= t_best here; equal t: the lower index
        t_best = t;
        index_best = i;
        slot_best = s;
      }
    }
    return false;
  };
  if (root_leaf_count_ > 0) {
    leaf(~0, root_leaf_count_);
    return slot_best >= 0;
  }

  struct Entry {
    std::int32_t node;
    double t;
  } stack[kStackSize];
  int sp = 0;
  std::int32_t node = 0;
  for (;;) {
    const Node& nd = nodes_[static_cast<std::size_t>(node)];
    Array2 t0, t1;
    slab2(nd, r, t_best, t0, t1);
    bool hit[2] = {t0[0] <= t1[0], t0[1] <= t1[1]};
    const int near = t0[1] < t0[0] ? 1 : 0;
    // Leaf children now, the nearer first.
    for (const int ch : {near, near ^ 1}) {
      if (hit[ch] && nd.count[ch] > 0) {
        hit[ch] = false;
        if (t0[ch] <= t_best && leaf(nd.child[ch], nd.count[ch])) return true;
      }
    }
    hit[0] = hit[0] && t0[0] <= t_best;
    hit[1] = hit[1] && t0[1] <= t_best;
    if (hit[0] && hit[1]) {
      stack[sp++] = {nd.child[near ^ 1], t0[near ^ 1]};
      node = nd.child[near];
      continue;
    }
    if (hit[0] || hit[1]) {
      node = nd.child[hit[0] ? 0 : 1];
      continue;
    }
    for (;;) {  // the next pending node still nearer than the best hit
      if (sp == 0) return slot_best >= 0;
      const Entry& e = stack[--sp];
      if (e.t <= t_best) {
        node = e.node;
        break;
      }
    }
  }
}

bool MeshBvh::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max,
                        MeshHit& hit) const {
  double t = 0.0;
  int slot = -1;
  if (!traverse<false>(origin, dir, t_max, t, slot)) return false;
  const Triangle& tr = tris_[static_cast<std::size_t>(slot)];
  Eigen::Vector3d n(tr.n[0], tr.n[1], tr.n[2]);
  n.normalize();
  if (n.dot(dir) > 0.0) n = -n;
  hit.t = t;
  hit.normal = n;
  hit.triangle = tri_index_[static_cast<std::size_t>(slot)];
  hit.albedo = mesh_.albedo[static_cast<std::size_t>(hit.triangle)];
  return true;
}

bool MeshBvh::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max) const {
  double t = 0.0;
  int slot = -1;
  return traverse<true>(origin, dir, t_max, t, slot);
}

}  // namespace roverkit::sim
