// Closest point on a triangle (Ericson 5.1.5): each Voronoi region against analytic answers and
// a brute-force dense sampling of the triangle.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "roverkit/registration/point_to_triangle.hpp"

namespace roverkit::registration {
namespace {

// Minimum distance from p to a dense barycentric sampling of (a, b, c).
double brute_force_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, const Eigen::Vector3d& c, int steps) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= steps; ++i) {
    for (int j = 0; i + j <= steps; ++j) {
      const double u = double(i) / steps, v = double(j) / steps;
      const Eigen::Vector3d q = a + u * (b - a) + v * (c - a);
      best = std::min(best, (q - p).norm());
    }
  }
  return best;
}

struct Triangle {
  Eigen::Vector3d a, b, c;
};

// A triangle in the z = 0 plane, then the same moved to a random pose.
Triangle planar() { return {{0, 0, 0}, {2, 0, 0}, {0.5, 1.5, 0}}; }

Triangle posed(const Triangle& t, const Eigen::Isometry3d& T) { return {T * t.a, T * t.b, T * t.c}; }

TEST(PointToTriangle, EachRegionAnalytic) {
  const Triangle t = planar();
  struct Case {
    Eigen::Vector3d p;
    TriangleRegion region;
    Eigen::Vector3d expected;
  };
  const Case cases[] = {
      {{-1, -1, 0.5}, TriangleRegion::kVertexA, t.a},
      {{3, -0.5, -0.2}, TriangleRegion::kVertexB, t.b},
      {{0.3, 2.5, 1.0}, TriangleRegion::kVertexC, t.c},
      {{1.0, -1.0, 0.7}, TriangleRegion::kEdgeAB, {1.0, 0.0, 0.0}},
      // Edge CA: the line through a and c (direction (1, 3)/sqrt(10)); foot of (-1, 1).
      {{-1.0, 1.0, 0.0}, TriangleRegion::kEdgeCA, Eigen::Vector3d(0.2, 0.6, 0.0)},
      // Edge BC: direction (-1.5, 1.5); the foot of (2, 1) is (1.5, 0.5).
      {{2.0, 1.0, -0.3}, TriangleRegion::kEdgeBC, Eigen::Vector3d(1.5, 0.5, 0.0)},
      {{0.8, 0.4, 0.9}, TriangleRegion::kFace, Eigen::Vector3d(0.8, 0.4, 0.0)},
  };
  for (const Case& k : cases) {
    const TriangleClosestPoint r = closest_point_on_triangle(k.p, t.a, t.b, t.c);
    EXPECT_EQ(r.region, k.region) << to_string(r.region) << " vs " << to_string(k.region);
    EXPECT_LT((r.point - k.expected).norm(), 1e-12) << to_string(k.region);
    EXPECT_LT((r.normal - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
    // The fan search's variant: the same point and region, bit for bit, and no normal.
    const TriangleClosestPoint q = closest_point_and_region(k.p, t.a, t.b, t.c);
    EXPECT_EQ(q.region, r.region);
    EXPECT_EQ(q.point, r.point);
    EXPECT_EQ(q.normal, Eigen::Vector3d::Zero());
  }
}

TEST(PointToTriangle, EachRegionAgainstDenseSampling) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-2.0, 3.0);
  const Eigen::Isometry3d T = Eigen::Translation3d(10.0, -4.0, 2.0) *
                              Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, 2, -1).normalized());
  const Triangle t = posed(planar(), T);
  const int steps = 600;
  const double h = 2.2 / steps;  // sample spacing bound (longest edge / steps)
  int seen[7] = {0, 0, 0, 0, 0, 0, 0};
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d p = T * Eigen::Vector3d(u(rng), u(rng), 0.5 * u(rng));
    const TriangleClosestPoint r = closest_point_on_triangle(p, t.a, t.b, t.c);
    ++seen[static_cast<int>(r.region)];
    const double d = (r.point - p).norm();
    const double brute = brute_force_distance(p, t.a, t.b, t.c, steps);
    EXPECT_LE(d, brute + 1e-12) << "case " << k;
    EXPECT_GE(d, brute - h) << "case " << k;
    // The point lies on the triangle: in its plane and inside (barycentric >= 0).
    EXPECT_NEAR((r.point - t.a).dot(r.normal), 0.0, 1e-12);
  }
  for (int region = 0; region < 7; ++region)
    EXPECT_GT(seen[region], 0) << to_string(static_cast<TriangleRegion>(region)) << " never hit";
}

TEST(PointToTriangle, NormalIsTheFaceNormal) {
  const Triangle t = {{1, 1, 1}, {1, 3, 1}, {1, 1, 4}};
  const TriangleClosestPoint r = closest_point_on_triangle({5, 1.5, 1.5}, t.a, t.b, t.c);
  EXPECT_EQ(r.region, TriangleRegion::kFace);
  EXPECT_LT((r.normal - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_LT((r.point - Eigen::Vector3d(1, 1.5, 1.5)).norm(), 1e-15);
}

TEST(PointToTriangle, DegenerateTriangleGivesAPointOnIt) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(2, 0, 0);
  const TriangleClosestPoint r = closest_point_on_triangle({1.5, 1, 0}, a, b, c);
  EXPECT_TRUE(r.point.allFinite());
  EXPECT_NEAR(r.point.y(), 0.0, 1e-15);
  EXPECT_NEAR((r.point - Eigen::Vector3d(1.5, 1, 0)).norm(), 1.0, 1e-12);
  EXPECT_EQ(r.normal, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace roverkit::registration
