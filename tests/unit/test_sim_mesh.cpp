// Unit tests of triangle meshes and their ray caster (issue 3): primitives (closed, outward wound,
// exact sizes), append/transform, PLY output, surface sampling, and MeshBvh (analytic hits on a
// box and a cylinder, watertightness on shared edges and vertices, agreement with brute force,
// occlusion, the tree's shape, and a printed micro-timing).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/sim/mesh_bvh.hpp"
#include "roverkit/sim/triangle_mesh.hpp"
#include "temp_dir.hpp"

namespace roverkit::sim {
namespace {

using roverkit::testing::expect_input_error;
using roverkit::testing::read_file;
using roverkit::testing::TempDir;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

/// Expects an InputError whose message contains `part`.
template <class F>
void expect_input_error_containing(F&& f, const std::string& part) {
  const InputError e = expect_input_error(std::forward<F>(f));
  EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
}

// --- helpers ---------------------------------------------------------------------------------

const Vector3d& vtx(const TriangleMesh& m, std::size_t tri, int k) {
  return m.vertices[static_cast<std::size_t>(m.triangles[tri][k])];
}

/// Every directed edge (by vertex position) appears exactly once and its reverse exactly once:
/// a closed surface with consistent winding. Returns a description of the first defect, or "".
std::string closed_manifold_defect(const TriangleMesh& m) {
  auto key = [](const Vector3d& p) { return std::make_tuple(p.x(), p.y(), p.z()); };
  using Key = decltype(key(Vector3d()));
  std::map<std::pair<Key, Key>, int> edges;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) ++edges[{key(vtx(m, i, k)), key(vtx(m, i, (k + 1) % 3))}];
  }
  for (const auto& [e, n] : edges) {
    if (n != 1) return "a directed edge appears " + std::to_string(n) + " times";
    const auto it = edges.find({e.second, e.first});
    if (it == edges.end()) return "an edge has no opposite (open surface or flipped triangle)";
  }
  return "";
}

/// Normals of a convex solid point away from its centre.
bool normals_point_out(const TriangleMesh& m, const Vector3d& centre) {
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    const Vector3d c = (vtx(m, i, 0) + vtx(m, i, 1) + vtx(m, i, 2)) / 3.0;
    if (!(m.triangle_normal(i).dot(c - centre) > 0.0)) return false;
  }
  return true;
}

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vector3d closest_on_triangle(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double distance_to_mesh(const TriangleMesh& m, const Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    best = std::min(best, (closest_on_triangle(p, vtx(m, i, 0), vtx(m, i, 1), vtx(m, i, 2)) - p).norm());
  }
  return best;
}

/// Nearest hit over all triangles with the same predicate (ties: the lower index).
bool brute_force(const TriangleMesh& m, const Vector3d& o, const Vector3d& d, double t_max, double& t,
                 int& tri) {
  tri = -1;
  t = t_max;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    double ti = 0.0;
    if (detail::intersect_triangle(o, d, vtx(m, i, 0), vtx(m, i, 1), vtx(m, i, 2), t, ti) &&
        (tri < 0 || ti < t)) {
      t = ti;
      tri = static_cast<int>(i);
    }
  }
  return tri >= 0;
}

/// Textbook Möller–Trumbore (no epsilon, both faces): only to show what the watertight test fixes.
bool moller_trumbore(const Vector3d& o, const Vector3d& d, const Vector3d& a, const Vector3d& b,
                     const Vector3d& c, double& t) {
  const Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (det == 0.0) return false;
  const double inv = 1.0 / det;
  const Vector3d s = o - a;
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  t = e2.dot(q) * inv;
  return t >= 0.0;
}

/// Icosphere: an icosahedron subdivided `levels` times, vertices on the unit sphere, outward wound.
TriangleMesh icosphere(int levels) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  for (const auto& p : std::vector<Vector3d>{{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                             {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                             {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}}) {
    m.vertices.push_back(p.normalized());
  }
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices.push_back((m.vertices[static_cast<std::size_t>(a)] + m.vertices[static_cast<std::size_t>(b)]).normalized());
      return mid[key] = static_cast<int>(m.vertices.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const Eigen::Vector3i& t : m.triangles) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.insert(next.end(), {{t[0], a, c}, {t[1], b, a}, {t[2], c, b}, {a, b, c}});
    }
    m.triangles = next;
  }
  m.albedo.assign(m.triangles.size(), 0.5f);
  return m;
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

Vector3d random_unit(std::mt19937_64& rng) {
  for (;;) {
    const Vector3d v(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    const double n = v.norm();
    if (n > 0.1 && n <= 1.0) return v / n;
  }
}

Vector3d random_in_ball(std::mt19937_64& rng, const Vector3d& c, double r) {
  for (;;) {
    const Vector3d v(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    if (v.squaredNorm() <= 1.0) return c + r * v;
  }
}

Eigen::Isometry3d random_pose(std::mt19937_64& rng, double max_shift) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(uniform(rng, 0, kPi), random_unit(rng)).toRotationMatrix();
  T.translation() = Vector3d(uniform(rng, -max_shift, max_shift), uniform(rng, -max_shift, max_shift),
                             uniform(rng, -max_shift, max_shift));
  return T;
}

// --- Primitives ------------------------------------------------------------------------------

TEST(MeshPrimitives, BoxIsClosedOutwardAndExact) {
  const TriangleMesh m = make_box(Vector3d(1.0, 2.0, 3.0), 0.25f);
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.triangle_count(), 12u);
  EXPECT_EQ(closed_manifold_defect(m), "");
  EXPECT_TRUE(normals_point_out(m, Vector3d::Zero()));
  EXPECT_DOUBLE_EQ(m.signed_volume(), 6.0);
  EXPECT_DOUBLE_EQ(m.surface_area(), 2.0 * (2.0 + 6.0 + 3.0));
  EXPECT_EQ(m.bounds().min(), Vector3d(-0.5, -1.0, -1.5));
  EXPECT_EQ(m.bounds().max(), Vector3d(0.5, 1.0, 1.5));
  for (const float a : m.albedo) EXPECT_EQ(a, 0.25f);
}

TEST(MeshPrimitives, CylinderFrustumConeAreClosedWithPolygonVolumes) {
  const int n = 24;
  const double r = 0.1, L = 0.08;
  const double ring_area = 0.5 * n * r * r * std::sin(2.0 * kPi / n);  // the n-gon's area
  const TriangleMesh cyl = make_cylinder(r, L, n, 0.1f);
  EXPECT_EQ(cyl.triangle_count(), static_cast<std::size_t>(4 * n));
  EXPECT_EQ(closed_manifold_defect(cyl), "");
  EXPECT_TRUE(normals_point_out(cyl, Vector3d::Zero()));
  EXPECT_NEAR(cyl.signed_volume(), ring_area * L, 1e-15);
  // Vertices at the quarter turns are exact: the extremes are exactly +-r and +-L/2.
  EXPECT_EQ(cyl.bounds().min(), Vector3d(-r, -r, -L / 2));
  EXPECT_EQ(cyl.bounds().max(), Vector3d(r, r, L / 2));

  const double r2 = 0.04, a2 = 0.5 * n * r2 * r2 * std::sin(2.0 * kPi / n);
  const TriangleMesh fr = make_frustum(r, r2, L, n, 0.3f);
  EXPECT_EQ(closed_manifold_defect(fr), "");
  EXPECT_TRUE(normals_point_out(fr, Vector3d::Zero()));
  EXPECT_NEAR(fr.signed_volume(), L / 3.0 * (ring_area + a2 + std::sqrt(ring_area * a2)), 1e-15);

  for (const auto& cone : {make_frustum(r, 0.0, L, n, 0.3f), make_frustum(0.0, r, L, n, 0.3f)}) {
    EXPECT_EQ(cone.triangle_count(), static_cast<std::size_t>(2 * n));
    EXPECT_EQ(closed_manifold_defect(cone), "");
    EXPECT_TRUE(normals_point_out(cone, Vector3d::Zero()));
    EXPECT_NEAR(cone.signed_volume(), ring_area * L / 3.0, 1e-15);
  }
}

TEST(MeshPrimitives, PrismTubeAndHandleAreClosed) {
  const std::vector<Eigen::Vector2d> hexagon{{1, 0}, {0.5, 0.8}, {-0.5, 0.8}, {-1, 0}, {-0.5, -0.8}, {0.5, -0.8}};
  const TriangleMesh prism = make_prism(hexagon, 0.5, 0.6f);
  EXPECT_EQ(closed_manifold_defect(prism), "");
  EXPECT_TRUE(normals_point_out(prism, Vector3d(0, 0, 0.25)));
  EXPECT_NEAR(prism.signed_volume(), (2.0 * 0.8 * 2.0 - 0.5 * 0.8 * 2.0) * 0.5, 1e-15);  // area 2.4 * h

  // A straight tube is a cylinder of the same cross-section.
  const TriangleMesh tube = make_tube({Vector3d(0, 0, -0.5), Vector3d(0, 0, 0.5)}, 0.1, 16, 0.5f);
  EXPECT_EQ(closed_manifold_defect(tube), "");
  EXPECT_NEAR(tube.signed_volume(), make_cylinder(0.1, 1.0, 16, 0.5f).signed_volume(), 1e-15);

  // Mitred joints keep the tube straight: an L-shaped tube's volume is that of its two legs'
  // centre-line lengths (a mitred corner adds and removes the same wedge).
  const double r = 0.01;
  const TriangleMesh ell = make_tube({Vector3d(0, 0, 0), Vector3d(0, 0, 0.1), Vector3d(0.1, 0, 0.1)}, r, 8, 0.5f);
  EXPECT_EQ(closed_manifold_defect(ell), "");
  const double section = 0.5 * 8 * r * r * std::sin(2.0 * kPi / 8);
  EXPECT_NEAR(ell.signed_volume(), section * 0.2, 1e-15);

  for (const double bend : {0.0, 0.006}) {
    const TriangleMesh u = make_u_handle(0.06, 0.03, 0.01, bend, 3, 8, 0.7f);
    EXPECT_EQ(closed_manifold_defect(u), "") << "bend " << bend;
    EXPECT_GT(u.signed_volume(), 0.0);
    const Eigen::AlignedBox3d b = u.bounds();
    EXPECT_NEAR(b.min().x(), -0.03, 1e-15);
    EXPECT_NEAR(b.max().x(), 0.03, 1e-15);
    EXPECT_NEAR(b.max().z(), 0.03, 1e-15);  // top of the bar
    EXPECT_NEAR(b.min().z(), 0.0, 1e-15);   // leg ends
    EXPECT_NEAR(b.max().y(), 0.005, 1e-15);
  }
}

TEST(MeshPrimitives, DiskFacesUp) {
  const TriangleMesh d = make_disk(0.5, 32, 0.9f);
  EXPECT_EQ(d.triangle_count(), 32u);
  for (std::size_t i = 0; i < d.triangle_count(); ++i) EXPECT_NEAR(d.triangle_normal(i).z(), 1.0, 1e-15);
  EXPECT_NEAR(d.surface_area(), 0.5 * 32 * 0.25 * std::sin(2.0 * kPi / 32), 1e-15);
  EXPECT_DOUBLE_EQ(d.signed_volume(), 0.0);  // in the plane z = 0
}

TEST(MeshPrimitives, AppendOffsetsIndicesAndTransformKeepsOrientation) {
  TriangleMesh m = make_box(Vector3d(1, 1, 1), 0.2f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Vector3d(3, 0, 0);
  T.linear() = Eigen::AngleAxisd(0.3, Vector3d::UnitZ()).toRotationMatrix();
  m.append(make_cylinder(0.5, 1.0, 8, 0.7f), T);
  EXPECT_EQ(m.vertices.size(), 8u + 18u);
  EXPECT_EQ(m.triangle_count(), 12u + 32u);
  EXPECT_EQ(m.albedo.size(), m.triangle_count());
  EXPECT_EQ(m.albedo.back(), 0.7f);
  EXPECT_EQ(m.triangles[12].minCoeff(), 8);  // appended indices start after the box's vertices
  EXPECT_NO_THROW(m.check());
  EXPECT_EQ(closed_manifold_defect(m), "");
  EXPECT_NEAR(m.signed_volume(), 1.0 + make_cylinder(0.5, 1.0, 8, 0.7f).signed_volume(), 1e-14);
  EXPECT_NEAR(m.bounds().max().x(), 3.0 + 0.5 * std::cos(0.3), 1e-12);  // the vertex at 0.3 rad

  // A reflection keeps the triangles facing out (the winding is flipped).
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.linear() = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();
  const TriangleMesh mirrored = make_box(Vector3d(1, 2, 3), 0.2f).transformed(M);
  EXPECT_DOUBLE_EQ(mirrored.signed_volume(), 6.0);
  EXPECT_EQ(closed_manifold_defect(mirrored), "");
}

TEST(MeshPrimitives, BadInputIsAnInputError) {
  expect_input_error_containing([] { make_box(Vector3d(1, -1, 1), 0.5f); }, "size");
  expect_input_error_containing([] { make_box(Vector3d(1, 1, 1), 1.5f); }, "albedo");
  expect_input_error_containing([] { make_cylinder(0.1, 0.1, 2, 0.5f); }, "segments");
  expect_input_error_containing([] { make_frustum(0.0, 0.0, 1.0, 8, 0.5f); }, "radii");
  expect_input_error_containing([] { make_prism({{0, 0}, {0, 1}, {1, 0}}, 1.0, 0.5f); }, "counter-clockwise");
  expect_input_error_containing([] { make_tube({Vector3d(0, 0, 0), Vector3d(0, 0, 0)}, 0.1, 8, 0.5f); }, "zero-length");
  expect_input_error_containing([] { make_u_handle(0.06, 0.03, 0.01, 0.03, 3, 8, 0.5f); }, "bend radius");
  TriangleMesh m = make_box(Vector3d(1, 1, 1), 0.5f);
  m.triangles[3][1] = 8;
  expect_input_error_containing([&] { m.check(); }, "out of range");
  m = make_box(Vector3d(1, 1, 1), 0.5f);
  m.albedo.pop_back();
  expect_input_error_containing([&] { MeshBvh{m}; }, "albedo values");
  m = make_box(Vector3d(1, 1, 1), 0.5f);
  m.albedo[0] = std::numeric_limits<float>::quiet_NaN();
  expect_input_error_containing([&] { m.check(); }, "outside [0, 1]");
}

// --- PLY -------------------------------------------------------------------------------------

TEST(MeshPly, WritesVerticesFacesAndAlbedoThatRoundTrip) {
  const TempDir dir;
  TriangleMesh m = make_cylinder(0.1, 0.3, 6, 0.55f);
  m.append(make_box(Vector3d(0.1, 0.2, 0.3), 0.1f));
  write_mesh_ply(m, dir / "m.ply");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"m.ply"});  // no temporary left behind
  std::istringstream in(read_file(dir / "m.ply"));
  std::string line, header;
  while (std::getline(in, line) && line != "end_header") header += line + "\n";
  EXPECT_EQ(header,
            "ply\nformat ascii 1.0\ncomment roverkit triangle mesh, metres; face albedo 0..1\n"
            "element vertex " + std::to_string(m.vertices.size()) + "\n"
            "property double x\nproperty double y\nproperty double z\n"
            "element face " + std::to_string(m.triangle_count()) + "\n"
            "property list uchar int vertex_indices\nproperty float albedo\n");
  for (const Vector3d& p : m.vertices) {
    double x = 0, y = 0, z = 0;
    ASSERT_TRUE(in >> x >> y >> z);
    EXPECT_EQ(Vector3d(x, y, z), p);  // shortest round-trip text: exact
  }
  for (std::size_t i = 0; i < m.triangle_count(); ++i) {
    int n = 0, a = 0, b = 0, c = 0;
    float albedo = 0;
    ASSERT_TRUE(in >> n >> a >> b >> c >> albedo);
    EXPECT_EQ(n, 3);
    EXPECT_EQ(Eigen::Vector3i(a, b, c), m.triangles[i]);
    EXPECT_EQ(albedo, m.albedo[i]);
  }
  EXPECT_FALSE(in >> line);  // nothing after the faces

  // roverkit's own reader takes the file as a point cloud (the vertices).
  const RangeMap cloud = io::read_range_map((dir / "m.ply").string());
  ASSERT_EQ(cloud.size(), m.vertices.size());
  EXPECT_NEAR(cloud.points(2, 0), static_cast<float>(m.vertices[0].z()), 1e-7f);

  // Same mesh, same bytes.
  write_mesh_ply(m, dir / "again.ply");
  EXPECT_EQ(read_file(dir / "again.ply"), read_file(dir / "m.ply"));
}

// --- Surface sampling ------------------------------------------------------------------------

TEST(MeshSampling, CountOnSurfaceAreaUniformAndDeterministic) {
  // A box with faces of three different areas, plus a tilted cylinder.
  TriangleMesh m = make_box(Vector3d(0.10, 0.04, 0.02), 0.3f);
  const std::size_t box_triangles = m.triangle_count();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Vector3d(0.2, 0.0, 0.0);
  T.linear() = Eigen::AngleAxisd(0.7, Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  m.append(make_cylinder(0.03, 0.05, 16, 0.9f), T);
  const double spacing = 0.002;
  const MeshSurfaceSamples s = sample_mesh_points(m, spacing, 42);
  const double expected = m.surface_area() / (spacing * spacing);
  EXPECT_NEAR(static_cast<double>(s.points.size()), expected, 0.05 * expected);
  ASSERT_EQ(s.triangles.size(), s.points.size());

  double worst = 0.0;
  for (std::size_t i = 0; i < s.points.size(); i += 7) worst = std::max(worst, distance_to_mesh(m, s.points[i]));
  EXPECT_LT(worst, 1e-9);

  // Area-uniform: each face of the box gets its share of the points (the +-x, +-y, +-z faces).
  std::vector<double> count(3, 0.0);
  std::size_t on_box = 0;
  for (const int t : s.triangles) {
    if (static_cast<std::size_t>(t) >= box_triangles) continue;
    ++on_box;
    const Vector3d n = m.triangle_normal(static_cast<std::size_t>(t)).cwiseAbs();
    Eigen::Index axis = 0;
    n.maxCoeff(&axis);
    count[static_cast<std::size_t>(axis)] += 1.0;
  }
  const double box_area = 2.0 * (0.04 * 0.02 + 0.10 * 0.02 + 0.10 * 0.04);
  const double share[3] = {2.0 * 0.04 * 0.02 / box_area, 2.0 * 0.10 * 0.02 / box_area, 2.0 * 0.10 * 0.04 / box_area};
  for (int k = 0; k < 3; ++k) {
    const double expect_n = share[k] * static_cast<double>(on_box);
    EXPECT_NEAR(count[static_cast<std::size_t>(k)], expect_n, 4.0 * std::sqrt(expect_n)) << "axis " << k;
  }

  // Deterministic per seed; another seed, other points.
  const MeshSurfaceSamples again = sample_mesh_points(m, spacing, 42);
  EXPECT_EQ(again.points, s.points);
  EXPECT_EQ(again.triangles, s.triangles);
  const MeshSurfaceSamples other = sample_mesh_points(m, spacing, 43);
  EXPECT_EQ(other.points.size(), s.points.size());
  EXPECT_NE(other.points, s.points);

  // The range map: float points, intensity = albedo, sigma 0.
  const RangeMap map = sample_mesh_surface(m, spacing, 42);
  ASSERT_EQ(map.size(), s.points.size());
  EXPECT_NO_THROW(map.check_consistent());
  EXPECT_EQ(map.frame, "model");
  for (std::size_t i = 0; i < map.size(); ++i) {
    ASSERT_LT((map.points.col(static_cast<Eigen::Index>(i)).cast<double>() - s.points[i]).norm(), 1e-7);
    ASSERT_EQ(map.intensity[i], m.albedo[static_cast<std::size_t>(s.triangles[i])]);
    ASSERT_EQ(map.sigma[i], 0.0f);
  }
}

TEST(MeshSampling, BadSpacingIsAnInputError) {
  const TriangleMesh m = make_box(Vector3d(1, 1, 1), 0.5f);
  expect_input_error_containing([&] { sample_mesh_points(m, 0.0, 1); }, "spacing_m");
  expect_input_error_containing([&] { sample_mesh_points(m, std::nan(""), 1); }, "spacing_m");
  expect_input_error_containing([&] { sample_mesh_points(m, 1e-5, 1); }, "1e8");
  EXPECT_EQ(sample_mesh_surface(TriangleMesh{}, 0.01, 1).size(), 0u);
}

// --- MeshBvh ---------------------------------------------------------------------------------

TEST(MeshBvh, UnitBoxAnalyticHitsFromOutsideAndInside) {
  const MeshBvh bvh(make_box(Vector3d(1, 1, 1), 0.5f));
  std::mt19937_64 rng(1);
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    // From outside: a random origin on a sphere of radius 3, towards a random point of the box.
    const Vector3d o = 3.0 * random_unit(rng);
    const Vector3d target(uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5));
    const Vector3d d = (target - o).normalized();
    // Slab method: entry t and the face entered.
    double t_in = -std::numeric_limits<double>::infinity();
    Vector3d n_in = Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const double t0 = (-0.5 - o[k]) / d[k], t1 = (0.5 - o[k]) / d[k];
      const double t_near = std::min(t0, t1);
      if (t_near > t_in) {
        t_in = t_near;
        n_in = Vector3d::Zero();
        n_in[k] = d[k] > 0 ? -1.0 : 1.0;
      }
    }
    MeshHit hit;
    ASSERT_TRUE(bvh.intersect(o, d, 10.0, hit));
    ++hits;
    EXPECT_NEAR(hit.t, t_in, 1e-9);
    EXPECT_NEAR((hit.normal - n_in).norm(), 0.0, 1e-12);
    EXPECT_EQ(hit.albedo, 0.5f);
    ASSERT_GE(hit.triangle, 0);
    ASSERT_LT(hit.triangle, 12);

    // From inside: the exit face, normal facing against the ray (into the box).
    const Vector3d oi(uniform(rng, -0.45, 0.45), uniform(rng, -0.45, 0.45), uniform(rng, -0.45, 0.45));
    const Vector3d di = random_unit(rng);
    double t_out = std::numeric_limits<double>::infinity();
    Vector3d n_out = Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const double tk = ((di[k] > 0 ? 0.5 : -0.5) - oi[k]) / di[k];
      if (tk < t_out) {
        t_out = tk;
        n_out = Vector3d::Zero();
        n_out[k] = di[k] > 0 ? -1.0 : 1.0;
      }
    }
    ASSERT_TRUE(bvh.intersect(oi, di, 10.0, hit));
    EXPECT_NEAR(hit.t, t_out, 1e-9);
    EXPECT_NEAR((hit.normal - n_out).norm(), 0.0, 1e-12);
    EXPECT_LT(hit.normal.dot(di), 0.0);
  }
  EXPECT_EQ(hits, 20000);

  // Axis-aligned rays (zero direction components) and range limits.
  MeshHit hit;
  ASSERT_TRUE(bvh.intersect(Vector3d(0.2, -0.3, 5.0), Vector3d(0, 0, -1), 10.0, hit));
  EXPECT_DOUBLE_EQ(hit.t, 4.5);
  EXPECT_EQ(hit.normal, Vector3d(0, 0, 1));
  EXPECT_TRUE(bvh.intersect(Vector3d(0.2, -0.3, 5.0), Vector3d(0, 0, -1), 4.5 + 1e-12, hit));
  EXPECT_FALSE(bvh.intersect(Vector3d(0.2, -0.3, 5.0), Vector3d(0, 0, -1), 4.5 - 1e-12, hit));
  EXPECT_FALSE(bvh.intersect(Vector3d(0.2, -0.3, 5.0), Vector3d(0, 0, 1), 10.0, hit));   // away
  EXPECT_FALSE(bvh.intersect(Vector3d(0.6, -0.3, 5.0), Vector3d(0, 0, -1), 10.0, hit));  // beside
  EXPECT_FALSE(bvh.occluded(Vector3d(0.2, -0.3, 5.0), Vector3d(0, 0, -1), 4.49));
  EXPECT_TRUE(bvh.occluded(Vector3d(0.2, -0.3, 5.0), Vector3d(0, 0, -1), 4.51));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bvh.intersect(Vector3d(nan, 0, 5), Vector3d(0, 0, -1), 10.0, hit));
  EXPECT_FALSE(bvh.intersect(Vector3d(0, 0, 5), Vector3d(0, 0, -1), nan, hit));
  EXPECT_FALSE(bvh.occluded(Vector3d(0, 0, 5), Vector3d(nan, 0, -1), 10.0));
}

TEST(MeshBvh, CylinderAnalyticHitsOnFacetsAndCaps) {
  const int n = 24;
  const double r = 0.1, L = 0.08;
  const MeshBvh bvh(make_cylinder(r, L, n, 0.1f));
  std::mt19937_64 rng(2);
  const double apothem = r * std::cos(kPi / n);
  for (int i = 0; i < 5000; ++i) {
    // Horizontal ray towards the axis through the middle of a random facet.
    const int k = static_cast<int>(rng() % n);
    const double mid = 2.0 * kPi * (k + 0.5) / n;
    const Vector3d out(std::cos(mid), std::sin(mid), 0.0);
    const double dist = uniform(rng, 0.2, 5.0), z = uniform(rng, -0.035, 0.035);
    const Vector3d o = dist * out + Vector3d(0, 0, z);
    MeshHit hit;
    ASSERT_TRUE(bvh.intersect(o, -out, 10.0, hit));
    EXPECT_NEAR(hit.t, dist - apothem, 1e-9);
    EXPECT_NEAR((hit.normal - out).norm(), 0.0, 1e-9);
    // Vertical ray onto the top cap, inside the inscribed circle.
    const double rr = uniform(rng, 0.0, 0.095), phi = uniform(rng, 0, 2 * kPi), h = uniform(rng, 0.1, 3.0);
    const Vector3d oc(rr * std::cos(phi), rr * std::sin(phi), L / 2 + h);
    ASSERT_TRUE(bvh.intersect(oc, Vector3d(0, 0, -1), 10.0, hit));
    EXPECT_NEAR(hit.t, h, 1e-9);
    EXPECT_NEAR((hit.normal - Vector3d::UnitZ()).norm(), 0.0, 1e-12);
    EXPECT_EQ(hit.albedo, 0.1f);
  }
}

// A million rays aimed exactly at shared edges and vertices of closed meshes (the computed aim
// point lands within rounding of the edge, on either side): none may slip through.
TEST(MeshBvh, RaysThroughSharedEdgesAndVerticesNeverSlipThrough) {
  std::mt19937_64 rng(3);
  struct Case {
    TriangleMesh mesh;
    Vector3d core_centre;  // a ball inside the solid
    double core_radius;
    bool convex;
  };
  std::vector<Case> cases;
  {
    const Eigen::Isometry3d T = random_pose(rng, 0.5);
    cases.push_back({icosphere(3).transformed(T), T.translation(), 0.9, true});  // 1280 triangles
  }
  {
    const Eigen::Isometry3d T = random_pose(rng, 0.5);
    cases.push_back({make_cylinder(0.3, 0.5, 64, 0.5f).transformed(T), T.translation(), 0.2, true});
  }
  {
    // Non-convex: the bent handle; the core is a small ball on the top bar's centre line.
    const Eigen::Isometry3d T = random_pose(rng, 0.1);
    cases.push_back({make_u_handle(0.06, 0.03, 0.01, 0.006, 3, 8, 0.7f).transformed(T),
                     T * Vector3d(0.0, 0.0, 0.025), 0.003, false});
  }
  long rays = 0, slipped = 0, sampled_mt = 0, slipped_mt = 0;
  double worst_t_error = 0.0;
  long strict = 0;
  for (const Case& c : cases) {
    const MeshBvh bvh(c.mesh);
    const TriangleMesh& m = bvh.mesh();
    std::vector<std::vector<std::size_t>> around(m.vertices.size());  // triangles at each vertex
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      for (int k = 0; k < 3; ++k) around[static_cast<std::size_t>(m.triangles[t][k])].push_back(t);
    }
    for (int i = 0; i < 200000; ++i) {
      // Aim point p: a vertex (one ray in eight) or a random point of a random edge.
      const std::size_t tri = rng() % m.triangle_count();
      const int k = static_cast<int>(rng() % 3);
      const int ia = m.triangles[tri][k], ib = m.triangles[tri][(k + 1) % 3];
      const Vector3d& a = m.vertices[static_cast<std::size_t>(ia)];
      const Vector3d& b = m.vertices[static_cast<std::size_t>(ib)];
      const bool at_vertex = rng() % 8 == 0;
      const Vector3d p = at_vertex ? a : Vector3d(a + uniform(rng, 0.0, 1.0) * (b - a));
      const Vector3d q = random_in_ball(rng, c.core_centre, c.core_radius);
      // Inside out: from q in the core towards p. Where every face at p faces away from q, the
      // ray leaves the solid at p: the hit is at p or nearer. Otherwise (a concave edge seen
      // from inside: the ray may graze it and go on inside) it must still hit somewhere.
      const Vector3d d = (p - q).normalized();
      const double reach = (p - q).norm();
      bool leaves_at_p = true;
      for (const std::size_t t : around[static_cast<std::size_t>(ia)]) {
        const Eigen::Vector3i& f = m.triangles[t];
        const bool on_edge = (f.array() == ib).any();
        if ((at_vertex || on_edge) && !(m.triangle_normal(t).dot(d) > 1e-6)) leaves_at_p = false;
      }
      MeshHit hit;
      const bool ok = bvh.intersect(q, d, 10.0, hit);
      ++rays;
      strict += leaves_at_p ? 1 : 0;
      if (!ok || (leaves_at_p && hit.t > reach * (1 + 1e-12) + 1e-12)) ++slipped;
      if (ok && c.convex) worst_t_error = std::max(worst_t_error, std::abs(hit.t - reach));
      // What textbook Möller–Trumbore would do with every 16th of these rays (not asserted).
      if (i % 16 == 0) {
        bool mt = false;
        for (std::size_t j = 0; j < m.triangle_count() && !mt; ++j) {
          double t = 0;
          mt = moller_trumbore(q, d, vtx(m, j, 0), vtx(m, j, 1), vtx(m, j, 2), t);
        }
        ++sampled_mt;
        if (!mt) ++slipped_mt;
      }
      // Outside in (convex cases): from beyond p, through p into the core: the first hit is p.
      if (c.convex) {
        const Vector3d o = p + uniform(rng, 0.1, 3.0) * (p - q).normalized();
        const Vector3d di = (q - o).normalized();
        const double expect_t = (p - o).norm();
        const bool hit_in = bvh.intersect(o, di, 10.0, hit);
        ++rays;
        if (!hit_in) ++slipped;
        if (hit_in) worst_t_error = std::max(worst_t_error, std::abs(hit.t - expect_t));
        if (!bvh.occluded(o, di, 10.0)) ++slipped;
      }
    }
  }
  std::cout << "[ watertight ] " << rays << " rays through edges and vertices (" << strict
            << " inside-out ones that must hit at the aim point), " << slipped
            << " slipped; worst |t - expected| " << worst_t_error
            << " m; textbook Moller-Trumbore (brute force) misses " << slipped_mt << " of " << sampled_mt
            << " of the inside-out ones\n";
  EXPECT_GE(rays, 1000000);
  EXPECT_GT(strict, 500000);
  EXPECT_EQ(slipped, 0);
  EXPECT_LT(worst_t_error, 1e-9);
}

TEST(MeshBvh, AgreesWithBruteForceOnRandomRays) {
  std::mt19937_64 rng(4);
  // A soup: closed parts overlapping at random poses, plus loose random triangles.
  TriangleMesh soup;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Isometry3d T = random_pose(rng, 1.0);
    const float albedo = static_cast<float>(uniform(rng, 0, 1));
    if (i % 3 == 0) {
      soup.append(make_box(Vector3d(uniform(rng, 0.02, 0.5), uniform(rng, 0.02, 0.5), uniform(rng, 0.02, 0.5)), albedo), T);
    } else if (i % 3 == 1) {
      soup.append(make_cylinder(uniform(rng, 0.01, 0.2), uniform(rng, 0.01, 0.5), 20, albedo), T);
    } else {
      soup.append(make_frustum(uniform(rng, 0.01, 0.2), 0.0, uniform(rng, 0.01, 0.5), 12, albedo), T);
    }
  }
  for (int i = 0; i < 600; ++i) {
    const Vector3d c(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    const int base = static_cast<int>(soup.vertices.size());
    for (int k = 0; k < 3; ++k) soup.vertices.push_back(c + 0.1 * random_unit(rng));
    soup.triangles.emplace_back(base, base + 1, base + 2);
    soup.albedo.push_back(0.5f);
  }
  const MeshBvh bvh(soup);
  const TriangleMesh& m = bvh.mesh();
  int hits = 0, checked_occlusion = 0;
  for (int i = 0; i < 10000; ++i) {
    const Vector3d o = i % 4 == 0 ? Vector3d(uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5))
                                  : Vector3d(4.0 * random_unit(rng));
    const Vector3d target(uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5));
    const Vector3d d = (target - o).normalized();
    const double t_max = i % 5 == 0 ? uniform(rng, 0.0, 3.0) : 100.0;
    double t_bf = 0.0;
    int tri_bf = -1;
    const bool bf = brute_force(m, o, d, t_max, t_bf, tri_bf);
    MeshHit hit;
    const bool got = bvh.intersect(o, d, t_max, hit);
    ASSERT_EQ(got, bf) << "ray " << i;
    EXPECT_EQ(bvh.occluded(o, d, t_max), bf) << "ray " << i;
    ++checked_occlusion;
    if (!got) continue;
    ++hits;
    EXPECT_NEAR(hit.t, t_bf, 1e-12);
    EXPECT_TRUE(hit.triangle == tri_bf || hit.t == t_bf) << hit.triangle << " vs " << tri_bf;
    EXPECT_EQ(hit.albedo, m.albedo[static_cast<std::size_t>(hit.triangle)]);
    EXPECT_NEAR(hit.normal.norm(), 1.0, 1e-12);
    EXPECT_LE(hit.normal.dot(d), 0.0);
    EXPECT_NEAR(std::abs(hit.normal.dot(m.triangle_normal(static_cast<std::size_t>(hit.triangle)))), 1.0, 1e-12);
  }
  EXPECT_GT(hits, 3000);  // the comparison covered many hits, not only misses
  EXPECT_LT(hits, 9900);  // ... and misses
  EXPECT_EQ(checked_occlusion, 10000);
}

TEST(MeshBvh, TreeShapeAndEmptyMesh) {
  const MeshBvh bvh(icosphere(4));  // 5120 triangles
  EXPECT_LE(bvh.max_leaf_size(), 4);
  EXPECT_GE(bvh.max_leaf_size(), 1);
  EXPECT_LT(bvh.depth(), 64);
  EXPECT_LE(bvh.node_count(), 2 * bvh.mesh().triangle_count());
  EXPECT_TRUE(bvh.bounds().contains(Vector3d(0.99, 0, 0)));

  // Many coincident triangles (no SAH split possible) still give leaves of <= 4.
  TriangleMesh same;
  for (int i = 0; i < 100; ++i) same.append(make_box(Vector3d(1, 1, 1), 0.5f));
  const MeshBvh stacked(same);
  EXPECT_LE(stacked.max_leaf_size(), 4);
  MeshHit hit;
  ASSERT_TRUE(stacked.intersect(Vector3d(0.1, 0.1, 3), Vector3d(0, 0, -1), 10, hit));
  EXPECT_DOUBLE_EQ(hit.t, 2.5);
  EXPECT_LT(hit.triangle, 12);  // equal t: the lowest index wins

  const MeshBvh empty{TriangleMesh{}};
  EXPECT_FALSE(empty.intersect(Vector3d::Zero(), Vector3d::UnitX(), 10, hit));
  EXPECT_FALSE(empty.occluded(Vector3d::Zero(), Vector3d::UnitX(), 10));
  EXPECT_TRUE(empty.bounds().isEmpty());
}

// Not asserted (timings vary between machines): printed for the record.
TEST(MeshBvh, MicroTimingOfHitsAndMisses) {
  const MeshBvh bvh(icosphere(3).transformed(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5))));
  std::mt19937_64 rng(5);
  const int n = 200000;
  const Vector3d o(0.0, -6.0, 1.5);
  std::vector<Vector3d> hit_dirs, near_dirs, far_dirs;
  for (int i = 0; i < n; ++i) {
    hit_dirs.push_back((random_in_ball(rng, Vector3d(0, 0, 0.5), 0.6) - o).normalized());
    // Through the bounding box's corners, outside the sphere itself.
    Vector3d p;
    do {
      p = Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -0.5, 1.5));
    } while ((p - Vector3d(0, 0, 0.5)).norm() < 1.3);
    near_dirs.push_back((p - o).normalized());
    far_dirs.push_back((Vector3d(uniform(rng, -4, 4), 0.0, uniform(rng, -6, -3)) - o).normalized());
  }
  auto time = [&](const std::vector<Vector3d>& dirs, int& count) {
    MeshHit hit;
    count = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (const Vector3d& d : dirs) count += bvh.intersect(o, d, 20.0, hit) ? 1 : 0;
    return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
           static_cast<double>(dirs.size());
  };
  int hits = 0, near_hits = 0, far_hits = 0;
  const double ns_hit = time(hit_dirs, hits), ns_near = time(near_dirs, near_hits), ns_far = time(far_dirs, far_hits);
  std::cout << "[ timing ] icosphere, 1280 triangles, 6 m away: " << ns_hit << " ns per hit, " << ns_near
            << " ns per ray through the box missing the mesh (" << near_hits << " of " << n << " hit), "
            << ns_far << " ns per ray passing the bounds by\n";
  EXPECT_EQ(hits, n);
  EXPECT_EQ(far_hits, 0);
}

}  // namespace
}  // namespace roverkit::sim
