// Closest point on a triangle by Voronoi regions (Ericson 2005, 5.1.5).
#include "roverkit/registration/point_to_triangle.hpp"

#include <Eigen/Geometry>

namespace roverkit::registration {

const char* to_string(TriangleRegion region) {
  switch (region) {
    case TriangleRegion::kVertexA: return "vertex A";
    case TriangleRegion::kVertexB: return "vertex B";
    case TriangleRegion::kVertexC: return "vertex C";
    case TriangleRegion::kEdgeAB: return "edge AB";
    case TriangleRegion::kEdgeBC: return "edge BC";
    case TriangleRegion::kEdgeCA: return "edge CA";
    case TriangleRegion::kFace: return "face";
  }
  return "unknown";
}

TriangleClosestPoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                               const Eigen::Vector3d& b,
                                               const Eigen::Vector3d& c) {
  TriangleClosestPoint out = closest_point_and_region(p, a, b, c);
  out.normal = triangle_normal(a, b, c);
  return out;
}

Eigen::Vector3d triangle_normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double nn = n.norm();
  return nn > 0.0 ? Eigen::Vector3d(n / nn) : Eigen::Vector3d::Zero();
}

TriangleClosestPoint closest_point_and_region(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  TriangleClosestPoint out;
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;

  // Vertex region A.
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    out.point = a;
    out.region = TriangleRegion::kVertexA;
    return out;
  }
  // Vertex region B.
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) {
    out.point = b;
    out.region = TriangleRegion::kVertexB;
    return out;
  }
  // Edge region AB.
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    out.point = a + v * ab;
    out.region = TriangleRegion::kEdgeAB;
    return out;
  }
  // Vertex region C.
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) {
    out.point = c;
    out.region = TriangleRegion::kVertexC;
    return out;
  }
  // Edge region AC.
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    out.point = a + w * ac;
    out.region = TriangleRegion::kEdgeCA;
    return out;
  }
  // Edge region BC.
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    out.point = b + w * (c - b);
    out.region = TriangleRegion::kEdgeBC;
    return out;
  }
  // Face region: barycentric (u, v, w).
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) {  // degenerate triangle that slipped through: nearest vertex
    out.point = a;
    out.region = TriangleRegion::kVertexA;
    return out;
  }
  const double denom = 1.0 / sum;
  const double v = vb * denom;
  const double w = vc * denom;
  out.point = a + ab * v + ac * w;
  out.region = TriangleRegion::kFace;
  return out;
}

}  // namespace roverkit::registration
