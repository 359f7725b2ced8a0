// The pose graph (fusion/pose_graph): consistent edges leave the start alone, a loop's misclosure
// is spread by the edges' covariances (against the closed-form weighted mean), noisy edges
// converge to the same optimum from a perturbed start, and bad edges are InputErrors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "expect_error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/fusion/pose_graph.hpp"
#include "roverkit/sim/seeded_random.hpp"

namespace roverkit::fusion {
namespace {

using roverkit::testing::expect_input_error;
using Poses = std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>;
using Edges = std::vector<PoseGraphEdge, Eigen::aligned_allocator<PoseGraphEdge>>;

Eigen::Isometry3d xyzrpy(double x, double y, double z, double r, double p, double w) {
  Vector6d v;
  v << x, y, z, r, p, w;
  return pose_from_xyzrpy(v);
}

PoseGraphEdge edge(std::size_t from, std::size_t to, const Eigen::Isometry3d& T,
                   double sigma = 0.01) {
  PoseGraphEdge e;
  e.from = from;
  e.to = to;
  e.T = T;
  e.covariance = Matrix6d::Identity() * sigma * sigma;
  return e;
}

// A spatial path of n poses (steps with roll, pitch and yaw) and the chain of its true motions.
Poses true_path(int n) {
  Poses p = {Eigen::Isometry3d::Identity()};
  for (int k = 1; k < n; ++k)
    p.push_back(p.back() * xyzrpy(0.15, 0.01 * k, 0.005, 0.02, -0.03, 0.1 * (k % 3 - 1)));
  return p;
}

// Appends the exact edges k -> k + span of a path, each with sigma.
void add_exact_edges(const Poses& truth, std::size_t span, double sigma, Edges& edges) {
  for (std::size_t k = 0; k + span < truth.size(); ++k)
    edges.push_back(edge(k, k + span, truth[k].inverse() * truth[k + span], sigma));
}

TEST(PoseGraph, ConsistentEdgesLeaveTheStartWhereItIs) {
  const Poses truth = true_path(6);
  Edges edges;
  add_exact_edges(truth, 1, 0.01, edges);
  add_exact_edges(truth, 2, 0.01, edges);
  const PoseGraphResult r = optimise_pose_graph(truth, edges);
  EXPECT_LT(r.cost, 1e-16);
  for (std::size_t k = 0; k < truth.size(); ++k)
    EXPECT_TRUE(r.poses[k].isApprox(truth[k], 1e-12)) << k;
}

TEST(PoseGraph, PerturbedStartReturnsToTheTruthWithNoiseFreeEdges) {
  const Poses truth = true_path(8);
  Edges edges;
  add_exact_edges(truth, 1, 0.01, edges);
  add_exact_edges(truth, 3, 0.03, edges);
  Poses start = truth;
  for (std::size_t k = 1; k < start.size(); ++k)
    start[k] = start[k] * xyzrpy(0.02, -0.03, 0.01, 0.02, 0.01, -0.05);  // cm and degrees off
  const PoseGraphResult r = optimise_pose_graph(start, edges);
  EXPECT_GT(r.cost_start, 10.0);
  EXPECT_LT(r.cost, 1e-12);
  for (std::size_t k = 0; k < truth.size(); ++k)
    EXPECT_TRUE(r.poses[k].isApprox(truth[k], 1e-8)) << k;
}

TEST(PoseGraph, TwoEdgesToOneNodeGiveTheirWeightedMean) {
  // Node 1 measured twice from node 0 along x: 1.00 m (sigma 1 cm) and 1.03 m (sigma 2 cm).
  // The weighted mean is (1.00 / 1e-4 + 1.03 / 4e-4) / (1 / 1e-4 + 1 / 4e-4) = 1.006 m.
  const Edges edges = {edge(0, 1, xyzrpy(1.00, 0, 0, 0, 0, 0), 0.01),
                       edge(0, 1, xyzrpy(1.03, 0, 0, 0, 0, 0), 0.02)};
  const Poses start = {Eigen::Isometry3d::Identity(), xyzrpy(1.00, 0, 0, 0, 0, 0)};
  const PoseGraphResult r = optimise_pose_graph(start, edges);
  EXPECT_NEAR(r.poses[1].translation().x(), 1.006, 1e-9);
  EXPECT_NEAR(r.poses[1].translation().y(), 0.0, 1e-12);
  // An edge written backwards (1 -> 0) counts the same.
  const Edges backwards = {edge(0, 1, xyzrpy(1.00, 0, 0, 0, 0, 0), 0.01),
                           edge(1, 0, xyzrpy(-1.03, 0, 0, 0, 0, 0), 0.02)};
  EXPECT_NEAR(optimise_pose_graph(start, backwards).poses[1].translation().x(), 1.006, 1e-9);
}

TEST(PoseGraph, NoisySkipEdgesLowerTheChainsHeadingError) {
  // 20 noisy consecutive edges and 19 noisy skip edges (independent noise): the graph's final
  // heading error, over 200 runs, is below the chain's (the skip edges add information).
  const Poses truth = true_path(21);
  std::mt19937_64 rng(3);
  const double s_rot = 0.002, s_t = 0.005;
  double chain2 = 0.0, graph2 = 0.0;
  for (int run = 0; run < 200; ++run) {
    const auto noisy = [&](const Eigen::Isometry3d& T) {
      return T * xyzrpy(s_t * sim::standard_normal(rng), s_t * sim::standard_normal(rng),
                        s_t * sim::standard_normal(rng), s_rot * sim::standard_normal(rng),
                        s_rot * sim::standard_normal(rng), s_rot * sim::standard_normal(rng));
    };
    Edges edges;
    Poses chain = {Eigen::Isometry3d::Identity()};
    for (std::size_t k = 0; k + 1 < truth.size(); ++k) {
      edges.push_back(edge(k, k + 1, noisy(truth[k].inverse() * truth[k + 1])));
      edges.back().covariance.diagonal() << s_t * s_t, s_t * s_t, s_t * s_t, s_rot * s_rot,
          s_rot * s_rot, s_rot * s_rot;
      chain.push_back(chain.back() * edges.back().T);
    }
    for (std::size_t k = 0; k + 2 < truth.size(); ++k) {
      edges.push_back(edge(k, k + 2, noisy(truth[k].inverse() * truth[k + 2])));
      edges.back().covariance = edges.front().covariance;
    }
    const PoseGraphResult r = optimise_pose_graph(chain, edges);
    const auto yaw_error = [&](const Eigen::Isometry3d& T) {
      return xyzrpy_from_pose(truth.back().inverse() * T)[5];
    };
    chain2 += std::pow(yaw_error(chain.back()), 2);
    graph2 += std::pow(yaw_error(r.poses.back()), 2);
  }
  // Skip edges as sure as the consecutive ones halve the heading variance of a long chain or
  // better.
  EXPECT_LT(graph2, 0.6 * chain2);
}

TEST(PoseGraph, BadEdgesAreInputErrors) {
  const Poses start = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  EXPECT_NE(std::string(expect_input_error([&] {
                          optimise_pose_graph(start, {edge(0, 2, Eigen::Isometry3d::Identity())});
                        }).what())
                .find("does not join two of the 2 nodes"),
            std::string::npos);
  EXPECT_NE(std::string(expect_input_error([&] {
                          optimise_pose_graph(start, {edge(1, 1, Eigen::Isometry3d::Identity())});
                        }).what())
                .find("does not join"),
            std::string::npos);
  PoseGraphEdge e = edge(0, 1, Eigen::Isometry3d::Identity());
  e.covariance(5, 5) = -1.0;
  EXPECT_NE(std::string(expect_input_error([&] { optimise_pose_graph(start, {e}); }).what())
                .find("not symmetric positive definite"),
            std::string::npos);
  e = edge(0, 1, Eigen::Isometry3d::Identity());
  e.covariance(0, 1) = 1e-5;  // not symmetric
  EXPECT_NE(std::string(expect_input_error([&] { optimise_pose_graph(start, {e}); }).what())
                .find("not symmetric positive definite"),
            std::string::npos);
}

}  // namespace
}  // namespace roverkit::fusion
