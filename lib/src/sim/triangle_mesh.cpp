#include "roverkit/sim/triangle_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/sim/seeded_random.hpp"

namespace roverkit::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Point k of n on the unit circle, at angle 2 pi k / n from +x. Exact (0, +-1) values at the
/// quarter turns, so models built from it have exact extremes (a wheel's lowest vertex at z = 0).
Eigen::Vector2d unit_circle(int k, int n) {
  k %= n;
  if ((4 * k) % n == 0) {
    switch ((4 * k) / n) {
      case 0: return {1.0, 0.0};
      case 1: return {0.0, 1.0};
      case 2: return {-1.0, 0.0};
      default: return {0.0, -1.0};
    }
  }
  const double a = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(n);
  return {std::cos(a), std::sin(a)};
}

void check_segments(int segments, const char* what) {
  if (segments < 3) throw InputError(std::string(what) + ": segments must be >= 3");
}

void check_albedo(float albedo, const char* what) {
  if (!(albedo >= 0.0f && albedo <= 1.0f)) throw InputError(std::string(what) + ": albedo must be in [0, 1]");
}

void check_positive(double v, const char* what, const char* name) {
  if (!(v > 0.0 && std::isfinite(v))) {
    throw InputError(std::string(what) + ": " + name + " must be > 0 and finite");
  }
}

int add_vertex(TriangleMesh& m, const Eigen::Vector3d& p) {
  m.vertices.push_back(p);
  return static_cast<int>(m.vertices.size()) - 1;
}

void add_triangle(TriangleMesh& m, int a, int b, int c, float albedo) {
  m.triangles.emplace_back(a, b, c);
  m.albedo.push_back(albedo);
}

/// Quad a-b-c-d, counter-clockwise seen from outside, as two triangles.
void add_quad(TriangleMesh& m, int a, int b, int c, int d, float albedo) {
  add_triangle(m, a, b, c, albedo);
  add_triangle(m, a, c, d, albedo);
}


std::string format_coordinate(double v) { return io::format_double(v == 0.0 ? 0.0 : v); }  // no "-0"

}  // namespace

// --- TriangleMesh ----------------------------------------------------------------------------

void TriangleMesh::append(const TriangleMesh& other, const Eigen::Isometry3d& T) {
  const int offset = static_cast<int>(vertices.size());
  const bool flip = T.linear().determinant() < 0.0;
  vertices.reserve(vertices.size() + other.vertices.size());
  for (const Eigen::Vector3d& p : other.vertices) vertices.push_back(T * p);
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const Eigen::Vector3i& t : other.triangles) {
    const Eigen::Vector3i s = t.array() + offset;
    triangles.push_back(flip ? Eigen::Vector3i(s[0], s[2], s[1]) : s);
  }
  albedo.insert(albedo.end(), other.albedo.begin(), other.albedo.end());
}

TriangleMesh TriangleMesh::transformed(const Eigen::Isometry3d& T) const {
  TriangleMesh out;
  out.append(*this, T);
  return out;
}

Eigen::AlignedBox3d TriangleMesh::bounds() const {
  Eigen::AlignedBox3d box;  // empty
  for (const Eigen::Vector3i& t : triangles) {
    for (int k = 0; k < 3; ++k) box.extend(vertices[static_cast<std::size_t>(t[k])]);
  }
  return box;
}

double TriangleMesh::surface_area() const {
  double area = 0.0;
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3d& a = vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = vertices[static_cast<std::size_t>(t[2])];
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

double TriangleMesh::signed_volume() const {
  double v6 = 0.0;
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3d& a = vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = vertices[static_cast<std::size_t>(t[2])];
    v6 += a.dot(b.cross(c));
  }
  return v6 / 6.0;
}

Eigen::Vector3d TriangleMesh::triangle_normal(std::size_t i) const {
  const Eigen::Vector3i& t = triangles[i];
  const Eigen::Vector3d& a = vertices[static_cast<std::size_t>(t[0])];
  const Eigen::Vector3d n = (vertices[static_cast<std::size_t>(t[1])] - a)
                                .cross(vertices[static_cast<std::size_t>(t[2])] - a);
  const double len = n.norm();
  return len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

void TriangleMesh::check() const {
  if (albedo.size() != triangles.size()) {
    throw InputError("mesh: " + std::to_string(albedo.size()) + " albedo values for " +
                     std::to_string(triangles.size()) + " triangles");
  }
  const auto n = static_cast<long long>(vertices.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (triangles[i][k] < 0 || triangles[i][k] >= n) {
        throw InputError("mesh: triangle " + std::to_string(i) + " has vertex index " +
                         std::to_string(triangles[i][k]) + " out of range");
      }
    }
    if (!(albedo[i] >= 0.0f && albedo[i] <= 1.0f)) {
      throw InputError("mesh: albedo of triangle " + std::to_string(i) + " is outside [0, 1]");
    }
  }
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite()) throw InputError("mesh: vertex " + std::to_string(i) + " is not finite");
  }
}

// --- Primitives ------------------------------------------------------------------------------

TriangleMesh make_box(const Eigen::Vector3d& size_m, float albedo) {
  for (int k = 0; k < 3; ++k) check_positive(size_m[k], "make_box", "size");
  check_albedo(albedo, "make_box");
  TriangleMesh m;
  const Eigen::Vector3d h = 0.5 * size_m;
  // Vertex i = ix + 2 iy + 4 iz, coordinate -h or +h per axis.
  for (int i = 0; i < 8; ++i) {
    add_vertex(m, {(i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()});
  }
  add_quad(m, 4, 5, 7, 6, albedo);  // +z
  add_quad(m, 0, 2, 3, 1, albedo);  // -z
  add_quad(m, 1, 3, 7, 5, albedo);  // +x
  add_quad(m, 0, 4, 6, 2, albedo);  // -x
  add_quad(m, 2, 6, 7, 3, albedo);  // +y
  add_quad(m, 0, 1, 5, 4, albedo);  // -y
  return m;
}

TriangleMesh make_frustum(double bottom_radius_m, double top_radius_m, double length_m,
                          int segments, float albedo) {
  check_segments(segments, "make_frustum");
  check_albedo(albedo, "make_frustum");
  check_positive(length_m, "make_frustum", "length");
  if (!(bottom_radius_m >= 0.0 && top_radius_m >= 0.0 && std::isfinite(bottom_radius_m) &&
        std::isfinite(top_radius_m)) ||
      (bottom_radius_m == 0.0 && top_radius_m == 0.0)) {
    throw InputError("make_frustum: radii must be >= 0, finite, and not both 0");
  }
  TriangleMesh m;
  const int n = segments;
  const double z0 = -0.5 * length_m, z1 = 0.5 * length_m;
  // A ring of n vertices, or a single apex for a zero radius.
  auto ring = [&](double r, double z) {
    std::vector<int> idx;
    if (r == 0.0) {
      idx.assign(static_cast<std::size_t>(n), add_vertex(m, {0.0, 0.0, z}));
    } else {
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector2d c = unit_circle(k, n);
        idx.push_back(add_vertex(m, {r * c.x(), r * c.y(), z}));
      }
    }
    return idx;
  };
  const std::vector<int> bottom = ring(bottom_radius_m, z0);
  const std::vector<int> top = ring(top_radius_m, z1);
  for (int k = 0; k < n; ++k) {
    const auto k0 = static_cast<std::size_t>(k), k1 = static_cast<std::size_t>((k + 1) % n);
    if (bottom_radius_m == 0.0) {
      add_triangle(m, bottom[k0], top[k1], top[k0], albedo);
    } else if (top_radius_m == 0.0) {
      add_triangle(m, bottom[k0], bottom[k1], top[k0], albedo);
    } else {
      add_quad(m, bottom[k0], bottom[k1], top[k1], top[k0], albedo);
    }
  }
  if (bottom_radius_m > 0.0) {
    const int c = add_vertex(m, {0.0, 0.0, z0});
    for (int k = 0; k < n; ++k) {
      add_triangle(m, c, bottom[static_cast<std::size_t>((k + 1) % n)], bottom[static_cast<std::size_t>(k)], albedo);
    }
  }
  if (top_radius_m > 0.0) {
    const int c = add_vertex(m, {0.0, 0.0, z1});
    for (int k = 0; k < n; ++k) {
      add_triangle(m, c, top[static_cast<std::size_t>(k)], top[static_cast<std::size_t>((k + 1) % n)], albedo);
    }
  }
  return m;
}

TriangleMesh make_cylinder(double radius_m, double length_m, int segments, float albedo) {
  check_positive(radius_m, "make_cylinder", "radius");
  return make_frustum(radius_m, radius_m, length_m, segments, albedo);
}

TriangleMesh make_prism(const std::vector<Eigen::Vector2d>& outline_m, double height_m, float albedo) {
  check_positive(height_m, "make_prism", "height");
  check_albedo(albedo, "make_prism");
  const int n = static_cast<int>(outline_m.size());
  if (n < 3) throw InputError("make_prism: the outline needs >= 3 corners");
  // Convex and counter-clockwise: every corner turns left.
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = outline_m[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& b = outline_m[static_cast<std::size_t>((i + 1) % n)];
    const Eigen::Vector2d& c = outline_m[static_cast<std::size_t>((i + 2) % n)];
    const double turn = (b - a).x() * (c - b).y() - (b - a).y() * (c - b).x();
    if (!(turn > 0.0)) throw InputError("make_prism: the outline must be convex and counter-clockwise");
  }
  TriangleMesh m;
  for (const Eigen::Vector2d& p : outline_m) add_vertex(m, {p.x(), p.y(), 0.0});
  for (const Eigen::Vector2d& p : outline_m) add_vertex(m, {p.x(), p.y(), height_m});
  for (int i = 1; i + 1 < n; ++i) {
    add_triangle(m, n, n + i, n + i + 1, albedo);  // top, facing +z
    add_triangle(m, 0, i + 1, i, albedo);          // bottom, facing -z
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    add_quad(m, i, j, n + j, n + i, albedo);
  }
  return m;
}

TriangleMesh make_tube(const std::vector<Eigen::Vector3d>& path_m, double radius_m, int segments,
                       float albedo) {
  check_segments(segments, "make_tube");
  check_albedo(albedo, "make_tube");
  check_positive(radius_m, "make_tube", "radius");
  const std::size_t np = path_m.size();
  if (np < 2) throw InputError("make_tube: the path needs >= 2 points");
  std::vector<Eigen::Vector3d> tangent(np - 1);
  for (std::size_t i = 0; i + 1 < np; ++i) {
    const Eigen::Vector3d d = path_m[i + 1] - path_m[i];
    const double len = d.norm();
    if (!(len > 1e-9 * radius_m && std::isfinite(len))) {
      throw InputError("make_tube: zero-length or non-finite path segment " + std::to_string(i));
    }
    tangent[i] = d / len;
    if (i > 0 && tangent[i].dot(tangent[i - 1]) < -0.99) {
      throw InputError("make_tube: the path reverses at point " + std::to_string(i));
    }
  }
  // First ring: perpendicular to the first segment, frame (u, v) with u x v = tangent.
  const Eigen::Vector3d& t0 = tangent[0];
  Eigen::Index least = 0;
  t0.cwiseAbs().minCoeff(&least);
  const Eigen::Vector3d u = t0.cross(Eigen::Vector3d::Unit(least)).normalized();
  const Eigen::Vector3d v = t0.cross(u);
  const int n = segments;
  TriangleMesh m;
  std::vector<Eigen::Vector3d> ring(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d c = unit_circle(k, n);
    ring[static_cast<std::size_t>(k)] = path_m[0] + radius_m * (c.x() * u + c.y() * v);
  }
  std::vector<std::vector<int>> rings;
  auto emit = [&]() {
    std::vector<int> idx;
    for (const Eigen::Vector3d& p : ring) idx.push_back(add_vertex(m, p));
    rings.push_back(std::move(idx));
  };
  emit();
  // Each next ring: the previous ring's points moved along the incoming segment to the plane at
  // the next point (the bisector of the two segments there; perpendicular at the end).
  for (std::size_t i = 1; i < np; ++i) {
    const Eigen::Vector3d& t_in = tangent[i - 1];
    const Eigen::Vector3d mitre = i + 1 < np ? Eigen::Vector3d((t_in + tangent[i]).normalized()) : t_in;
    const double denom = mitre.dot(t_in);
    for (Eigen::Vector3d& p : ring) p += (mitre.dot(path_m[i] - p) / denom) * t_in;
    emit();
  }
  for (std::size_t i = 0; i + 1 < rings.size(); ++i) {
    for (int k = 0; k < n; ++k) {
      const auto k0 = static_cast<std::size_t>(k), k1 = static_cast<std::size_t>((k + 1) % n);
      add_quad(m, rings[i][k0], rings[i][k1], rings[i + 1][k1], rings[i + 1][k0], albedo);
    }
  }
  const int c0 = add_vertex(m, path_m.front());
  const int c1 = add_vertex(m, path_m.back());
  for (int k = 0; k < n; ++k) {
    const auto k0 = static_cast<std::size_t>(k), k1 = static_cast<std::size_t>((k + 1) % n);
    add_triangle(m, c0, rings.front()[k1], rings.front()[k0], albedo);
    add_triangle(m, c1, rings.back()[k0], rings.back()[k1], albedo);
  }
  return m;
}

TriangleMesh make_u_handle(double width_m, double height_m, double bar_diameter_m,
                           double bend_radius_m, int bend_steps, int segments, float albedo) {
  check_positive(width_m, "make_u_handle", "width");
  check_positive(height_m, "make_u_handle", "height");
  check_positive(bar_diameter_m, "make_u_handle", "bar diameter");
  const double xl = 0.5 * (width_m - bar_diameter_m);  // legs' centre lines
  const double zt = height_m - 0.5 * bar_diameter_m;    // top bar's centre line
  const double rb = bend_radius_m;
  if (!(xl > 0.0 && zt > 0.0)) throw InputError("make_u_handle: the bar is too thick for the size");
  if (!(rb >= 0.0 && rb < xl && rb < zt)) {
    throw InputError("make_u_handle: bend radius must be >= 0 and below half the inner size");
  }
  if (rb > 0.0 && bend_steps < 1) throw InputError("make_u_handle: bend_steps must be >= 1");
  std::vector<Eigen::Vector3d> path{{-xl, 0.0, 0.0}};
  if (rb == 0.0) {
    path.emplace_back(-xl, 0.0, zt);
    path.emplace_back(xl, 0.0, zt);
  } else {
    // Left bend: centre (-xl + rb, zt - rb), from angle pi down to pi/2; right bend mirrored.
    for (int j = 0; j <= bend_steps; ++j) {
      const double a = kPi - 0.5 * kPi * static_cast<double>(j) / static_cast<double>(bend_steps);
      const double c = j == bend_steps ? 0.0 : std::cos(a), s = j == bend_steps ? 1.0 : std::sin(a);
      path.emplace_back(-xl + rb + rb * c, 0.0, zt - rb + rb * (j == 0 ? 0.0 : s));
    }
    for (int j = bend_steps; j >= 0; --j) {
      const Eigen::Vector3d& p = path[static_cast<std::size_t>(1 + j)];
      path.emplace_back(-p.x(), 0.0, p.z());
    }
  }
  path.emplace_back(xl, 0.0, 0.0);
  return make_tube(path, 0.5 * bar_diameter_m, segments, albedo);
}

TriangleMesh make_disk(double radius_m, int segments, float albedo) {
  check_positive(radius_m, "make_disk", "radius");
  check_segments(segments, "make_disk");
  check_albedo(albedo, "make_disk");
  TriangleMesh m;
  const int c = add_vertex(m, Eigen::Vector3d::Zero());
  for (int k = 0; k < segments; ++k) {
    const Eigen::Vector2d p = unit_circle(k, segments);
    add_vertex(m, {radius_m * p.x(), radius_m * p.y(), 0.0});
  }
  for (int k = 0; k < segments; ++k) add_triangle(m, c, 1 + k, 1 + (k + 1) % segments, albedo);
  return m;
}

// --- Files and point clouds ------------------------------------------------------------------

void write_mesh_ply(const TriangleMesh& mesh, const std::filesystem::path& path) {
  mesh.check();
  io::write_text_atomically(path, [&](std::ostream& out) {
    out << "ply\nformat ascii 1.0\ncomment roverkit triangle mesh, metres; face albedo 0..1\n"
        << "element vertex " << mesh.vertices.size() << "\n"
        << "property double x\nproperty double y\nproperty double z\n"
        << "element face " << mesh.triangles.size() << "\n"
        << "property list uchar int vertex_indices\nproperty float albedo\nend_header\n";
    for (const Eigen::Vector3d& p : mesh.vertices) {
      out << format_coordinate(p.x()) << ' ' << format_coordinate(p.y()) << ' '
          << format_coordinate(p.z()) << '\n';
    }
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      const Eigen::Vector3i& t = mesh.triangles[i];
      out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << ' ' << io::format_float(mesh.albedo[i])
          << '\n';
    }
  });
}

MeshSurfaceSamples sample_mesh_points(const TriangleMesh& mesh, double spacing_m, std::uint64_t seed) {
  mesh.check();
  check_positive(spacing_m, "sample_mesh_surface", "spacing_m");
  std::vector<double> cumulative(mesh.triangles.size());
  double area = 0.0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    area += 0.5 * (mesh.vertices[static_cast<std::size_t>(t[1])] - a)
                      .cross(mesh.vertices[static_cast<std::size_t>(t[2])] - a)
                      .norm();
    cumulative[i] = area;
  }
  const double count = std::round(area / (spacing_m * spacing_m));
  if (!(count <= 1e8)) throw InputError("sample_mesh_surface: more than 1e8 points; use a larger spacing_m");
  const auto n = static_cast<std::size_t>(count);
  MeshSurfaceSamples out;
  out.points.reserve(n);
  out.triangles.reserve(n);
  std::mt19937_64 rng(splitmix64(seed));
  for (std::size_t i = 0; i < n; ++i) {
    const double pick = uniform01(rng) * area;
    auto it = std::upper_bound(cumulative.begin(), cumulative.end(), pick);
    if (it == cumulative.end()) --it;  // pick == area after rounding
    const auto tri = static_cast<std::size_t>(it - cumulative.begin());
    // Uniform in the triangle: sqrt warp of one coordinate (Osada et al. 2002).
    const double s = std::sqrt(uniform01(rng));
    const double r = uniform01(rng);
    const Eigen::Vector3i& t = mesh.triangles[tri];
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    out.points.push_back((1.0 - s) * a + (s * (1.0 - r)) * b + (s * r) * c);
    out.triangles.push_back(static_cast<int>(tri));
  }
  return out;
}

RangeMap sample_mesh_surface(const TriangleMesh& mesh, double spacing_m, std::uint64_t seed) {
  const MeshSurfaceSamples s = sample_mesh_points(mesh, spacing_m, seed);
  RangeMap map;
  map.frame = "model";
  map.points.resize(3, static_cast<Eigen::Index>(s.points.size()));
  map.intensity.resize(s.points.size());
  map.sigma.assign(s.points.size(), 0.0f);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    map.points.col(static_cast<Eigen::Index>(i)) = s.points[i].cast<float>();
    map.intensity[i] = mesh.albedo[static_cast<std::size_t>(s.triangles[i])];
  }
  return map;
}

}  // namespace roverkit::sim
