// Unit tests of the evaluation module: the TUM tools' association and alignment rules, RPE pair
// selection (TUM fixed delta and evo consecutive), the KITTI metric, and the reference figures
// of evo and the KITTI devkit on KITTI 00 (asserted here independently of the golden files).

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>

#include "pose_matchers.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/evaluation/alignment.hpp"
#include "roverkit/evaluation/association.hpp"
#include "roverkit/evaluation/trajectory_metrics.hpp"
#include "roverkit/io/trajectory_io.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::evaluation {
namespace {

using roverkit::testing::PoseNear;
using roverkit::testing::PoseTolerance;

// associate.py, literally: all pairs inside the bound, sorted by (diff, ref, est), greedy.
std::vector<std::pair<std::size_t, std::size_t>> brute_force_associate(
    const std::vector<double>& ref, const std::vector<double>& est, double max_diff, double offset) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> c;
  for (std::size_t r = 0; r < ref.size(); ++r)
    for (std::size_t e = 0; e < est.size(); ++e)
      if (std::abs(ref[r] - (est[e] + offset)) < max_diff) c.emplace_back(std::abs(ref[r] - (est[e] + offset)), r, e);
  std::sort(c.begin(), c.end());
  std::vector<char> ur(ref.size()), ue(est.size());
  std::vector<std::pair<std::size_t, std::size_t>> m;
  for (const auto& [d, r, e] : c) {
    if (ur[r] || ue[e]) continue;
    ur[r] = ue[e] = 1;
    m.emplace_back(r, e);
  }
  std::sort(m.begin(), m.end());
  return m;
}

TEST(Association, TakesClosestPairsFirstAndEachStampOnce) {
  const std::vector<double> ref = {0.0, 1.0, 2.0, 3.0};
  const std::vector<double> est = {0.01, 0.99, 1.005, 2.5, 3.0};
  const Association a = associate(ref, est, 0.02);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a.ref_index, (std::vector<std::size_t>{0, 1, 3}));
  EXPECT_EQ(a.est_index, (std::vector<std::size_t>{0, 2, 4}));  // 1.005 beats 0.99 for ref 1.0
}

TEST(Association, BoundIsStrictAndOffsetShiftsTheEstimate) {
  const std::vector<double> ref = {0.0, 1.0};
  EXPECT_EQ(associate(ref, {0.5, 1.5}, 0.5).size(), 0u);  // |diff| == bound is not a match
  const Association a = associate(ref, {10.0, 11.0}, 0.02, -10.0);
  EXPECT_EQ(a.size(), 2u);
}

TEST(Association, MatchesAssociatePyOnRandomStamps) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.03, 0.03);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> ref, est;
    double t = 0;
    for (int i = 0; i < 200; ++i) ref.push_back(t += 0.033);
    t = 0;
    for (int i = 0; i < 150; ++i) est.push_back(t += 0.045 + jitter(rng) * 0.2);
    for (const double offset : {0.0, 0.01}) {
      const Association a = associate(ref, est, 0.02, offset);
      const auto want = brute_force_associate(ref, est, 0.02, offset);
      ASSERT_EQ(a.size(), want.size()) << "trial " << trial;
      for (std::size_t k = 0; k < want.size(); ++k) {
        EXPECT_EQ(a.ref_index[k], want[k].first);
        EXPECT_EQ(a.est_index[k], want[k].second);
      }
    }
  }
}

TEST(Association, RejectsNonPositiveBound) {
  EXPECT_THROW(associate({0.0}, {0.0}, 0.0), UsageError);
  EXPECT_THROW(associate({0.0}, {0.0}, std::nan("")), UsageError);
}

TEST(ClosestIndex, PicksNearestAndLowerOnTies) {
  const std::vector<double> v = {0.0, 1.0, 2.0, 4.0};
  EXPECT_EQ(closest_index(v, -5.0), 0u);
  EXPECT_EQ(closest_index(v, 0.4), 0u);
  EXPECT_EQ(closest_index(v, 0.5), 0u);  // tie: the lower index
  EXPECT_EQ(closest_index(v, 0.6), 1u);
  EXPECT_EQ(closest_index(v, 3.1), 3u);
  EXPECT_EQ(closest_index(v, 9.0), 3u);
}

Eigen::Matrix3Xd random_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 3.0);
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) = Eigen::Vector3d(g(rng), g(rng), g(rng));
  return p;
}

TEST(Umeyama, RecoversRigidAndSimilarityTransforms) {
  const auto poses = roverkit::testing::test_poses(11, 20);
  const Eigen::Matrix3Xd est = random_points(30, 5);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Isometry3d& T = poses[i];
    const Eigen::Matrix3Xd ref = (T.linear() * est).colwise() + T.translation();
    const Alignment rigid = umeyama(est, ref, false);
    EXPECT_THAT(rigid.T_ref_est, PoseNear(T, PoseTolerance{1e-9, 1e-8})) << "case " << i;
    EXPECT_DOUBLE_EQ(rigid.scale, 1.0);
    const Eigen::Matrix3Xd ref_scaled = ((2.5 * T.linear()) * est).colwise() + T.translation();
    const Alignment sim = umeyama(est, ref_scaled, true);
    EXPECT_NEAR(sim.scale, 2.5, 1e-9) << "case " << i;
    EXPECT_THAT(sim.T_ref_est, PoseNear(T, PoseTolerance{1e-9, 1e-8})) << "case " << i;
  }
}

TEST(Umeyama, NeverReturnsAReflection) {
  // Points mirrored in a plane: the best proper rotation, not the reflection.
  const Eigen::Matrix3Xd est = random_points(20, 9);
  Eigen::Matrix3Xd ref = est;
  ref.row(2) *= -1.0;
  const Alignment a = umeyama(est, ref, false);
  EXPECT_NEAR(a.T_ref_est.linear().determinant(), 1.0, 1e-12);
}

TEST(Umeyama, RejectsTooFewOrCollinearPoints) {
  EXPECT_THROW(umeyama(random_points(2, 1), random_points(2, 2), false), ComputationError);
  Eigen::Matrix3Xd line(3, 5);
  for (int i = 0; i < 5; ++i) line.col(i) = Eigen::Vector3d(i, 2.0 * i, -i);
  EXPECT_THROW(umeyama(line, line, false), ComputationError);
}

// A planar track: 0.1 m steps, turning 5 degrees every step from step 10 on.
Trajectory arc_track(int n, double step_m = 0.1) {
  Trajectory t;
  Pose2 p;
  for (int k = 0; k < n; ++k) {
    t.push_back(k, pose_from_planar(p));
    p = compose(p, Pose2{step_m, 0.0, k >= 10 ? deg_to_rad(5.0) : 0.0});
  }
  return t;
}

/// `t` with every position moved by `offset` in the world frame [m].
Trajectory translated(const Trajectory& t, const Eigen::Vector3d& offset) {
  Trajectory out;
  for (std::size_t k = 0; k < t.size(); ++k) {
    Eigen::Isometry3d T = t.poses[k];
    T.translation() += offset;
    out.push_back(t.stamps[k], T);
  }
  return out;
}

TEST(Alignment, FirstMakesTheFirstPosesCoincide) {
  const Trajectory ref = arc_track(30);
  Trajectory est;
  Eigen::Isometry3d offset = pose_from_xyzrpy((Vector6d() << 1, 2, 0.3, 0.1, -0.2, 0.7).finished());
  for (std::size_t k = 0; k < ref.size(); ++k) est.push_back(ref.stamps[k], offset * ref.poses[k]);
  const Alignment a = align_trajectories(est, ref, AlignmentMode::kFirst);
  for (std::size_t k = 0; k < ref.size(); ++k) {
    EXPECT_THAT(a.apply(est.poses[k]), PoseNear(ref.poses[k], PoseTolerance{1e-9, 1e-9}));
  }
}

TEST(Alignment, FirstYawKeepsAPlanarEstimateLevel) {
  // The reference starts tilted (roll 1 deg, pitch -2 deg) and moved; the estimate is the same
  // planar track, level and in its own frame. first-yaw puts it on the reference's first
  // position and yaw and leaves it level (z constant); first would tilt it by the start attitude.
  const Trajectory planar = arc_track(30);
  const Eigen::Isometry3d start = pose_from_xyzrpy(
      (Vector6d() << 1, 2, 0.3, deg_to_rad(1.0), deg_to_rad(-2.0), 0.7).finished());
  Trajectory ref, est;
  for (std::size_t k = 0; k < planar.size(); ++k) {
    Eigen::Isometry3d level = Eigen::Isometry3d::Identity();
    level.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    level.translation() = start.translation();
    ref.push_back(planar.stamps[k],
                  level * planar.poses[k] * (planar.poses[0].inverse() * level.inverse() * start));
    est.push_back(planar.stamps[k], planar.poses[k]);
  }
  const Alignment a = align_trajectories(est, ref, AlignmentMode::kFirstYaw);
  EXPECT_LT((a.apply(est.poses[0]).translation() - ref.poses[0].translation()).norm(), 1e-12);
  for (std::size_t k = 0; k < est.size(); ++k) {
    const Eigen::Isometry3d e = a.apply(est.poses[k]);
    EXPECT_NEAR(e.translation().z(), 0.3, 1e-12);  // level: the start's height throughout
    EXPECT_LT((e.translation() - ref.poses[k].translation()).norm(),
              1e-9);  // the path itself is level here
    EXPECT_NEAR(std::atan2(e.linear()(1, 0), e.linear()(0, 0)),
                std::atan2(ref.poses[k].linear()(1, 0), ref.poses[k].linear()(0, 0)), 0.05);
  }
  // first: the estimate is tilted by the reference's start attitude; its height drifts.
  const Alignment f = align_trajectories(est, ref, AlignmentMode::kFirst);
  EXPECT_GT(std::abs(f.apply(est.poses.back()).translation().z() - 0.3), 0.02);
  EXPECT_EQ(parse_alignment_mode("first-yaw"), AlignmentMode::kFirstYaw);
  EXPECT_EQ(to_string(AlignmentMode::kFirstYaw), "first-yaw");
}

TEST(Evaluate, HorizontalErrorLeavesOutHeight) {
  // The estimate is the reference lifted by 3 cm and shifted 4 cm along x: 5 cm in all, 4 cm
  // in the x-y plane, at every pose.
  const Trajectory ref = arc_track(20);
  const Trajectory est = translated(ref, Eigen::Vector3d(0.04, 0.0, 0.03));
  EvaluationOptions o;
  o.align = AlignmentMode::kNone;
  const EvaluationReport r = evaluate_trajectory(est, ref, o);
  EXPECT_NEAR(r.final_position_m, 0.05, 1e-12);
  EXPECT_NEAR(r.final_horizontal_m, 0.04, 1e-12);
  EXPECT_NEAR(r.max_error_m, 0.05, 1e-12);
  EXPECT_NEAR(r.max_horizontal_error_m, 0.04, 1e-12);
}

TEST(Evaluate, NeesTurnsTheCovarianceWithTheAlignment) {
  // A straight reference along world x. The estimate is the same path written in a frame turned
  // by 90 deg, each pose but the first 10 cm off along that frame's x, where its covariance puts
  // 0.01 m^2 (0.04 m^2 along its y). Aligned on the first pose, the error lies along the
  // reference's y, and so must the 0.01 m^2: NEES 1 at every pose. Unturned it would be 0.25.
  constexpr double kPi = 3.14159265358979323846;
  Trajectory ref, est;
  const Eigen::Isometry3d T_est_ref(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  std::vector<Eigen::Matrix3d> P;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Isometry3d T_ref(Eigen::Translation3d(0.2 * k, 0.0, 0.0));
    ref.push_back(k, T_ref);
    est.push_back(k, Eigen::Translation3d(k > 0 ? 0.1 : 0.0, 0.0, 0.0) * T_est_ref * T_ref);
    P.push_back(Eigen::Vector3d(0.01, 0.04, 1e-4).asDiagonal());
  }
  EvaluationOptions o;
  o.align = AlignmentMode::kFirst;
  const EvaluationReport r = evaluate_trajectory(est, ref, o, &P);
  EXPECT_TRUE(r.has_covariance);
  EXPECT_EQ(r.nees_count, 5u);  // the first estimate pose left out
  EXPECT_NEAR(r.anees, 1.0, 1e-9);
  EXPECT_NEAR(r.nees_median, 1.0, 1e-9);
  // Without a covariance there is no NEES; with the wrong number of rows, an InputError.
  EXPECT_FALSE(evaluate_trajectory(est, ref, o).has_covariance);
  P.pop_back();
  EXPECT_THROW(evaluate_trajectory(est, ref, o, &P), InputError);
}

TEST(Evaluate, RigidOffsetVanishesUnderSE3ButNotWithout) {
  const Trajectory ref = arc_track(40);
  const Trajectory est = translated(ref, Eigen::Vector3d(1.0, 0.0, 0.0));
  EvaluationOptions o;
  const EvaluationReport se3 = evaluate_trajectory(est, ref, o);
  EXPECT_NEAR(se3.ate.rmse, 0.0, 1e-9);
  o.align = AlignmentMode::kNone;
  const EvaluationReport none = evaluate_trajectory(est, ref, o);
  EXPECT_NEAR(none.ate.rmse, 1.0, 1e-12);
  EXPECT_NEAR(none.ate.max, 1.0, 1e-12);
  EXPECT_NEAR(none.final_position_m, 1.0, 1e-12);
  EXPECT_NEAR(none.max_error_m, 1.0, 1e-12);
  EXPECT_NEAR(none.rpe.trans.rmse, 0.0, 1e-12);  // relative motion is unaffected
}

TEST(Evaluate, HeadingDriftShowsInFinalHeadingAndRpe) {
  const Trajectory ref = arc_track(50);
  Trajectory est;
  Pose2 p;
  for (int k = 0; k < 50; ++k) {  // same steps, 0.1 degree extra yaw per step
    est.push_back(k, pose_from_planar(p));
    p = compose(p, Pose2{0.1, 0.0, (k >= 10 ? deg_to_rad(5.0) : 0.0) + deg_to_rad(0.1)});
  }
  EvaluationOptions o;
  o.align = AlignmentMode::kFirst;
  o.delta = 5;
  const EvaluationReport r = evaluate_trajectory(est, ref, o);
  EXPECT_NEAR(r.final_heading_deg, 4.9, 1e-9);  // 49 steps x 0.1 degree
  EXPECT_NEAR(r.rpe.rot_deg.mean, 0.5, 1e-9);   // 5 steps x 0.1 degree
  EXPECT_NEAR(r.rpe.rot_deg.max, 0.5, 1e-9);
  EXPECT_GT(r.max_error_m, 0.0);
  EXPECT_DOUBLE_EQ(r.max_error_m, r.ate.max);
}

TEST(Evaluate, FailsWhenTooFewPosesMatch) {
  const Trajectory ref = arc_track(5);
  Trajectory est;
  for (std::size_t k = 0; k < ref.size(); ++k) est.push_back(ref.stamps[k] + 100.0, ref.poses[k]);
  EXPECT_THROW(evaluate_trajectory(est, ref, EvaluationOptions{}), ComputationError);
}

// No pair a delta apart (5 poses, 4 frames: the only candidate ends at the last pose, which TUM
// drops): the report keeps every RPE field, pair_count 0 and the figures NaN (.nan in YAML),
// which evaluate-trajectory warns about (review: it said nothing).
TEST(Evaluate, NoRpePairKeepsTheFieldsAsNan) {
  const Trajectory t = arc_track(5);
  EvaluationOptions o;
  o.align = AlignmentMode::kNone;
  o.delta = 4;
  const EvaluationReport r = evaluate_trajectory(t, t, o);
  EXPECT_EQ(r.rpe_pair_count, 0u);
  EXPECT_EQ(r.rpe.trans.count, 0u);
  EXPECT_TRUE(std::isnan(r.rpe.trans.rmse));
  EXPECT_TRUE(std::isnan(r.rpe.rot_deg.max));
  EXPECT_EQ(r.ate.rmse, 0.0);  // the rest of the report as ever
  const std::string yaml = report_yaml(r, o);
  EXPECT_NE(yaml.find("  pair_count: 0\n  trans_rmse: .nan\n  trans_mean: .nan\n"),
            std::string::npos)
      << yaml;
  EXPECT_NE(yaml.find("  rot_max_deg: .nan\n"), std::string::npos) << yaml;
  // A delta shorter than any step, in metres: no pair either.
  o.delta = 1e-300;
  o.delta_unit = DeltaUnit::kMetres;
  EXPECT_EQ(evaluate_trajectory(t, t, o).rpe_pair_count, 0u);
}

TEST(RpePairs, TumFixedDeltaInFrames) {
  const Trajectory t = arc_track(10);
  const auto pairs = rpe_pairs(t, 3, DeltaUnit::kFrames, RpePairs::kAll);
  // i = 0..5 give j = i + 3 <= 8; i = 6 reaches the last pose (9), which TUM drops, as every
  // later i whose target lies beyond the end.
  ASSERT_EQ(pairs.size(), 6u);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    EXPECT_EQ(pairs[k].first, k);
    EXPECT_EQ(pairs[k].second, k + 3);
  }
}

TEST(RpePairs, EvoConsecutiveInFramesAndMetres) {
  const Trajectory t = arc_track(10);  // 0.1 m steps
  const auto f = rpe_pairs(t, 4, DeltaUnit::kFrames, RpePairs::kConsecutive);
  EXPECT_EQ(f, (std::vector<std::pair<std::size_t, std::size_t>>{{0, 4}, {4, 8}}));
  // Path reset at each chosen pose: ids 3, 6, 9 (0.3 m each, with a little rounding slack).
  const auto m = rpe_pairs(t, 0.29, DeltaUnit::kMetres, RpePairs::kConsecutive);
  EXPECT_EQ(m, (std::vector<std::pair<std::size_t, std::size_t>>{{3, 6}, {6, 9}}));
  EXPECT_THROW(rpe_pairs(t, 1.5, DeltaUnit::kFrames, RpePairs::kConsecutive), UsageError);
}

TEST(ErrorStats, MatchesNumpyConventions) {
  const ErrorStats odd = error_stats({3.0, 1.0, 2.0});
  EXPECT_DOUBLE_EQ(odd.median, 2.0);
  EXPECT_DOUBLE_EQ(odd.mean, 2.0);
  EXPECT_DOUBLE_EQ(odd.rmse, std::sqrt(14.0 / 3.0));
  EXPECT_DOUBLE_EQ(odd.std, std::sqrt(2.0 / 3.0));  // population std, as numpy's default
  EXPECT_DOUBLE_EQ(error_stats({4.0, 1.0, 2.0, 3.0}).median, 2.5);
  EXPECT_TRUE(std::isnan(error_stats({}).rmse));
}

TEST(KittiMetric, ZeroForAPerfectEstimateAndScaleErrorInPercent) {
  Trajectory ref;  // 200 m straight ahead, with a little sideways weave
  for (int k = 0; k < 400; ++k) {
    ref.push_back(k, pose_from_planar(Pose2{0.5 * k, 0.2 * std::sin(0.05 * k), 0.0}));
  }
  EXPECT_NEAR(kitti_metric(ref, ref, {50, 100}).trans_percent, 0.0, 1e-9);
  Trajectory est;  // the same path, 1 % longer
  for (std::size_t k = 0; k < ref.size(); ++k) {
    Eigen::Isometry3d T = ref.poses[k];
    T.translation() *= 1.01;
    est.push_back(ref.stamps[k], T);
  }
  const KittiResult r = kitti_metric(est, ref, {50, 100});
  EXPECT_GT(r.segments, 0u);
  EXPECT_NEAR(r.rot_deg_per_m, 0.0, 1e-9);
  // |t_err| = 1 % of the chord; a segment ends at the first pose beyond its length, so the
  // chord is a little longer than the nominal length.
  EXPECT_NEAR(r.trans_percent, 1.0, 0.02);
}

// The reference figures of design's tools on KITTI 00 (../shared/data/trajectories/README.md).
class Kitti00 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string dir = std::string(ROVERKIT_SHARED_DATA_DIR) + "/trajectories/";
    est_ = new Trajectory(io::read_kitti(dir + "KITTI_00_ORB.txt"));
    ref_ = new Trajectory(io::read_kitti(dir + "KITTI_00_gt.txt"));
  }
  static void TearDownTestSuite() {
    delete est_;
    delete ref_;
  }
  static Trajectory* est_;
  static Trajectory* ref_;
};
Trajectory* Kitti00::est_ = nullptr;
Trajectory* Kitti00::ref_ = nullptr;

TEST_F(Kitti00, AteMatchesEvo) {
  EvaluationOptions o;  // se3 alignment, as `evo_ape kitti -a`
  const EvaluationReport r = evaluate_trajectory(*est_, *ref_, o);
  EXPECT_EQ(r.matched, 4541u);
  EXPECT_NEAR(r.ate.rmse, 1.3034497, 1e-6);
  EXPECT_NEAR(r.ate.mean, 1.1569971, 1e-6);
  EXPECT_NEAR(r.ate.median, 1.0656248, 1e-6);
  EXPECT_NEAR(r.ate.std, 0.6002823, 1e-6);
  EXPECT_NEAR(r.ate.max, 3.5879491, 1e-6);
  EXPECT_NEAR(r.ate.min, 0.0693132, 1e-6);
  EXPECT_NEAR(r.ate.sse, 7715.0734, 1e-3);
}

TEST_F(Kitti00, RpeMatchesEvoConsecutive10m) {
  EvaluationOptions o;
  o.delta = 10;
  o.delta_unit = DeltaUnit::kMetres;
  o.rpe_pairs = RpePairs::kConsecutive;
  const EvaluationReport r = evaluate_trajectory(*est_, *ref_, o);
  EXPECT_NEAR(r.rpe.trans.rmse, 0.2262613, 1e-6);
  EXPECT_NEAR(r.rpe.trans.mean, 0.1690174, 1e-6);
  EXPECT_NEAR(r.rpe.trans.median, 0.1384843, 1e-6);
  EXPECT_NEAR(r.rpe.trans.max, 1.2722091, 1e-6);
  EXPECT_NEAR(r.rpe.trans.min, 0.0253227, 1e-6);
}

TEST_F(Kitti00, KittiMetricMatchesDevkitLogic) {
  const KittiResult k = kitti_metric(*est_, *ref_, {100, 200, 300, 400, 500, 600, 700, 800});
  EXPECT_EQ(k.segments, 3283u);
  EXPECT_NEAR(k.trans_percent, 0.6997, 5e-5);
  EXPECT_NEAR(k.rot_deg_per_m, 0.002533, 5e-7);
  const double t_ref[] = {1.0090, 0.8744, 0.7809, 0.7189, 0.6553, 0.5720, 0.4926, 0.4159};
  const double r_ref[] = {0.006141, 0.003526, 0.002528, 0.002072, 0.001712, 0.001486, 0.001205, 0.001000};
  ASSERT_EQ(k.per_length.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_NEAR(k.per_length[i].trans_percent, t_ref[i], 5e-5) << k.per_length[i].length_m << " m";
    EXPECT_NEAR(k.per_length[i].rot_deg_per_m, r_ref[i], 5e-7) << k.per_length[i].length_m << " m";
  }
}

}  // namespace
}  // namespace roverkit::evaluation
