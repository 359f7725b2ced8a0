// Unit tests of the simulated world's objects (issue 3): the target science rover (wheels on the
// ground, body, deck, the sample cache and its handle frame), the sample cache alone, the lander
// (sizes, petals), and the committed PLY models in data/models, which must equal what the code
// writes now. Set ROVERKIT_REGENERATE_MODELS=1 to rewrite those files from the code (see
// data/models/README.md).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "roverkit/sim/mesh_bvh.hpp"
#include "roverkit/sim/target_models.hpp"
#include "roverkit/sim/triangle_mesh.hpp"
#include "roverkit_test_config.hpp"
#include "temp_dir.hpp"

namespace roverkit::sim {
namespace {

using Eigen::Vector3d;
using roverkit::testing::read_file;
using roverkit::testing::TempDir;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

/// Every directed edge has exactly one opposite: each part is closed and consistently wound.
bool parts_closed(const TriangleMesh& m) {
  auto key = [&](int i) {
    const Vector3d& p = m.vertices[static_cast<std::size_t>(i)];
    return std::make_tuple(p.x(), p.y(), p.z());
  };
  std::map<std::pair<decltype(key(0)), decltype(key(0))>, int> edges;
  for (const Eigen::Vector3i& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++edges[{key(t[k]), key(t[(k + 1) % 3])}];
  }
  for (const auto& [e, n] : edges) {
    if (n != 1 || edges.count({e.second, e.first}) != 1) return false;
  }
  return true;
}

/// z of the first surface met going straight down from (x, y, 5), or NaN; its albedo.
double height_at(const MeshBvh& bvh, double x, double y, float* albedo = nullptr) {
  MeshHit hit;
  if (!bvh.intersect(Vector3d(x, y, 5.0), Vector3d(0, 0, -1), 10.0, hit)) return std::nan("");
  if (albedo) *albedo = hit.albedo;
  return 5.0 - hit.t;
}

/// Vertices of the triangles with this albedo.
std::vector<Vector3d> part_vertices(const TriangleMesh& m, float albedo) {
  std::vector<Vector3d> out;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    if (m.albedo[i] != albedo) continue;
    for (int k = 0; k < 3; ++k) out.push_back(m.vertices[static_cast<std::size_t>(m.triangles[i][k])]);
  }
  return out;
}

// --- Science rover ---------------------------------------------------------------------------

TEST(TargetScienceRover, SixWheelsTouchTheGround) {
  const ScienceRover rover = make_science_rover();
  // Group the wheel vertices by wheel: x in thirds, y by side.
  std::map<std::pair<int, int>, std::vector<Vector3d>> wheels;
  for (const Vector3d& p : part_vertices(rover.mesh, target_albedo::kWheel)) {
    wheels[{static_cast<int>(std::lround(p.x() / 0.25)), p.y() > 0 ? 1 : -1}].push_back(p);
  }
  ASSERT_EQ(wheels.size(), 6u);
  for (const auto& [key, pts] : wheels) {
    Eigen::AlignedBox3d box;
    for (const Vector3d& p : pts) box.extend(p);
    EXPECT_NEAR(box.min().z(), 0.0, 1e-3) << "wheel " << key.first << "," << key.second;
    EXPECT_NEAR(box.sizes().z(), 0.20, 1e-3);  // radius 0.10
    EXPECT_NEAR(box.sizes().x(), 0.20, 1e-3);
    EXPECT_NEAR(box.sizes().y(), 0.08, 1e-9);  // width, axis along y
    EXPECT_GT(std::abs(box.center().y()), 0.20 + 0.04);  // outside the body
  }
  // Nothing else reaches the ground.
  EXPECT_NEAR(rover.mesh.bounds().min().z(), 0.0, 1e-3);
  for (std::size_t i = 0; i < rover.mesh.triangles.size(); ++i) {
    if (rover.mesh.albedo[i] == target_albedo::kWheel) continue;
    for (int k = 0; k < 3; ++k) {
      ASSERT_GT(rover.mesh.vertices[static_cast<std::size_t>(rover.mesh.triangles[i][k])].z(), 0.05);
    }
  }
}

TEST(TargetScienceRover, BodyDeckCacheAndHandleWhereDocumented) {
  const ScienceRover rover = make_science_rover();
  const MeshBvh bvh(rover.mesh);
  MeshHit hit;
  // Body bottom at 0.20 m: straight up from the ground under the centre.
  ASSERT_TRUE(bvh.intersect(Vector3d(0.05, 0.02, 0.0), Vector3d::UnitZ(), 2.0, hit));
  EXPECT_NEAR(hit.t, 0.20, 1e-12);
  EXPECT_EQ(hit.albedo, target_albedo::kBody);
  EXPECT_NEAR(hit.normal.z(), -1.0, 1e-12);
  // Deck top, next to the cache, from above.
  float albedo = 0;
  const double deck_top = height_at(bvh, -0.05, -0.10, &albedo);
  EXPECT_NEAR(deck_top, 0.36, 1e-12);
  EXPECT_EQ(albedo, target_albedo::kSolarDeck);
  // Body: 0.60 x 0.40 x 0.15 (side hits from the front and the left at mid-body height, between
  // the parts on the sides).
  ASSERT_TRUE(bvh.intersect(Vector3d(2.0, 0.1, 0.225), -Vector3d::UnitX(), 5.0, hit));
  EXPECT_NEAR(2.0 - hit.t, 0.30, 1e-12);
  EXPECT_EQ(hit.albedo, target_albedo::kBody);

  // The cache's base lies on the deck; its top is 6 cm higher; it is on the rear half.
  const Eigen::Isometry3d& Tc = rover.T_target_cache;
  EXPECT_NEAR(Tc.translation().z(), deck_top, 1e-12);
  EXPECT_LT(Tc.translation().x(), 0.0);
  EXPECT_TRUE(Tc.linear().isIdentity(0.0));
  const Vector3d corner = Tc * Vector3d(0.04, 0.03, 0.0);
  EXPECT_NEAR(height_at(bvh, corner.x(), corner.y(), &albedo), deck_top + 0.06, 1e-12);
  EXPECT_EQ(albedo, target_albedo::kCache);
  // Its footprint: 0.10 x 0.08 (the deck shows just outside).
  const Vector3d beside_x = Tc * Vector3d(0.051, 0.0, 0.0), beside_y = Tc * Vector3d(0.0, 0.041, 0.0);
  EXPECT_NEAR(height_at(bvh, beside_x.x(), beside_x.y()), deck_top, 1e-12);
  EXPECT_NEAR(height_at(bvh, beside_y.x(), beside_y.y()), deck_top, 1e-12);

  // The handle frame: above the cache, in the middle of the top bar, z pointing down (approach),
  // x along the bar.
  const Eigen::Isometry3d& Th = rover.T_target_handle;
  EXPECT_NEAR(Th.translation().z(), deck_top + 0.06 + 0.03 - 0.005, 1e-12);
  EXPECT_NEAR((Th.translation() - Tc.translation()).head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(Th.linear().col(2).dot(-Vector3d::UnitZ()), 1.0, 1e-12);
  EXPECT_NEAR(Th.linear().col(0).dot(Vector3d::UnitX()), 1.0, 1e-12);
  EXPECT_NEAR(Th.linear().determinant(), 1.0, 1e-12);
  // Approaching along z from 10 cm meets the bar's top (radius 5 mm), handle albedo.
  const Vector3d approach_from = Th * Vector3d(0, 0, -0.10);
  ASSERT_TRUE(bvh.intersect(approach_from, Th.linear().col(2), 1.0, hit));
  EXPECT_NEAR(hit.t, 0.10 - 0.005, 1e-12);
  EXPECT_EQ(hit.albedo, target_albedo::kHandle);
  // Across the bar (along the handle's y) it is 1 cm thick: the octagon has a vertex on each side.
  ASSERT_TRUE(bvh.intersect(Th * Vector3d(0, -0.05, 0), Th.linear().col(1), 1.0, hit));
  EXPECT_NEAR(hit.t, 0.05 - 0.005, 1e-12);
  EXPECT_EQ(hit.albedo, target_albedo::kHandle);
  // From the grasp point (inside the bar) upwards: the bar's top 5 mm away.
  ASSERT_TRUE(bvh.intersect(Th.translation(), -Th.linear().col(2), 1.0, hit));
  EXPECT_NEAR(hit.t, 0.005, 1e-12);
  // Under the bar, a gap: from 1 cm below the centre line (5 mm below the bar) down to the lid.
  ASSERT_TRUE(bvh.intersect(Th * Vector3d(0, 0, 0.01), Th.linear().col(2), 1.0, hit));
  EXPECT_NEAR(hit.t, 0.015, 1e-12);
  EXPECT_EQ(hit.albedo, target_albedo::kCache);
}

TEST(TargetScienceRover, SizeAndStructure) {
  const ScienceRover rover = make_science_rover();
  const TriangleMesh& m = rover.mesh;
  EXPECT_NO_THROW(m.check());
  const Eigen::AlignedBox3d b = m.bounds();
  EXPECT_GE(b.sizes().x(), 0.6);
  EXPECT_LE(b.sizes().x(), 0.9);
  EXPECT_NEAR(b.center().x(), 0.0, 0.05);  // origin under the centre
  EXPECT_NEAR(b.center().y(), 0.0, 1e-12);
  EXPECT_GT(b.sizes().y(), 0.5);
  EXPECT_LT(b.sizes().y(), 0.8);
  EXPECT_NEAR(b.max().z(), 0.90, 1e-9);  // camera head on the mast
  EXPECT_GE(m.triangle_count(), 300u);
  EXPECT_LE(m.triangle_count(), 5000u);
  EXPECT_TRUE(parts_closed(m));
  EXPECT_GT(m.signed_volume(), 0.6 * 0.4 * 0.15);
  // Parts have distinct albedos: at least wheels, body, deck, cache, handle.
  const std::set<float> albedos(m.albedo.begin(), m.albedo.end());
  for (const float a : {target_albedo::kWheel, target_albedo::kBody, target_albedo::kSolarDeck,
                        target_albedo::kCache, target_albedo::kHandle}) {
    EXPECT_EQ(albedos.count(a), 1u) << a;
  }
  std::cout << "[ model ] science rover: " << m.triangle_count() << " triangles, " << m.vertices.size()
            << " vertices, " << b.sizes().transpose() << " m\n";
}

// --- Sample cache ----------------------------------------------------------------------------

TEST(TargetSampleCache, IsTheRoversCacheInItsOwnFrame) {
  const TriangleMesh cache = make_sample_cache();
  EXPECT_TRUE(parts_closed(cache));
  const Eigen::AlignedBox3d b = cache.bounds();
  EXPECT_NEAR(b.min().x(), -0.05, 1e-12);
  EXPECT_NEAR(b.max().x(), 0.05, 1e-12);
  EXPECT_NEAR(b.min().y(), -0.04, 1e-12);
  EXPECT_NEAR(b.max().y(), 0.04, 1e-12);
  EXPECT_NEAR(b.min().z(), 0.0, 1e-12);
  EXPECT_NEAR(b.max().z(), 0.09, 1e-12);  // handle top, 3 cm above the 6 cm container
  // The handle: 6 cm wide, 1 cm thick, its top 3 cm above the lid.
  Eigen::AlignedBox3d handle;
  for (const Vector3d& p : part_vertices(cache, target_albedo::kHandle)) handle.extend(p);
  EXPECT_NEAR(handle.sizes().x(), 0.06, 1e-12);
  EXPECT_NEAR(handle.sizes().y(), 0.01, 1e-12);
  EXPECT_NEAR(handle.max().z() - 0.06, 0.03, 1e-12);
  EXPECT_LT(handle.min().z(), 0.06);  // the legs reach into the lid

  // The rover carries exactly this mesh at T_target_cache, and the same handle frame.
  const ScienceRover rover = make_science_rover();
  std::set<std::tuple<double, double, double>> rover_vertices;
  for (const Vector3d& p : rover.mesh.vertices) rover_vertices.emplace(p.x(), p.y(), p.z());
  for (const Vector3d& q : cache.vertices) {
    const Vector3d p = rover.T_target_cache * q;
    EXPECT_EQ(rover_vertices.count({p.x(), p.y(), p.z()}), 1u);
  }
  EXPECT_TRUE((rover.T_target_cache * sample_cache_T_cache_handle()).isApprox(rover.T_target_handle, 1e-15));

  // As an a-priori point cloud: about one point per mm^2 at 1 mm, cache and handle albedos.
  const RangeMap cloud = sample_mesh_surface(cache, 0.001, 7);
  EXPECT_NEAR(static_cast<double>(cloud.size()), cache.surface_area() / 1e-6, 1.0);
  const std::set<float> intensities(cloud.intensity.begin(), cloud.intensity.end());
  EXPECT_EQ(intensities, (std::set<float>{target_albedo::kCache, target_albedo::kHandle}));
}

// --- Lander ----------------------------------------------------------------------------------

TEST(TargetLander, SizeBaseAndPetals) {
  const TriangleMesh m = make_lander();
  EXPECT_NO_THROW(m.check());
  EXPECT_TRUE(parts_closed(m));
  EXPECT_GE(m.triangle_count(), 200u);
  EXPECT_LE(m.triangle_count(), 5000u);
  const Eigen::AlignedBox3d b = m.bounds();
  EXPECT_NEAR(b.min().z(), 0.0, 1e-3);   // petal tips on the ground
  EXPECT_GE(b.max().z(), 0.95);          // camera head at about 1 m
  EXPECT_LE(b.max().z(), 1.2);
  EXPECT_GT(b.sizes().head<2>().minCoeff(), 2.0);  // petals open
  const MeshBvh bvh(m);

  // Base across at mid height: horizontal rays from both sides through the centre, along the
  // normals of the long sides (from a long side to the opposite corner cut: 1.04 m).
  MeshHit hit;
  for (const double deg : {30.0, 90.0, 150.0, 210.0, 270.0, 330.0}) {
    const Vector3d d(std::cos(deg * kPi / 180), std::sin(deg * kPi / 180), 0.0);
    const Vector3d centre(0, 0, 0.30);
    ASSERT_TRUE(bvh.intersect(centre - 3.0 * d, d, 6.0, hit));
    const double near = 3.0 - hit.t;
    ASSERT_TRUE(bvh.intersect(centre + 3.0 * d, -d, 6.0, hit));
    const double far = 3.0 - hit.t;
    EXPECT_GE(near + far, 1.0) << deg;
    EXPECT_LE(near + far, 1.5) << deg;
  }
  // Base height: 0.42 m, the instrument box on it reaching 0.50 m.
  EXPECT_NEAR(height_at(bvh, 0.25, -0.15), 0.42, 1e-12);
  EXPECT_NEAR(height_at(bvh, -0.10, 0.15), 0.50, 1e-12);

  // Each petal: lying open along its outward direction, its top a plane tilted 3, 4, 5 deg down
  // and outwards, 3 cm thick, the tip just above the ground.
  const double inradius = 1.4 / (2.0 * std::sqrt(3.0));
  const double outward_deg[3] = {150.0, 270.0, 30.0}, tilt_deg[3] = {3.0, 4.0, 5.0};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d d(std::cos(outward_deg[k] * kPi / 180), std::sin(outward_deg[k] * kPi / 180));
    const Eigen::Vector2d p1 = (inradius + 0.2) * d, p2 = (inradius + 0.8) * d, tip = (inradius + 0.95) * d;
    float albedo = 0;
    const double z1 = height_at(bvh, p1.x(), p1.y(), &albedo), z2 = height_at(bvh, p2.x(), p2.y());
    EXPECT_EQ(albedo, target_albedo::kLanderPetal);
    EXPECT_NEAR(std::atan2(z1 - z2, 0.6) * 180 / kPi, tilt_deg[k], 1e-9) << outward_deg[k];
    const double z_tip = height_at(bvh, tip.x(), tip.y());
    EXPECT_GT(z_tip, 0.03);
    EXPECT_LT(z_tip, 0.03 + 0.1 * std::sin(tilt_deg[k] * kPi / 180) + 1e-3);
    ASSERT_TRUE(bvh.intersect(Vector3d(p1.x(), p1.y(), 0.0), Vector3d::UnitZ(), 1.0, hit));  // from below
    EXPECT_NEAR(z1 - hit.t, 0.03 / std::cos(tilt_deg[k] * kPi / 180), 1e-9);
  }
  std::cout << "[ model ] lander: " << m.triangle_count() << " triangles, " << m.vertices.size()
            << " vertices, " << b.sizes().transpose() << " m\n";
}

// Not asserted: ns per ray for a camera 3 m from each model, printed for the record.
TEST(TargetModels, MicroTimingOfCameraRays) {
  for (const bool rover : {true, false}) {
    const MeshBvh bvh(rover ? make_science_rover().mesh : make_lander());
    const Vector3d camera(-3.0, -1.0, 1.2);
    const Vector3d look = (bvh.bounds().center() - camera).normalized();
    const Vector3d right = look.cross(Vector3d::UnitZ()).normalized(), up = right.cross(look);
    // A 60 x 45 deg field of view, 640 x 480 rays.
    int hits = 0;
    MeshHit hit;
    const auto t0 = std::chrono::steady_clock::now();
    for (int v = 0; v < 480; ++v) {
      for (int u = 0; u < 640; ++u) {
        const double x = std::tan(30.0 * kPi / 180) * (u - 319.5) / 320.0;
        const double y = std::tan(22.5 * kPi / 180) * (239.5 - v) / 240.0;
        hits += bvh.intersect(camera, (look + x * right + y * up).normalized(), 20.0, hit) ? 1 : 0;
      }
    }
    const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                      (640.0 * 480.0);
    std::cout << "[ timing ] " << (rover ? "science rover" : "lander") << " " << bvh.mesh().triangle_count()
              << " triangles, 3 m away: " << ns << " ns per ray over 640x480, " << hits << " hits\n";
    EXPECT_GT(hits, 0);
  }
}

// --- Committed model files -------------------------------------------------------------------

TEST(TargetModelFiles, CommittedPlyFilesEqualWhatTheCodeWrites) {
  const char* regenerate = std::getenv("ROVERKIT_REGENERATE_MODELS");
  const bool write_committed = regenerate != nullptr && std::string(regenerate) == "1";
  const fs::path committed = fs::path(ROVERKIT_DATA_DIR) / "models";
  const TempDir tmp;
  const fs::path out = write_committed ? committed : tmp.path();
  const std::vector<std::pair<std::string, TriangleMesh>> models{
      {"science-rover.ply", make_science_rover().mesh},
      {"sample-cache.ply", make_sample_cache()},
      {"lander.ply", make_lander()}};
  for (const auto& [name, mesh] : models) {
    write_mesh_ply(mesh, out / name);
    ASSERT_TRUE(fs::exists(committed / name)) << name << " is missing; ROVERKIT_REGENERATE_MODELS=1 writes it";
    EXPECT_TRUE(read_file(committed / name) == read_file(out / name))
        << committed / name << " differs from what the code writes now; if the change is intended, "
        << "regenerate with ROVERKIT_REGENERATE_MODELS=1 (data/models/README.md)";
  }
  if (write_committed) std::cout << "[ models ] wrote " << committed << "\n";
}

}  // namespace
}  // namespace roverkit::sim
