// Unit tests of the simulated terrain (issue 3): world config reading and checking, and the
// Terrain built from it (determinism, relief statistics, rock size-frequency law, normals, albedo
// texture, soft soil, ray intersection).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/sim/terrain.hpp"
#include "roverkit/sim/world_config.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::sim {
namespace {

using roverkit::testing::expect_input_error;

/// A small world (4 m at 1 cm) so each test builds in well under a second.
WorldConfig small_world(std::uint64_t seed = 7) {
  WorldConfig c;
  c.seed = seed;
  c.terrain.size_m = 4.0;
  return c;
}

// --- WorldConfig ----------------------------------------------------------------------------

TEST(WorldConfig, DefaultsPassCheck) { EXPECT_NO_THROW(WorldConfig{}.check()); }

TEST(WorldConfig, PitYamlLoads) {
  const WorldConfig c = read_world_config(std::string(ROVERKIT_DATA_DIR) + "/worlds/pit.yaml");
  const WorldConfig d;
  EXPECT_EQ(c.seed, 1u);
  EXPECT_DOUBLE_EQ(c.terrain.size_m, 12.0);
  EXPECT_DOUBLE_EQ(c.terrain.resolution_m, 0.01);
  EXPECT_DOUBLE_EQ(c.rocks.sfd_exponent, 2.5);
  EXPECT_DOUBLE_EQ(c.rocks.max_diameter_m, 0.30);
  // pit.yaml documents the defaults: it states the same values.
  EXPECT_DOUBLE_EQ(c.terrain.rms_height_m, d.terrain.rms_height_m);
  EXPECT_DOUBLE_EQ(c.rocks.density_per_m2, d.rocks.density_per_m2);
  EXPECT_EQ(c.soil.patches, d.soil.patches);
  EXPECT_DOUBLE_EQ(c.texture.finest_scale_m, d.texture.finest_scale_m);
  EXPECT_EQ(c.sun.enabled, d.sun.enabled);
  EXPECT_DOUBLE_EQ(c.sun.elevation_deg, d.sun.elevation_deg);
}

TEST(WorldConfig, ReadsNestedKeysAndKeepsDefaults) {
  const WorldConfig c = parse_world_config(
      "seed: 42\nterrain:\n  size_m: 6\nrocks:\n  sfd_exponent: 3.0\nsun:\n  enabled: false\n", "w.yaml");
  EXPECT_EQ(c.seed, 42u);
  EXPECT_DOUBLE_EQ(c.terrain.size_m, 6.0);
  EXPECT_DOUBLE_EQ(c.terrain.resolution_m, 0.01);
  EXPECT_DOUBLE_EQ(c.rocks.sfd_exponent, 3.0);
  EXPECT_FALSE(c.sun.enabled);
}

TEST(WorldConfig, UnknownKeyIsInputErrorWithLine) {
  const InputError e = expect_input_error(
      [] { parse_world_config("seed: 1\nrocks:\n  density_per_m2: 1\n  colour: red\n", "w.yaml"); });
  EXPECT_NE(e.message().find("rocks.colour"), std::string::npos) << e.message();
  EXPECT_EQ(e.file(), "w.yaml");
  EXPECT_EQ(e.line(), 4);
  const InputError top = expect_input_error([] { parse_world_config("seed: 1\nsky: blue\n", "w.yaml"); });
  EXPECT_NE(top.message().find("sky"), std::string::npos);
  EXPECT_EQ(top.line(), 2);
}

TEST(WorldConfig, BadValuesInFileNameTheKey) {
  const InputError e = expect_input_error(
      [] { parse_world_config("terrain:\n  resolution_m: -0.01\n", "w.yaml"); });
  EXPECT_NE(e.message().find("terrain.resolution_m"), std::string::npos) << e.message();
  EXPECT_EQ(e.file(), "w.yaml");
  expect_input_error([] { parse_world_config("terrain:\n  rms_height_m: .nan\n", "w.yaml"); });
  expect_input_error([] { parse_world_config("seed: -3\n", "w.yaml"); });
  expect_input_error([] { parse_world_config("seed: x\n", "w.yaml"); });
}

TEST(WorldConfig, CheckRejectsNanAndNegative) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* key;
    void (*set)(WorldConfig&, double);
  };
  const Case cases[] = {
      {"terrain.size_m", [](WorldConfig& c, double v) { c.terrain.size_m = v; }},
      {"terrain.resolution_m", [](WorldConfig& c, double v) { c.terrain.resolution_m = v; }},
      {"terrain.base_wavelength_m", [](WorldConfig& c, double v) { c.terrain.base_wavelength_m = v; }},
      {"terrain.rms_height_m", [](WorldConfig& c, double v) { c.terrain.rms_height_m = v; }},
      {"terrain.persistence", [](WorldConfig& c, double v) { c.terrain.persistence = v; }},
      {"rocks.density_per_m2", [](WorldConfig& c, double v) { c.rocks.density_per_m2 = v; }},
      {"rocks.sfd_exponent", [](WorldConfig& c, double v) { c.rocks.sfd_exponent = v; }},
      {"rocks.min_diameter_m", [](WorldConfig& c, double v) { c.rocks.min_diameter_m = v; }},
      {"rocks.max_diameter_m", [](WorldConfig& c, double v) { c.rocks.max_diameter_m = v; }},
      {"rocks.height_ratio", [](WorldConfig& c, double v) { c.rocks.height_ratio = v; }},
      {"rocks.clear_radius_m", [](WorldConfig& c, double v) { c.rocks.clear_radius_m = v; }},
      {"soil.radius_min_m", [](WorldConfig& c, double v) { c.soil.radius_min_m = v; }},
      {"soil.radius_max_m", [](WorldConfig& c, double v) { c.soil.radius_max_m = v; }},
      {"soil.slip", [](WorldConfig& c, double v) { c.soil.slip = v; }},
      {"soil.edge_m", [](WorldConfig& c, double v) { c.soil.edge_m = v; }},
      {"texture.base_albedo", [](WorldConfig& c, double v) { c.texture.base_albedo = v; }},
      {"texture.contrast", [](WorldConfig& c, double v) { c.texture.contrast = v; }},
      {"texture.finest_scale_m", [](WorldConfig& c, double v) { c.texture.finest_scale_m = v; }},
      {"texture.coarse_scale_m", [](WorldConfig& c, double v) { c.texture.coarse_scale_m = v; }},
      {"texture.persistence", [](WorldConfig& c, double v) { c.texture.persistence = v; }},
      {"sun.azimuth_deg", [](WorldConfig& c, double v) { c.sun.azimuth_deg = v; }},
      {"sun.elevation_deg", [](WorldConfig& c, double v) { c.sun.elevation_deg = v; }},
  };
  for (const Case& k : cases) {
    for (double bad : {nan, -1.0}) {
      if (bad == -1.0 && std::string(k.key) == "sun.azimuth_deg") continue;  // any finite azimuth
      WorldConfig c;
      k.set(c, bad);
      const InputError e = expect_input_error([&] { c.check(); });
      EXPECT_NE(e.message().find(k.key), std::string::npos) << k.key << " = " << bad << ": " << e.message();
    }
  }
  WorldConfig c;
  c.rocks.max_diameter_m = 0.01;  // below min
  expect_input_error([&] { c.check(); });
  c = WorldConfig{};
  c.terrain.octaves = 0;
  expect_input_error([&] { c.check(); });
  c = WorldConfig{};
  c.soil.patches = -1;
  expect_input_error([&] { c.check(); });
  expect_input_error([&] { Terrain t(c); });  // the constructor checks too
}

// --- Terrain --------------------------------------------------------------------------------

TEST(Terrain, SameSeedIsBitIdenticalDifferentSeedDiffers) {
  const Terrain a(small_world(7)), b(small_world(7)), c(small_world(8));
  ASSERT_EQ(a.heights_m().size(), b.heights_m().size());
  EXPECT_TRUE(a.heights_m() == b.heights_m());  // exact float equality
  ASSERT_EQ(a.rocks().size(), b.rocks().size());
  for (std::size_t k = 0; k < a.rocks().size(); ++k) {
    EXPECT_EQ(a.rocks()[k].x_m, b.rocks()[k].x_m);
    EXPECT_EQ(a.rocks()[k].diameter_m, b.rocks()[k].diameter_m);
  }
  EXPECT_EQ(a.albedo(0.123, -0.456), b.albedo(0.123, -0.456));
  EXPECT_EQ(a.soil_patches().front().x_m, b.soil_patches().front().x_m);
  EXPECT_FALSE(a.heights_m() == c.heights_m());
  EXPECT_NE(a.rocks().front().x_m, c.rocks().front().x_m);
  EXPECT_NE(a.albedo(0.123, -0.456), c.albedo(0.123, -0.456));
}

TEST(Terrain, GridCoversTheSquareAndReliefIsZeroAtOrigin) {
  const Terrain t(small_world());
  EXPECT_EQ(t.nodes_per_side(), 401);
  EXPECT_DOUBLE_EQ(t.resolution_m(), 0.01);
  EXPECT_NEAR(t.height(0.0, 0.0), 0.0, 1e-6);  // rocks keep clear of the start pose
  // Clamped at the border.
  EXPECT_EQ(t.height(10.0, 0.3), t.height(2.0, 0.3));
  EXPECT_EQ(t.height(-10.0, -10.0), static_cast<double>(t.node_height(0, 0)));
}

TEST(Terrain, ReliefRmsMatchesConfig) {
  WorldConfig c = small_world();
  c.rocks.density_per_m2 = 0.0;
  c.terrain.rms_height_m = 0.05;
  const Terrain t(c);
  double sum = 0.0, sum2 = 0.0;
  for (float h : t.heights_m()) {
    sum += static_cast<double>(h);
    sum2 += static_cast<double>(h) * static_cast<double>(h);
  }
  const double n = static_cast<double>(t.heights_m().size());
  const double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sd, 0.05, 0.002);
  EXPECT_LT(t.max_height_m() - t.min_height_m(), 12 * 0.05);
  EXPECT_GT(t.max_height_m() - t.min_height_m(), 2 * 0.05);
}

TEST(Terrain, RockSizeFrequencyFollowsPowerLaw) {
  WorldConfig c;  // the full 12 m pit, with enough rocks for a good fit
  c.rocks.density_per_m2 = 20.0;
  c.terrain.octaves = 2;  // the relief does not matter here; keep the build quick
  const Terrain t(c);
  std::vector<double> d;
  for (const Rock& r : t.rocks()) d.push_back(r.diameter_m);
  ASSERT_GT(d.size(), 2500u);
  for (double v : d) {
    EXPECT_GE(v, c.rocks.min_diameter_m);
    EXPECT_LE(v, c.rocks.max_diameter_m);
  }
  // Cumulative counts at log-spaced diameters from Dmin to Dmax/3 (away from the truncation),
  // least-squares slope of log N(>D) on log D.
  std::vector<double> lx, ly;
  for (int k = 0; k <= 10; ++k) {
    const double D = c.rocks.min_diameter_m * std::pow(10.0, k / 20.0);  // to Dmax / 3
    const auto n = std::count_if(d.begin(), d.end(), [&](double v) { return v >= D; });
    if (n < 5) continue;
    lx.push_back(std::log(D));
    ly.push_back(std::log(static_cast<double>(n)));
  }
  ASSERT_GE(lx.size(), 8u);
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < lx.size(); ++k) mx += lx[k], my += ly[k];
  mx /= static_cast<double>(lx.size());
  my /= static_cast<double>(lx.size());
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < lx.size(); ++k) sxy += (lx[k] - mx) * (ly[k] - my), sxx += (lx[k] - mx) * (lx[k] - mx);
  EXPECT_NEAR(-sxy / sxx, c.rocks.sfd_exponent, 0.3);
  // Default density: the count is density x area.
  const Terrain pit(WorldConfig{});
  EXPECT_NEAR(static_cast<double>(pit.rocks().size()), 2.0 * 144.0, 1.0);
  const double d_max = std::max_element(pit.rocks().begin(), pit.rocks().end(), [](const Rock& a, const Rock& b) {
                         return a.diameter_m < b.diameter_m;
                       })->diameter_m;
  EXPECT_LE(d_max, 0.30);
  EXPECT_GT(d_max, 0.12);  // "few large": some, but not many (288 rocks: ~18 above 10 cm)
}

TEST(Terrain, RocksRaiseTheHeightAtTheirCentres) {
  WorldConfig c = small_world();
  const Terrain with(c);
  c.rocks.density_per_m2 = 0.0;
  const Terrain bare(c);  // same relief: rocks draw from their own random stream
  ASSERT_FALSE(with.rocks().empty());
  for (const Rock& r : with.rocks()) {
    EXPECT_NEAR(r.height_m, 0.5 * r.diameter_m, 1e-12);
    EXPECT_GE(std::hypot(r.x_m, r.y_m), c.rocks.clear_radius_m + 0.5 * r.diameter_m);
    const double rise = with.height(r.x_m, r.y_m) - bare.height(r.x_m, r.y_m);
    // The 1 cm grid samples small domes coarsely; large ones nearly at their peak.
    EXPECT_GT(rise, (r.diameter_m >= 0.1 ? 0.85 : 0.25) * r.height_m) << "rock D = " << r.diameter_m;
    EXPECT_LT(rise, with.max_height_m() - bare.min_height_m());
  }
}

TEST(Terrain, NormalOfTiltedPlane) {
  WorldConfig c = small_world();
  c.terrain.rms_height_m = 0.0;
  c.rocks.density_per_m2 = 0.0;
  c.terrain.slope_dzdx = 0.1;
  c.terrain.slope_dzdy = -0.25;
  const Terrain t(c);
  const Eigen::Vector3d expected = Eigen::Vector3d(-0.1, 0.25, 1.0).normalized();
  for (const auto& p : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.234, -0.567), Eigen::Vector2d(-1.9, 1.9)}) {
    EXPECT_NEAR(t.height(p.x(), p.y()), 0.1 * p.x() - 0.25 * p.y(), 1e-5);
    EXPECT_LT((t.normal(p.x(), p.y()) - expected).norm(), 1e-5);
  }
}

TEST(Terrain, NormalMatchesFiniteDifferencesOnRelief) {
  const Terrain t(small_world());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.8, 1.8);
  for (int k = 0; k < 50; ++k) {
    const double x = u(rng), y = u(rng), e = 0.01;
    const Eigen::Vector3d tx(2 * e, 0.0, t.height(x + e, y) - t.height(x - e, y));
    const Eigen::Vector3d ty(0.0, 2 * e, t.height(x, y + e) - t.height(x, y - e));
    const Eigen::Vector3d n = t.normal(x, y);
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    EXPECT_GT(n.z(), 0.0);
    EXPECT_NEAR(n.dot(tx.normalized()), 0.0, 1e-9);
    EXPECT_NEAR(n.dot(ty.normalized()), 0.0, 1e-9);
  }
}

TEST(Terrain, AlbedoInRangeWithDetailAtTheTextureScale) {
  const Terrain t(small_world());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.9, 1.9);
  double sum = 0, sum2 = 0, diff2_1cm = 0, diff2_2mm = 0;
  constexpr int kN = 20000;
  for (int k = 0; k < kN; ++k) {
    const double x = u(rng), y = u(rng);
    const double a = t.albedo(x, y);
    ASSERT_GE(a, 0.0);
    ASSERT_LE(a, 1.0);
    sum += a;
    sum2 += a * a;
    diff2_1cm += std::pow(t.albedo(x + 0.01, y) - a, 2);
    diff2_2mm += std::pow(t.albedo(x, y + 0.002) - a, 2);
  }
  const double mean = sum / kN, sd = std::sqrt(sum2 / kN - mean * mean);
  EXPECT_NEAR(mean, 0.25, 0.03);
  EXPECT_NEAR(sd, 0.08, 0.02);
  // Stereo needs contrast between neighbouring pixels: 1 cm apart, and below the 1 cm grid.
  EXPECT_GT(std::sqrt(diff2_1cm / kN), 0.025);  // measured 0.035 (albedo units)
  EXPECT_GT(std::sqrt(diff2_2mm / kN), 0.008);  // measured 0.014
  // Extreme settings stay in [0, 1].
  WorldConfig c = small_world();
  c.texture.base_albedo = 0.95;
  c.texture.contrast = 0.5;
  const Terrain bright(c);
  for (int k = 0; k < 2000; ++k) {
    const double a = bright.albedo(u(rng), u(rng));
    EXPECT_GE(a, 0.0);
    EXPECT_LE(a, 1.0);
  }
}

TEST(Terrain, RocksAreBrighterByAlbedoDelta) {
  WorldConfig c = small_world();
  c.rocks.albedo_delta = 0.2;
  const Terrain with(c);
  c.rocks.density_per_m2 = 0.0;
  const Terrain bare(c);  // same texture stream
  const Rock& r = with.rocks().front();
  EXPECT_NEAR(with.albedo(r.x_m, r.y_m) - bare.albedo(r.x_m, r.y_m), 0.2, 1e-12);
}

TEST(Terrain, SoilSlipZeroAwayFromPatchesAndFactorAtCentre) {
  WorldConfig c = small_world();
  c.soil.patches = 2;
  c.soil.slip = 0.7;
  const Terrain t(c);
  ASSERT_EQ(t.soil_patches().size(), 2u);
  for (const SoilPatch& p : t.soil_patches()) {
    EXPECT_GE(p.radius_m, c.soil.radius_min_m);
    EXPECT_LE(p.radius_m, c.soil.radius_max_m);
    EXPECT_NEAR(t.soil_slip(p.x_m, p.y_m), 0.7, 1e-12);
    EXPECT_NEAR(t.soil_slip(p.x_m + p.radius_m, p.y_m), 0.35, 1e-9);  // half way at the radius
  }
  // Far from every patch.
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  int far = 0;
  for (int k = 0; k < 500; ++k) {
    const double x = u(rng), y = u(rng);
    bool is_far = true;
    for (const SoilPatch& p : t.soil_patches())
      is_far = is_far && std::hypot(x - p.x_m, y - p.y_m) > p.radius_m + c.soil.edge_m;
    if (!is_far) continue;
    ++far;
    EXPECT_EQ(t.soil_slip(x, y), 0.0);
  }
  EXPECT_GT(far, 50);
  // Smooth rim: monotone from the centre outwards.
  const SoilPatch& p = t.soil_patches().front();
  double prev = 1.0;
  for (double r = 0.0; r < p.radius_m + c.soil.edge_m; r += 0.005) {
    const double s = t.soil_slip(p.x_m + r, p.y_m);
    EXPECT_LE(s, prev + 1e-12);
    prev = s;
  }
}

TEST(Terrain, SunDirection) {
  WorldConfig c = small_world();
  c.sun.azimuth_deg = 90.0;
  c.sun.elevation_deg = 30.0;
  const Terrain t(c);
  ASSERT_TRUE(t.sun_direction().has_value());
  EXPECT_LT((*t.sun_direction() - Eigen::Vector3d(0.0, std::cos(M_PI / 6), 0.5)).norm(), 1e-12);
  c.sun.enabled = false;
  EXPECT_FALSE(Terrain(c).sun_direction().has_value());
}

/// Reference: march at 0.2 mm then bisect on height(), inside the map square only (intersect()
/// treats leaving the square as a miss).
bool brute_force_intersect(const Terrain& t, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double range,
                           double& t_hit) {
  const double step = 0.0002;
  auto f = [&](double s) {
    const Eigen::Vector3d p = o + s * d;
    return p.z() - t.height(p.x(), p.y());
  };
  double prev = 0.0;
  const double half_m = 0.5 * t.size_m();
  for (double s = step; s <= range; s += step) {
    const Eigen::Vector3d p = o + s * d;
    if (std::abs(p.x()) > half_m || std::abs(p.y()) > half_m) return false;
    if (f(s) <= 0.0) {
      double lo = prev, hi = s;
      for (int k = 0; k < 40; ++k) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) <= 0.0 ? hi : lo) = mid;
      }
      t_hit = hi;
      return true;
    }
    prev = s;
  }
  return false;
}

TEST(Terrain, VerticalRayHitsAtHeight) {
  const Terrain t(small_world());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.9, 1.9);
  for (int k = 0; k < 200; ++k) {
    const double x = u(rng), y = u(rng);
    double t_hit = 0.0;
    ASSERT_TRUE(t.intersect(Eigen::Vector3d(x, y, 2.0), Eigen::Vector3d(0, 0, -1), 10.0, t_hit));
    EXPECT_NEAR(2.0 - t_hit, t.height(x, y), 1e-3);
  }
  // Rock tops too.
  for (const Rock& r : t.rocks()) {
    double t_hit = 0.0;
    ASSERT_TRUE(t.intersect(Eigen::Vector3d(r.x_m, r.y_m, 1.0), Eigen::Vector3d(0, 0, -1), 5.0, t_hit));
    EXPECT_NEAR(1.0 - t_hit, t.height(r.x_m, r.y_m), 1e-3);
  }
}

TEST(Terrain, ObliqueRaysAgreeWithBruteForce) {
  const Terrain t(small_world());
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1.5, 1.5), az(-M_PI, M_PI), dep(5.0, 70.0);
  int hits = 0;
  for (int k = 0; k < 200; ++k) {
    const double x = u(rng), y = u(rng);
    const Eigen::Vector3d o(x, y, t.height(x, y) + 0.2);
    const double a = az(rng), e = dep(rng) * M_PI / 180.0;
    const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), -std::sin(e));
    const double range = 3.0;
    double t_fast = -1.0, t_ref = -1.0;
    const bool hit_fast = t.intersect(o, d, range, t_fast);
    const bool hit_ref = brute_force_intersect(t, o, d, range, t_ref);
    ASSERT_EQ(hit_fast, hit_ref) << "ray " << k;
    if (!hit_ref) continue;
    ++hits;
    EXPECT_NEAR(t_fast, t_ref, 0.002) << "ray " << k;
    const Eigen::Vector3d p = o + t_fast * d;
    EXPECT_NEAR(p.z(), t.height(p.x(), p.y()), 1e-3);
  }
  EXPECT_GT(hits, 150);
}

TEST(Terrain, RaysThatMiss) {
  const Terrain t(small_world());
  double t_hit = 0.0;
  const Eigen::Vector3d o(0.1, 0.2, t.height(0.1, 0.2) + 0.5);
  EXPECT_FALSE(t.intersect(o, Eigen::Vector3d(0, 0, 1), 100.0, t_hit));                       // up
  EXPECT_FALSE(t.intersect(o, Eigen::Vector3d(1, 1, 0.2).normalized(), 100.0, t_hit));        // sky
  EXPECT_FALSE(t.intersect(o, Eigen::Vector3d(0, 0, -1), 0.1, t_hit));                         // range
  EXPECT_FALSE(t.intersect(Eigen::Vector3d(5, 0, 1), Eigen::Vector3d(0, 0, -1), 10.0, t_hit)); // off map
  // An origin below the ground hits at once.
  EXPECT_TRUE(t.intersect(Eigen::Vector3d(0.1, 0.2, t.height(0.1, 0.2) - 0.01), Eigen::Vector3d(1, 0, 0), 1.0, t_hit));
  EXPECT_EQ(t_hit, 0.0);
  // Shallow ray that skims a flat tilted plane: exact geometry.
  WorldConfig c = small_world();
  c.terrain.rms_height_m = 0.0;
  c.rocks.density_per_m2 = 0.0;
  c.terrain.slope_dzdx = 0.05;
  const Terrain plane(c);
  const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.3, -0.02).normalized();  // towards the uphill
  ASSERT_TRUE(plane.intersect(Eigen::Vector3d(-1.5, -0.5, 0.1), d, 10.0, t_hit));
  const Eigen::Vector3d p = Eigen::Vector3d(-1.5, -0.5, 0.1) + t_hit * d;
  EXPECT_NEAR(p.z(), 0.05 * p.x(), 1e-6);
}

}  // namespace
}  // namespace roverkit::sim
