#pragma once
/// @file Triangle meshes for the simulated world's objects (issue 3): a plain indexed mesh with one
/// albedo per triangle, closed primitives to build models from, an ascii PLY writer, and an
/// area-uniform surface sampler that turns a model into a point cloud (the a-priori models of the
/// goal issue). Metres; every primitive is built in its own frame and placed with append(..., T).
///
/// Winding: every triangle is counter-clockwise seen from outside, so (v1 - v0) x (v2 - v0) points
/// out of the solid. The closed primitives share their vertices between faces: each edge belongs to
/// exactly two triangles, which traverse it in opposite directions (a closed 2-manifold).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "roverkit/core/range_map.hpp"

namespace roverkit::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;   ///< positions [m]
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices, counter-clockwise seen from outside
  std::vector<float> albedo;               ///< one per triangle, 0..1

  std::size_t triangle_count() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }

  /// Appends `other` with its vertices mapped by T (p_this = T * p_other). A T with a reflection
  /// (det < 0) flips the appended triangles' winding so that they still face outwards.
  void append(const TriangleMesh& other, const Eigen::Isometry3d& T = Eigen::Isometry3d::Identity());
  /// A copy with every vertex mapped by T (same rule for reflections as append).
  TriangleMesh transformed(const Eigen::Isometry3d& T) const;

  /// Axis-aligned bounds of the vertices that triangles use; an empty box for an empty mesh.
  Eigen::AlignedBox3d bounds() const;
  /// Sum of the triangle areas [m^2].
  double surface_area() const;
  /// Signed volume enclosed [m^3] (divergence theorem); positive for a closed, outward-wound mesh.
  double signed_volume() const;
  /// Unit normal of triangle i, (v1 - v0) x (v2 - v0) normalised; zero for a degenerate one.
  Eigen::Vector3d triangle_normal(std::size_t i) const;

  /// Throws InputError when an index is out of range, albedo's size differs from the triangle
  /// count, an albedo is outside [0, 1] (or NaN), or a vertex is not finite.
  void check() const;
};

// --- Closed primitives, each centred on its own origin ---------------------------------------

/// Box of size (x, y, z) [m], centred: 8 vertices, 12 triangles.
TriangleMesh make_box(const Eigen::Vector3d& size_m, float albedo);
/// Cylinder along z, centred (z from -length/2 to +length/2), capped; `segments` >= 3 facets
/// around. Vertices lie on the circle of `radius_m` at angles 2 pi k / segments from +x, so with
/// segments a multiple of 4 there is a vertex exactly at +-x and +-y (a wheel turned to axis y then
/// touches z = -radius exactly). 4 * segments triangles.
TriangleMesh make_cylinder(double radius_m, double length_m, int segments, float albedo);
/// Frustum along z, centred, radius `bottom_radius_m` at z = -length/2 and `top_radius_m` at
/// +length/2; a top radius of 0 makes a cone (a single apex vertex, no top cap). Radii >= 0, not
/// both 0.
TriangleMesh make_frustum(double bottom_radius_m, double top_radius_m, double length_m,
                          int segments, float albedo);
/// Prism: the convex polygon `outline_m` (xy, counter-clockwise seen from +z, >= 3 corners)
/// extruded from z = 0 to z = height_m. Caps are fans from the first corner.
TriangleMesh make_prism(const std::vector<Eigen::Vector2d>& outline_m, double height_m, float albedo);
/// Tube of circular cross-section (`segments` facets, radius `radius_m`) swept along the polyline
/// `path_m` (>= 2 points, no zero-length or reversing segments), with mitred joints (each joint's
/// ring lies in the plane bisecting its two segments, so the tube stays straight between points)
/// and flat end caps.
TriangleMesh make_tube(const std::vector<Eigen::Vector3d>& path_m, double radius_m, int segments,
                       float albedo);
/// A U-shaped handle in the xz-plane, built with make_tube: two legs standing on z = 0 at
/// x = +-(width/2 - bar/2), joined at the top by a bar along x whose top is at z = height_m;
/// the corners are bent with centre-line radius `bend_radius_m` (0 for sharp mitres) in
/// `bend_steps` straight pieces. `width_m` is the outer width, `bar_diameter_m` the bar's
/// thickness. The top bar's centre line is at z = height_m - bar_diameter_m / 2.
TriangleMesh make_u_handle(double width_m, double height_m, double bar_diameter_m,
                           double bend_radius_m, int bend_steps, int segments, float albedo);
/// Flat disk in the plane z = 0 facing +z (one-sided, open: not a solid), `segments` >= 3.
TriangleMesh make_disk(double radius_m, int segments, float albedo);

// --- Files and point clouds ------------------------------------------------------------------

/// Writes the mesh as ascii PLY (atomically): element vertex with double x, y, z, element face with
/// `list uchar int vertex_indices` and `float albedo`. Numbers are shortest round-trip text, so
/// the same mesh always gives the same bytes. Throws InputError for a mesh that fails check(),
/// OutputError when the file cannot be written.
void write_mesh_ply(const TriangleMesh& mesh, const std::filesystem::path& path);

/// Points sampled on the surface in double precision, with the triangle each came from.
struct MeshSurfaceSamples {
  std::vector<Eigen::Vector3d> points;  ///< [m], in the mesh's frame
  std::vector<int> triangles;           ///< index of the source triangle, per point
};

/// Area-uniform random points on the mesh surface: round(area / spacing^2) points (one per
/// spacing^2 of area), each on a triangle picked with probability proportional to its area, at a
/// uniform position inside it. Deterministic: the same mesh, spacing and seed give the same points
/// (std::mt19937_64 and our own int-to-double mapping; no std::*_distribution). Every face counts,
/// including faces hidden inside a union of touching parts. Throws InputError for a spacing that is
/// not > 0 and finite, or more than 1e8 points.
MeshSurfaceSamples sample_mesh_points(const TriangleMesh& mesh, double spacing_m, std::uint64_t seed);
/// The same points as a range map (frame "model"): points rounded to float, intensity = the
/// source triangle's albedo (0..1, not a 0..255 grey value), sigma = 0.
RangeMap sample_mesh_surface(const TriangleMesh& mesh, double spacing_m, std::uint64_t seed);

}  // namespace roverkit::sim
