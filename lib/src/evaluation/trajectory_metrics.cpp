#include "roverkit/evaluation/trajectory_metrics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::evaluation {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Cumulative path length along the positions of a trajectory [m].
std::vector<double> path_distances(const Trajectory& t) {
  std::vector<double> d(t.size(), 0.0);
  for (std::size_t i = 1; i < t.size(); ++i) {
    d[i] = d[i - 1] + (t.poses[i].translation() - t.poses[i - 1].translation()).norm();
  }
  return d;
}

// General 4x4 inverse for poses read from text: poses here are exact rotations (re-orthonormalised
// on reading), so the rigid inverse is exact.
Eigen::Isometry3d relative(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return a.inverse() * b;  // a^-1 b
}
}  // namespace

ErrorStats error_stats(std::vector<double> e) {
  ErrorStats s;
  s.count = e.size();
  if (e.empty()) {
    s.rmse = s.mean = s.median = s.std = s.min = s.max = s.sse = kNaN;
    return s;
  }
  const double n = static_cast<double>(e.size());
  double sum = 0, sse = 0;
  for (const double v : e) {
    sum += v;
    sse += v * v;
  }
  s.sse = sse;
  s.mean = sum / n;
  s.rmse = std::sqrt(sse / n);
  double var = 0;
  for (const double v : e) var += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(var / n);
  std::sort(e.begin(), e.end());
  s.min = e.front();
  s.max = e.back();
  const std::size_t m = e.size() / 2;
  s.median = e.size() % 2 ? e[m] : 0.5 * (e[m - 1] + e[m]);  // numpy's median
  return s;
}

DeltaUnit parse_delta_unit(const std::string& name) {
  if (name == "frames" || name == "f") return DeltaUnit::kFrames;
  if (name == "m") return DeltaUnit::kMetres;
  if (name == "s") return DeltaUnit::kSeconds;
  throw UsageError("unknown delta unit '" + name + "' (frames, m, s)");
}

RpePairs parse_rpe_pairs(const std::string& name) {
  if (name == "all") return RpePairs::kAll;
  if (name == "consecutive") return RpePairs::kConsecutive;
  throw UsageError("unknown RPE pair mode '" + name + "' (all, consecutive)");
}

std::vector<std::pair<std::size_t, std::size_t>> rpe_pairs(const Trajectory& t, double delta,
                                                           DeltaUnit unit, RpePairs mode) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  if (t.size() < 2) return pairs;
  if (!(delta > 0)) throw UsageError("RPE delta must be > 0");
  std::vector<double> index(t.size());
  switch (unit) {
    case DeltaUnit::kFrames: std::iota(index.begin(), index.end(), 0.0); break;
    case DeltaUnit::kMetres: index = path_distances(t); break;
    case DeltaUnit::kSeconds: index = t.stamps; break;
  }
  if (mode == RpePairs::kAll) {
    // TUM evaluate_rpe.py --fixed_delta: j closest to index_i + delta; j == last is dropped
    // (it is where every i beyond the end lands).
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::size_t j = closest_index(index, index[i] + delta);
      if (j != t.size() - 1 && j > i) pairs.emplace_back(i, j);
    }
    return pairs;
  }
  // evo's consecutive pairs.
  std::vector<std::size_t> ids;
  if (unit == DeltaUnit::kFrames) {
    const auto step = static_cast<std::size_t>(std::llround(delta));
    if (step == 0 || std::abs(delta - static_cast<double>(step)) > 1e-9) {
      throw UsageError("RPE delta in frames must be a whole number >= 1");
    }
    for (std::size_t i = 0; i < t.size(); i += step) ids.push_back(i);
  } else {
    // Path (or time) accumulated since the last chosen pose, reset to 0 when delta is reached.
    double acc = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (i > 0) acc += index[i] - index[i - 1];
      if (acc >= delta) {
        ids.push_back(i);
        acc = 0.0;
      }
    }
  }
  for (std::size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  return pairs;
}

RpeResult relative_pose_error(const Trajectory& est, const Trajectory& ref,
                              const std::vector<std::pair<std::size_t, std::size_t>>& pairs) {
  ROVERKIT_ASSERT(est.size() == ref.size(), "RPE: sizes differ");
  std::vector<double> trans, rot;
  trans.reserve(pairs.size());
  rot.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    const Eigen::Isometry3d Q = relative(ref.poses[i], ref.poses[j]);
    const Eigen::Isometry3d P = relative(est.poses[i], est.poses[j]);
    const Eigen::Isometry3d E = Q.inverse() * P;
    trans.push_back(E.translation().norm());
    rot.push_back(rad_to_deg(rotation_angle(E.linear())));
  }
  return {error_stats(std::move(trans)), error_stats(std::move(rot))};
}

KittiResult kitti_metric(const Trajectory& est, const Trajectory& ref,
                         const std::vector<double>& lengths_m, std::size_t step_frames) {
  ROVERKIT_ASSERT(est.size() == ref.size(), "KITTI: sizes differ");
  const std::vector<double> dist = path_distances(ref);
  KittiResult r;
  r.per_length.resize(lengths_m.size());
  double t_sum = 0, r_sum = 0;
  for (std::size_t k = 0; k < lengths_m.size(); ++k) r.per_length[k].length_m = lengths_m[k];
  for (std::size_t first = 0; first < ref.size(); first += step_frames) {
    for (std::size_t k = 0; k < lengths_m.size(); ++k) {
      const double len = lengths_m[k];
      // lastFrameFromSegmentLength: the first frame whose path exceeds dist[first] + len.
      const auto it = std::upper_bound(dist.begin() + static_cast<std::ptrdiff_t>(first), dist.end(),
                                       dist[first] + len);
      if (it == dist.end()) continue;
      const auto last = static_cast<std::size_t>(it - dist.begin());
      const Eigen::Isometry3d delta_gt = relative(ref.poses[first], ref.poses[last]);
      const Eigen::Isometry3d delta_est = relative(est.poses[first], est.poses[last]);
      const Eigen::Isometry3d E = delta_est.inverse() * delta_gt;
      // The devkit's rotationError: acos(clamp((trace - 1) / 2)).
      const double c = std::clamp(0.5 * (E.linear().trace() - 1.0), -1.0, 1.0);
      const double r_err = std::acos(c) / len;
      const double t_err = E.translation().norm() / len;
      auto& pl = r.per_length[k];
      pl.segments += 1;
      pl.trans_percent += t_err;
      pl.rot_deg_per_m += r_err;
      t_sum += t_err;
      r_sum += r_err;
      r.segments += 1;
    }
  }
  for (auto& pl : r.per_length) {
    if (pl.segments == 0) {
      pl.trans_percent = pl.rot_deg_per_m = kNaN;
      continue;
    }
    pl.trans_percent = 100.0 * pl.trans_percent / static_cast<double>(pl.segments);
    pl.rot_deg_per_m = rad_to_deg(pl.rot_deg_per_m / static_cast<double>(pl.segments));
  }
  if (r.segments == 0) {
    r.trans_percent = r.rot_deg_per_m = kNaN;
  } else {
    r.trans_percent = 100.0 * t_sum / static_cast<double>(r.segments);
    r.rot_deg_per_m = rad_to_deg(r_sum / static_cast<double>(r.segments));
  }
  return r;
}

EvaluationReport evaluate_trajectory(const Trajectory& estimate, const Trajectory& reference,
                                     const EvaluationOptions& opt,
                                     const std::vector<Eigen::Matrix3d>* covariance) {
  if (covariance != nullptr && covariance->size() != estimate.size()) {
    throw InputError("the covariance has " + std::to_string(covariance->size()) +
                     " rows for an estimate of " + std::to_string(estimate.size()) + " poses");
  }
  EvaluationReport rep;
  rep.estimate_poses = estimate.size();
  rep.reference_poses = reference.size();
  const Association assoc =
      associate(reference.stamps, estimate.stamps, opt.max_difference_s, opt.offset_s);
  rep.matched = assoc.size();
  if (rep.matched < 2) {
    throw ComputationError("only " + std::to_string(rep.matched) +
                           " poses match by timestamp (check --max-difference and --offset)");
  }
  Trajectory est, ref;
  for (std::size_t k = 0; k < assoc.size(); ++k) {
    est.push_back(estimate.stamps[assoc.est_index[k]], estimate.poses[assoc.est_index[k]]);
    ref.push_back(reference.stamps[assoc.ref_index[k]], reference.poses[assoc.ref_index[k]]);
  }
  rep.alignment = align_trajectories(est, ref, opt.align);
  Trajectory aligned;
  for (std::size_t k = 0; k < est.size(); ++k) {
    aligned.push_back(est.stamps[k], rep.alignment.apply(est.poses[k]));
  }

  // ATE, per-pose errors, maximum along the path.
  const auto n = static_cast<Eigen::Index>(ref.size());
  rep.est_positions.resize(3, n);
  rep.ref_positions.resize(3, n);
  std::vector<double> rot_errors;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const auto c = static_cast<Eigen::Index>(k);
    rep.est_positions.col(c) = aligned.poses[k].translation();
    rep.ref_positions.col(c) = ref.poses[k].translation();
    const double e = (aligned.poses[k].translation() - ref.poses[k].translation()).norm();
    rep.stamps.push_back(ref.stamps[k]);
    rep.errors_m.push_back(e);
    rot_errors.push_back(
        rad_to_deg(rotation_angle(ref.poses[k].linear().transpose() * aligned.poses[k].linear())));
    if (k == 0 || e > rep.max_error_m) {
      rep.max_error_m = e;
      rep.max_error_stamp = ref.stamps[k];
    }
    const double h = (aligned.poses[k].translation() - ref.poses[k].translation()).head<2>().norm();
    rep.max_horizontal_error_m = std::max(rep.max_horizontal_error_m, h);
  }
  rep.ate = error_stats(rep.errors_m);
  rep.ate_rot_deg = error_stats(rot_errors);
  const std::vector<double> dist = path_distances(ref);
  rep.reference_length_m = dist.back();

  // Final pose.
  const Eigen::Isometry3d& Te = aligned.poses.back();
  const Eigen::Isometry3d& Tr = ref.poses.back();
  rep.final_position_m = (Te.translation() - Tr.translation()).norm();
  rep.final_horizontal_m = (Te.translation() - Tr.translation()).head<2>().norm();
  rep.final_heading_deg =
      rad_to_deg(wrap_to_pi(planar_from_pose(Te).phi - planar_from_pose(Tr).phi));
  rep.final_rotation_deg = rad_to_deg(rotation_angle(Tr.linear().transpose() * Te.linear()));

  // RPE on the aligned estimate (rigid alignment leaves it unchanged; sim3 applies the scale).
  const auto pairs = rpe_pairs(aligned, opt.delta, opt.delta_unit, opt.rpe_pairs);
  rep.rpe_pair_count = pairs.size();
  rep.rpe = relative_pose_error(aligned, ref, pairs);

  if (opt.kitti) rep.kitti = kitti_metric(aligned, ref, opt.kitti_lengths_m);

  // NEES of the planar state (methods.md §3.6), the covariance turned into the reference frame by
  // the alignment's yaw; the estimate's first pose (P about 0) is left out.
  if (covariance != nullptr) {
    rep.has_covariance = true;
    const double yaw = planar_from_pose(rep.alignment.T_ref_est).phi;
    Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
    J.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(yaw).toRotationMatrix();
    std::vector<double> nees;
    for (std::size_t k = 0; k < assoc.size(); ++k) {
      if (assoc.est_index[k] == 0) continue;
      const Eigen::Matrix3d P = J * (*covariance)[assoc.est_index[k]] * J.transpose();
      const Pose2 a = planar_from_pose(aligned.poses[k]), r = planar_from_pose(ref.poses[k]);
      const Eigen::Vector3d e(r.x - a.x, r.y - a.y, wrap_to_pi(r.phi - a.phi));
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(P);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.vectorD().minCoeff() > 0.0))
        continue;
      nees.push_back(e.dot(ldlt.solve(e)));
    }
    rep.nees_count = nees.size();
    if (!nees.empty()) {
      rep.anees = std::accumulate(nees.begin(), nees.end(), 0.0) / static_cast<double>(nees.size());
      rep.nees_median = error_stats(nees).median;
    }
  }
  return rep;
}

namespace {
std::string num(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return io::format_double(v);
}
void stats_block(std::ostringstream& o, const std::string& indent, const ErrorStats& s) {
  o << indent << "rmse: " << num(s.rmse) << '\n'
    << indent << "mean: " << num(s.mean) << '\n'
    << indent << "median: " << num(s.median) << '\n'
    << indent << "std: " << num(s.std) << '\n'
    << indent << "min: " << num(s.min) << '\n'
    << indent << "max: " << num(s.max) << '\n'
    << indent << "count: " << s.count << '\n';
}
const char* unit_name(DeltaUnit u) {
  switch (u) {
    case DeltaUnit::kFrames: return "frames";
    case DeltaUnit::kMetres: return "m";
    case DeltaUnit::kSeconds: return "s";
  }
  return "?";
}
}  // namespace

std::string report_yaml(const EvaluationReport& r, const EvaluationOptions& opt) {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o << "# evaluate-trajectory report: errors in metres and degrees\n";
  o << "poses: {estimate: " << r.estimate_poses << ", reference: " << r.reference_poses
    << ", matched: " << r.matched << "}\n";
  o << "alignment:\n  mode: " << to_string(opt.align) << "\n  scale: " << num(r.alignment.scale)
    << "\n  T_ref_est: [";
  const Eigen::Matrix4d M = r.alignment.T_ref_est.matrix();
  for (int i = 0; i < 16; ++i) o << (i ? ", " : "") << num(M(i / 4, i % 4));
  o << "]\n";
  o << "reference_length_m: " << num(r.reference_length_m) << '\n';
  o << "ate:\n";
  stats_block(o, "  ", r.ate);
  o << "ate_rotation_deg:\n";
  stats_block(o, "  ", r.ate_rot_deg);
  o << "rpe:\n"
    << "  delta: " << num(opt.delta) << "\n  delta_unit: " << unit_name(opt.delta_unit)
    << "\n  pairs: " << (opt.rpe_pairs == RpePairs::kAll ? "all" : "consecutive")
    << "\n  pair_count: " << r.rpe_pair_count << '\n'
    << "  trans_rmse: " << num(r.rpe.trans.rmse) << '\n'
    << "  trans_mean: " << num(r.rpe.trans.mean) << '\n'
    << "  trans_median: " << num(r.rpe.trans.median) << '\n'
    << "  trans_max: " << num(r.rpe.trans.max) << '\n'
    << "  rot_rmse_deg: " << num(r.rpe.rot_deg.rmse) << '\n'
    << "  rot_mean_deg: " << num(r.rpe.rot_deg.mean) << '\n'
    << "  rot_max_deg: " << num(r.rpe.rot_deg.max) << '\n';
  o << "final:\n  position: " << num(r.final_position_m)
    << "\n  heading_deg: " << num(r.final_heading_deg)
    << "\n  rotation_deg: " << num(r.final_rotation_deg) << "\n  position_percent_of_path: "
    << num(r.reference_length_m > 0 ? 100.0 * r.final_position_m / r.reference_length_m : kNaN)
    << "\n  horizontal: " << num(r.final_horizontal_m) << '\n';
  o << "max_error: " << num(r.max_error_m) << '\n';
  o << "max_error_stamp: " << num(r.max_error_stamp) << '\n';
  o << "max_horizontal_error: " << num(r.max_horizontal_error_m) << '\n';
  if (r.has_covariance) {
    o << "consistency:\n  nees_count: " << r.nees_count << "\n  anees: " << num(r.anees)
      << "\n  nees_median: " << num(r.nees_median) << '\n';
  }
  if (r.kitti) {
    o << "kitti:\n  segments: " << r.kitti->segments
      << "\n  trans_percent: " << num(r.kitti->trans_percent)
      << "\n  rot_deg_per_m: " << num(r.kitti->rot_deg_per_m) << "\n  per_length:\n";
    for (const auto& pl : r.kitti->per_length) {
      o << "    - {length_m: " << num(pl.length_m) << ", segments: " << pl.segments
        << ", trans_percent: " << num(pl.trans_percent)
        << ", rot_deg_per_m: " << num(pl.rot_deg_per_m) << "}\n";
    }
  }
  return o.str();
}

}  // namespace roverkit::evaluation
