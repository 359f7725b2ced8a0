#pragma once
/// @file Ray casting against a triangle mesh (issue 3): a bounding-volume hierarchy built once per
/// mesh, for the stereo renderer (one ray per pixel, nearest of the terrain and every object) and
/// shadow rays. Build the BVH of a mesh already placed in the frame the rays are in
/// (mesh.transformed(T_map_object)), so a ray needs no transform.
///
/// The tree: binned surface-area-heuristic splits (16 bins per axis), leaves of at most 4
/// triangles, one flat depth-first array of inner nodes, each holding its two children's boxes
/// (double, padded outwards by 1 nm + 1e-9 relative, so no rounding in the box test can lose a
/// triangle) for one 2-wide slab test with a precomputed inverse direction; leaves are tested as
/// soon as their box is, inner children nearer first, the farther one skipped once a nearer hit
/// is found.
/// A ray is first tested against the mesh's bounding sphere (no division), so rays that pass
/// the object by cost a few nanoseconds.
///
/// The ray-triangle test is watertight (Woop, Benthin & Wald, "Watertight ray/triangle
/// intersection", JCGT 2013), in double precision: the vertices, relative to the ray origin, are
/// sheared into the ray's own frame (the ray becomes the z axis), and the three barycentric
/// coordinates are the 2-D edge functions of that projection -- Möller–Trumbore's scalar triple
/// products, computed so that each depends only on the ray and its edge's two end points. Every
/// edge function is evaluated with its end points in one canonical order (lexicographic in their
/// coordinates), so the two triangles sharing an edge compute exactly opposite values, even where
/// the compiler contracts a*b - c*d into a fused multiply-add. The edge rule: a point exactly on
/// an edge (value 0) belongs to both triangles, so a ray through a shared edge or vertex of a
/// closed mesh never slips between them; it may hit both at (nearly) the same t, and the nearer
/// one wins, the lower triangle index on a tie. (Plain Möller–Trumbore computes a shared edge's
/// coordinate from different vertices in the two triangles, and leaks there.) Nothing is culled:
/// back faces are hit too.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "roverkit/sim/triangle_mesh.hpp"

namespace roverkit::sim {

struct MeshHit {
  double t = 0.0;                                    ///< distance along the unit ray [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< unit geometric normal, facing against the ray
  float albedo = 0.0f;                               ///< the triangle's albedo, 0..1
  int triangle = -1;                                 ///< index into mesh().triangles
};

namespace detail {
/// The ray-triangle test MeshBvh uses (see the file comment), exposed for brute-force checks:
/// true when the ray origin + t dir meets triangle (a, b, c) at 0 <= t <= t_max; sets t.
bool intersect_triangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                        const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c, double t_max, double& t);
}  // namespace detail

class MeshBvh {
 public:
  /// Builds the hierarchy (deterministic). Throws InputError for a mesh that fails check().
  /// An empty mesh is allowed: every ray misses.
  explicit MeshBvh(TriangleMesh mesh);

  /// Nearest hit of origin + t dir (dir a unit vector; rays are not normalised here) with
  /// 0 <= t <= t_max. Returns false on a miss and leaves `hit` alone. A non-finite ray misses.
  /// A ray starting on the surface may hit it at t ~ 0: start shadow rays a little off it.
  /// Thread-safe (const, no caches).
  bool intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max,
                 MeshHit& hit) const;
  /// Whether any triangle meets the ray at 0 <= t <= t_max (stops at the first one found).
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max) const;

  const TriangleMesh& mesh() const { return mesh_; }
  /// Bounds of the mesh (exact, double); an empty box for an empty mesh.
  Eigen::AlignedBox3d bounds() const { return bounds_; }

  /// Tree statistics, for tests and benchmarks: inner nodes, leaf depth, largest leaf.
  std::size_t node_count() const { return nodes_.size(); }
  int depth() const { return depth_; }
  int max_leaf_size() const { return max_leaf_; }

 private:
  /// An inner node holds its two children's boxes side by side, so one 2-wide test (SSE2/NEON
  /// through Eigen) checks both.
  struct alignas(16) Node {
    double box[2][3][2];     ///< [min, max][axis][left, right child], padded outwards
    std::int32_t child[2];   ///< >= 0: an inner node; < 0: a leaf, ~child its first triangle slot
    std::int32_t count[2];   ///< triangles of a leaf child; 0 for an inner one
  };
  struct Triangle {
    double v[3][3];       ///< vertices a, b, c
    double n[3];          ///< (b - a) x (c - a)
    std::uint32_t order;  ///< bit k: edge k's end points are in canonical order (see .cpp)
  };
  struct Build;
  struct Ref;

  template <bool kAnyHit>
  bool traverse(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max,
                double& t_best, int& slot_best) const;
  Ref build_node(Build& b, int begin, int end, int depth);

  TriangleMesh mesh_;
  Eigen::AlignedBox3d bounds_;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();  ///< bounding sphere
  double radius_ = -1.0;
  std::vector<Node> nodes_;     ///< inner nodes; nodes_[0] is the root unless the root is a leaf
  std::int32_t root_leaf_count_ = 0;  ///< > 0 when the whole tree is one leaf (<= 4 triangles)
  std::vector<Triangle> tris_;  ///< in leaf order
  std::vector<int> tri_index_;  ///< mesh triangle of each slot
  int depth_ = 0;
  int max_leaf_ = 0;
};

}  // namespace roverkit::sim
