#include "roverkit/fusion/registration_track.hpp"

#include <map>
#include <unordered_map>
#include <utility>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"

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

  // Usable rows by (earlier index, later index), as T_earlier_later: the whole rigid motion, or
  // its planar projection (§2.5) when options.spatial is off.
  std::map<std::pair<std::size_t, std::size_t>, Eigen::Isometry3d> usable;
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
    usable.emplace(key, forward ? d : d.inverse());
  }

  // T_world_rover at step index i; the world frame is the first step's pose.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  out.trajectory.push_back(odometry.front().time_s, pose);
  // Bridges index j -> j + 1 along the wheel-odometry arc (§3.2), in the rover's own plane.
  auto bridge = [&](std::size_t j, const Eigen::Isometry3d& from) {
    const PlanarState s = propagate_arc(
        PlanarState{}, odometry[j + 1].left_rad - odometry[j].left_rad,
        odometry[j + 1].right_rad - odometry[j].right_rad, geometry, options.max_substep_rad);
    ++out.bridged;
    out.bridged_steps.push_back(odometry[j + 1].step);
    return Eigen::Isometry3d(from * pose_from_planar(to_pose2(s)));
  };

  std::size_t used = 0;
  std::size_t i = 0;
  while (i + 1 < odometry.size()) {
    const auto next = usable.lower_bound({i, i + 1});
    if (next == usable.end() || next->first.first != i) {
      pose = bridge(i, pose);
      ++i;
      out.trajectory.push_back(odometry[i].time_s, pose);
      continue;
    }
    // The nearest later step k that a row from i reaches; the steps between by odometry.
    const std::size_t k = next->first.second;
    Eigen::Isometry3d between = pose;
    for (std::size_t j = i; j + 1 < k; ++j) {
      between = bridge(j, between);
      out.trajectory.push_back(odometry[j + 1].time_s, between);
    }
    pose = pose * next->second;  // T_world_k = T_world_i * T_i_k (level pieces stay level)
    ++out.registered;
    ++used;
    i = k;
    out.trajectory.push_back(odometry[i].time_s, pose);
  }
  out.unused_rows = usable.size() - used;
  return out;
}

}  // namespace roverkit::fusion
