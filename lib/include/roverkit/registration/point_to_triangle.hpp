#pragma once
/// @file Closest point on a triangle to a point, by Voronoi regions (Ericson, Real-Time
/// Collision Detection, 5.1.5), keeping the region and the face normal (methods.md 2.1).

#include <Eigen/Core>

namespace roverkit::registration {

/// The Voronoi region of triangle (a, b, c) the closest point lies in.
enum class TriangleRegion { kVertexA, kVertexB, kVertexC, kEdgeAB, kEdgeBC, kEdgeCA, kFace };

/// Human-readable region name ("vertex A", "edge AB", "face", ...).
const char* to_string(TriangleRegion region);

struct TriangleClosestPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< Closest point on the triangle [m].
  TriangleRegion region = TriangleRegion::kFace;     ///< Where on the triangle it lies.
  /// Unit face normal (b - a) x (c - a) / |...|; zero for a degenerate triangle.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

/// Closest point to p on triangle (a, b, c) (Ericson's ClosestPtPointTriangle). Degenerate
/// triangles are handled (the answer then lies on an edge or vertex).
TriangleClosestPoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                               const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Unit normal (b - a) x (c - a) / |...| of triangle (a, b, c); zero when it is degenerate.
Eigen::Vector3d triangle_normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c);

/// The same point and region without the normal (left zero): the fan search's inner loop, which
/// forms the normal of the closest face only (a cross product and a square root less per face).
TriangleClosestPoint closest_point_and_region(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace roverkit::registration
