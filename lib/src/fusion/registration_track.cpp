#include "roverkit/fusion/registration_track.hpp"

#include <Eigen/StdVector>
#include <algorithm>
#include <map>
#include <unordered_map>
#include <utility>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/fusion/pose_graph.hpp"

namespace roverkit::fusion {
namespace {

Pose2 to_pose2(const PlanarState& s) { return Pose2{s.x_m, s.y_m, s.phi_rad}; }

}  // namespace

RegistrationTrack registration_track(const std::vector<io::OdometryRow>& odometry,
                                     const std::vector<io::RegistrationRow>& registrations,
                                     const WheelGeometry& geometry,
                                     const std::string& registration_file,
                                     const RegistrationTrackOptions& options) {
  RegistrationTrack out;
  if (odometry.empty()) return out;

  // Step -> index into odometry (steps strictly increase, io::read_odometry_csv).
  std::unordered_map<long long, std::size_t> index;
  for (std::size_t i = 0; i < odometry.size(); ++i) index.emplace(odometry[i].step, i);

  // The usable rows as measured (from -> to as odometry indices, the whole rigid motion or its
  // planar projection (§2.5) when options.spatial is off, their covariance): the pose graph's
  // edges, and the chain's links below.
  std::vector<PoseGraphEdge, Eigen::aligned_allocator<PoseGraphEdge>> measured;
  bool all_covariances = true;
  std::map<std::pair<std::size_t, std::size_t>, int> seen;  // pair -> line of its first row
  for (const io::RegistrationRow& r : registrations) {
    const auto from = index.find(r.from), to = index.find(r.to);
    if (from == index.end() || to == index.end()) {
      const long long bad = from == index.end() ? r.from : r.to;
      throw InputError("registration row " + std::to_string(r.from) + " -> " + std::to_string(r.to) +
                           ": step " + std::to_string(bad) + " is not an odometry step",
                       registration_file, r.line);
    }
    const bool forward = from->second < to->second;
    const std::pair<std::size_t, std::size_t> key =
        forward ? std::make_pair(from->second, to->second) : std::make_pair(to->second, from->second);
    const auto [it, fresh] = seen.emplace(key, r.line);
    if (!fresh) {
      throw InputError("registration row " + std::to_string(r.from) + " -> " + std::to_string(r.to) +
                           ": the step pair is already measured on line " + std::to_string(it->second),
                       registration_file, r.line);
    }
    if (!r.converged || r.degenerate) continue;
    const Eigen::Isometry3d d =
        options.spatial ? r.T_from_to() : pose_from_planar(planar_from_pose(r.T_from_to()));
    PoseGraphEdge e;
    e.from = from->second;
    e.to = to->second;
    e.T = d;
    if (r.covariance) e.covariance = *r.covariance;
    all_covariances = all_covariances && r.covariance.has_value();
    measured.push_back(e);
  }

  // T_world_rover at step index i; the world frame is the first step's pose.
  out.trajectory.push_back(odometry.front().time_s, Eigen::Isometry3d::Identity());
  // Bridges index j -> j + 1 along the wheel-odometry arc (§3.2), in the rover's own plane.
  auto bridge = [&](std::size_t j, const Eigen::Isometry3d& from) {
    const PlanarState s = propagate_arc(
        PlanarState{}, odometry[j + 1].left_rad - odometry[j].left_rad,
        odometry[j + 1].right_rad - odometry[j].right_rad, geometry, options.max_substep_rad);
    ++out.bridged;
    out.bridged_steps.push_back(odometry[j + 1].step);
    return Eigen::Isometry3d(from * pose_from_planar(to_pose2(s)));
  };

  // Step k's pose from the usable row (j, k), j < k, whose earlier step is the fewest links (rows
  // or bridges) from the first (ties: the earliest j, the longest baseline), so that rows from
  // one keyframe all hang from it. No row ends at k: bridged from k - 1.
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> poses(
      odometry.size());
  std::vector<std::size_t> hops(odometry.size(), 0);
  // Per later step k: (earlier step j, T_j_k) of each usable row joining them, j ascending.
  using Link = std::pair<std::size_t, Eigen::Isometry3d>;
  std::vector<std::vector<Link, Eigen::aligned_allocator<Link>>> ending(odometry.size());
  for (const PoseGraphEdge& e : measured) {
    if (e.from < e.to)
      ending[e.to].emplace_back(e.from, e.T);
    else
      ending[e.from].emplace_back(e.to, e.T.inverse());
  }
  for (auto& rows : ending)
    std::stable_sort(rows.begin(), rows.end(),
                     [](const Link& a, const Link& b) { return a.first < b.first; });
  poses[0] = Eigen::Isometry3d::Identity();
  std::size_t used = 0;
  for (std::size_t k = 1; k < odometry.size(); ++k) {
    const Link* best = nullptr;
    for (const auto& e : ending[k])
      if (best == nullptr || hops[e.first] < hops[best->first]) best = &e;
    if (best == nullptr) {
      poses[k] = bridge(k - 1, poses[k - 1]);
      hops[k] = hops[k - 1] + 1;
    } else {
      poses[k] = poses[best->first] * best->second;  // T_world_k = T_world_j * T_j_k
      hops[k] = hops[best->first] + 1;
      ++out.registered;
      ++used;
    }
    out.trajectory.push_back(odometry[k].time_s, poses[k]);
  }
  out.unused_rows = measured.size() - used;
  if (out.unused_rows == 0) return out;

  // Rows the chain left unused (several rows end at one step: register --pairs-back 2): every
  // row enters a pose graph started from the chain, weighted by its covariance (all rows alike
  // when some row has none), the bridged intervals held at their odometry arcs.
  std::vector<PoseGraphEdge, Eigen::aligned_allocator<PoseGraphEdge>> edges = measured;
  if (!all_covariances)
    for (PoseGraphEdge& e : edges) e.covariance = Matrix6d::Identity() * 1e-6;  // 1 mm, 1 mrad
  for (std::size_t k = 1; k < odometry.size(); ++k) {
    if (!ending[k].empty()) continue;
    PoseGraphEdge e;  // the bridge k - 1 -> k, rigid beside any row
    e.from = k - 1;
    e.to = k;
    e.T = poses[k - 1].inverse() * poses[k];
    e.covariance = Matrix6d::Identity() * 1e-12;
    edges.push_back(e);
  }
  const PoseGraphResult graph = optimise_pose_graph(poses, edges);
  for (std::size_t k = 0; k < odometry.size(); ++k) out.trajectory.poses[k] = graph.poses[k];
  out.graph_rows = measured.size();
  out.unused_rows = 0;
  return out;
}

}  // namespace roverkit::fusion
