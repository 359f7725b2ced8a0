// PreparedMap (registration/prepared_map): registering prepared maps gives bit for bit what
// registering the range maps gives, in the default and the paper mode, with and without a voxel
// and sigma, blended normals; one prepared map serves as the fixed map of several pairs and the
// moving map of others, from several threads at once; maps prepared under other options are
// refused.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "expect_error.hpp"
#include "registration_fixtures.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/registration/icp.hpp"
#include "roverkit/registration/prepared_map.hpp"
#include "roverkit/sim/seeded_random.hpp"
#include "roverkit/stereo/triangulation.hpp"

namespace roverkit::registration {
namespace {

using test::bun000;
using test::bun045;
using test::T_bun000_bun045;

std::shared_ptr<const RangeMap> shared(const RangeMap& m) {
  return std::make_shared<const RangeMap>(m);
}

const RangeMap& bun000_4mm() {
  static const RangeMap m = stereo::voxel_downsample(bun000(), 0.004);
  return m;
}
const RangeMap& bun045_4mm() {
  static const RangeMap m = stereo::voxel_downsample(bun045(), 0.004);
  return m;
}

// The reference pose perturbed by 5 deg about a random axis through the fixed centroid and 5 mm.
Eigen::Isometry3d start(unsigned seed) {
  std::mt19937_64 rng(seed);
  const Eigen::Vector3d pivot = bun000_4mm().points.cast<double>().rowwise().mean();
  const Eigen::Vector3d axis = sim::random_unit(rng), dir = sim::random_unit(rng);
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = Eigen::AngleAxisd(deg_to_rad(5.0), axis).toRotationMatrix();
  D.translation() = pivot - D.linear() * pivot + 0.005 * dir;
  return D * T_bun000_bun045();
}

// The same result, bit for bit (time aside).
void expect_identical(const RegistrationResult& a, const RegistrationResult& b) {
  EXPECT_EQ(a.T_fixed_moving.matrix(), b.T_fixed_moving.matrix());
  EXPECT_EQ(a.covariance.xyzrpy, b.covariance.xyzrpy);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.total_iterations, b.total_iterations);
  EXPECT_EQ(a.levels, b.levels);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.degenerate, b.degenerate);
  EXPECT_EQ(a.fixed_points, b.fixed_points);
  EXPECT_EQ(a.moving_points, b.moving_points);
  EXPECT_EQ(a.failure, b.failure);
  if (std::isnan(a.rmse_m)) {
    EXPECT_TRUE(std::isnan(b.rmse_m));
  } else {
    EXPECT_EQ(a.rmse_m, b.rmse_m);
  }
}

// With a per-point sigma (the stereo maps' case): 1 mm growing with the distance from the origin.
RangeMap with_sigma(const RangeMap& m) {
  RangeMap out = m;
  out.sigma.resize(m.size());
  for (std::size_t i = 0; i < m.size(); ++i)
    out.sigma[i] = 0.001f + 0.002f * m.points.col(static_cast<Eigen::Index>(i)).norm();
  return out;
}

TEST(PreparedMap, SameResultAsTheRangeMaps) {
  struct Case {
    const char* name;
    RegistrationOptions options;
    bool sigma;
  };
  std::vector<Case> cases(5);
  cases[0].name = "defaults";
  cases[1].name = "voxel 6 mm, sigma";
  cases[1].options.voxel_m = 0.006;
  cases[1].sigma = true;
  cases[2].name = "degeneracy scale, face normals";
  cases[2].options.degeneracy_scale_m = 0.02;
  cases[2].options.normals = "face";
  cases[3].name = "paper mode";
  cases[3].options.mode = "paper";
  cases[4].name = "blended normals, sigma (the moving map's fans too)";
  cases[4].options.normals = "blended";
  cases[4].sigma = true;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const RangeMap fixed = c.sigma ? with_sigma(bun000_4mm()) : bun000_4mm();
    const RangeMap moving = c.sigma ? with_sigma(bun045_4mm()) : bun045_4mm();
    const PreparedMap f(shared(fixed), c.options), m(shared(moving), c.options);
    const RegistrationResult direct = register_maps(fixed, moving, start(1), c.options);
    const RegistrationResult prepared = register_maps(f, m, start(1), c.options);
    EXPECT_TRUE(direct.converged) << direct.failure;
    expect_identical(direct, prepared);
  }
}

TEST(PreparedMap, ServesSeveralPairsAsFixedAndAsMoving) {
  // bun045 -> bun000 twice from different starts, then bun000 -> bun045: each prepared map is
  // the fixed one in one pair and the moving one in another, with its levels already built.
  const RegistrationOptions o;
  const PreparedMap f(shared(bun000_4mm()), o), m(shared(bun045_4mm()), o);
  for (const unsigned seed : {2u, 3u}) {
    SCOPED_TRACE(seed);
    expect_identical(register_maps(bun000_4mm(), bun045_4mm(), start(seed), o),
                     register_maps(f, m, start(seed), o));
  }
  const Eigen::Isometry3d back = start(4).inverse();
  expect_identical(register_maps(bun045_4mm(), bun000_4mm(), back, o),
                   register_maps(m, f, back, o));
  expect_identical(register_maps(bun000_4mm(), bun045_4mm(), start(2), o),
                   register_maps(f, m, start(2), o));
}

TEST(PreparedMap, BestOfGuessesAsOnTheRangeMaps) {
  const RegistrationOptions o;
  const std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> guesses = {
      start(5), start(6), start(7)};
  std::size_t chosen_direct = 9, chosen_prepared = 9;
  const RegistrationResult direct =
      register_best_of(bun000_4mm(), bun045_4mm(), guesses, o, &chosen_direct);
  const PreparedMap f(shared(bun000_4mm()), o), m(shared(bun045_4mm()), o);
  const RegistrationResult prepared = register_best_of(f, m, guesses, o, &chosen_prepared);
  EXPECT_EQ(chosen_direct, chosen_prepared);
  expect_identical(direct, prepared);
}

TEST(PreparedMap, ThreadsShareThePreparedMaps) {
  // Four registrations of the same prepared pair at once, each level built by whichever thread
  // asks first: every result as the range maps give it.
  const RegistrationOptions o;
  const PreparedMap f(shared(bun000_4mm()), o), m(shared(bun045_4mm()), o);
  std::vector<RegistrationResult> results(4);
  std::vector<std::thread> pool;
  for (std::size_t k = 0; k < results.size(); ++k)
    pool.emplace_back(
        [&, k] { results[k] = register_maps(f, m, start(10 + static_cast<unsigned>(k % 2)), o); });
  for (std::thread& t : pool) t.join();
  for (std::size_t k = 0; k < results.size(); ++k) {
    SCOPED_TRACE(k);
    expect_identical(
        register_maps(bun000_4mm(), bun045_4mm(), start(10 + static_cast<unsigned>(k % 2)), o),
        results[k]);
  }
}

TEST(PreparedMap, OtherOptionsAreRefused) {
  RegistrationOptions prepared_with;
  prepared_with.voxel_m = 0.006;
  const PreparedMap f(shared(bun000_4mm()), prepared_with), m(shared(bun045_4mm()), prepared_with);
  EXPECT_EQ(f.usable_points(), bun000_4mm().size());
  for (int k = 0; k < 4; ++k) {
    RegistrationOptions o = prepared_with;
    if (k == 0) o.voxel_m = 0.0;
    if (k == 1) o.min_range_m = 0.01;
    if (k == 2) o.max_range_m = 1.0;
    if (k == 3) o.normal_neighbours = 6;
    SCOPED_TRACE(k);
    const InputError e = testing::expect_input_error([&] { register_maps(f, m, start(1), o); });
    EXPECT_NE(e.message().find("prepared with other"), std::string::npos) << e.message();
  }
}

}  // namespace
}  // namespace roverkit::registration
