#pragma once
// The synthetic terrain of bench_registration's scaling table and of the registration unit tests:
// a smooth height field sampled at random, two independent clouds of it and the motion between
// them. Header-only, portable draws (sim/seeded_random), so the bench and the tests see the same
// clouds for the same seed.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>

#include "roverkit/core/range_map.hpp"
#include "roverkit/sim/seeded_random.hpp"

namespace roverkit::test {

/// A smooth terrain-like height field on [-0.5, 0.5]^2 m: three oblique sine waves (wavelengths
/// 0.27-0.8 m, amplitudes 2-4 cm) and four Gaussian bumps (4-7 cm high, 5-10 cm wide), so the
/// normals spread over all directions and no motion is degenerate.
inline double terrain_height(double x, double y) {
  const double k = 2.0 * M_PI;
  double z = 0.04 * std::sin(k * (1.3 * x + 0.4 * y) + 0.3) +
             0.03 * std::sin(k * (-0.5 * x + 1.7 * y) + 1.1) +
             0.02 * std::sin(k * (2.9 * x + 2.3 * y) + 2.0);
  struct Bump {
    double x, y, h, s;
  };
  for (const Bump& b : {Bump{0.20, 0.10, 0.06, 0.08}, Bump{-0.25, 0.30, 0.05, 0.06},
                        Bump{0.10, -0.30, -0.04, 0.10}, Bump{-0.30, -0.20, 0.07, 0.05}}) {
    const double d2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y);
    z += b.h * std::exp(-d2 / (2.0 * b.s * b.s));
  }
  return z;
}

/// Standard normal by Box-Muller on the portable uniforms (no std:: distributions). Not
/// sim::standard_normal, which draws u1 by rejecting 0 rather than as 1 - u: the clouds (and the
/// bench's published scaling table) stay those of the draws made so far.
inline double gaussian(std::mt19937_64& rng) {
  const double u1 = 1.0 - sim::uniform01(rng);  // (0, 1]
  const double u2 = sim::uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

/// N points uniform over the terrain in the world frame, plus isotropic Gaussian noise of
/// sigma_m, expressed in a frame F with p_F = T_F_world * p_world.
inline RangeMap sample_terrain(std::size_t n, const Eigen::Isometry3d& T_F_world, double sigma_m,
                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  RangeMap m;
  m.points.resize(3, static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double x = sim::uniform01(rng) - 0.5, y = sim::uniform01(rng) - 0.5;
    Eigen::Vector3d p(x, y, terrain_height(x, y));
    for (int c = 0; c < 3; ++c) p[c] += sigma_m * gaussian(rng);
    m.points.col(static_cast<Eigen::Index>(i)) = (T_F_world * p).cast<float>();
  }
  return m;
}

/// One synthetic pair of seed s: fixed = the world frame; the moving frame is the fixed one
/// moved by 5 cm in a random direction and 5 deg about a random axis (T_gt = T_fixed_moving);
/// the two clouds are sampled independently (different seeds), 0.5 mm noise each.
struct SyntheticPair {
  RangeMap fixed, moving;
  Eigen::Isometry3d T_gt;
};

inline SyntheticPair synthetic_pair(std::size_t n, unsigned s) {
  std::mt19937_64 rng(7000 + s);
  const Eigen::Vector3d axis = sim::random_unit(rng);
  const Eigen::Vector3d dir = sim::random_unit(rng);
  Eigen::Isometry3d T_gt = Eigen::Isometry3d::Identity();
  T_gt.linear() = Eigen::AngleAxisd(5.0 * M_PI / 180.0, axis).toRotationMatrix();
  T_gt.translation() = 0.05 * dir;
  const double sigma = 0.0005;
  return {sample_terrain(n, Eigen::Isometry3d::Identity(), sigma, 2 * s + 100),
          sample_terrain(n, T_gt.inverse(), sigma, 2 * s + 101), T_gt};
}

}  // namespace roverkit::test
