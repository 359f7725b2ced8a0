#pragma once
/// @file The registration-only track (the paper's Figure 4): the motions measured by
/// registering successive range maps (registration.csv), chained from the first odometry step
/// in step order. A step that registration did not measure (no row, not converged, or
/// degenerate) is bridged with the wheel-odometry arc between its encoder readings (§3.2).

#include <cstddef>
#include <string>
#include <vector>

#include "roverkit/core/trajectory.hpp"
#include "roverkit/fusion/wheel_odometry.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/registration_csv.hpp"

namespace roverkit::fusion {

struct RegistrationTrackOptions {
  double max_substep_rad = 0.5;  ///< bridging arcs: largest alpha sub-step (methods.md §3.2) [rad]
  /// Chain each row's whole rigid motion T_from_to (true), or only its planar part dX, dY, dphi
  /// (false: the paper's flat-world chain). On sloped ground the two differ: the planar headings
  /// summed over paper-35 seed 1's true motions come out 0.63 deg from the true final yaw, since
  /// yaw increments about tilted axes do not add up to the world yaw.
  bool spatial = true;
};

struct RegistrationTrack {
  Trajectory trajectory;            ///< T_world_rover at each odometry step, stamped with time_s
  std::size_t registered = 0;       ///< step intervals measured by a registration row
  std::size_t bridged = 0;          ///< step intervals bridged with wheel odometry
  std::vector<long long> bridged_steps;  ///< the `to` step of each bridged interval
  std::size_t unused_rows = 0;           ///< usable rows the chain did not take (none once graphed)
  /// Usable rows fused in the pose graph; 0 when each step had at most one (the plain chain).
  std::size_t graph_rows = 0;
};

/// Chains the rows' motions T_from_to (options.spatial; else the planar deltas of methods.md
/// §2.5: dX = t_x, dY = t_y, dphi = atan2(R_10, R_00)) from the first odometry row (world frame
/// = that pose). Step s_k's pose comes from a usable row (converged, not degenerate) that ends
/// at s_k from an earlier step s_j and s_j's pose; a row from s_k to s_j counts too, inverted.
/// Of several, the row whose s_j is the fewest links from the first step (ties: the earliest
/// s_j), so that the rows of a keyframe (register --keyframe-max-span) all hang from it. No
/// usable row ends at s_k: the interval from s_{k-1} is bridged, along the odometry's arc in the
/// rover's own plane. When the chain leaves usable rows unused (several rows end at one step,
/// e.g. `register --dataset --pairs-back 2`), every row enters a pose graph (fusion/pose_graph)
/// started from the chain and weighted by the rows' covariances, the bridges held rigid. Planar
/// output (z, roll, pitch 0, like dead_reckoning) when options.spatial is off.
///
/// Throws InputError naming `registration_file` and the row's line when a row's from or to is
/// not an odometry step, or when two rows measure the same step pair.
RegistrationTrack registration_track(const std::vector<io::OdometryRow>& odometry,
                                     const std::vector<io::RegistrationRow>& registrations,
                                     const WheelGeometry& geometry,
                                     const std::string& registration_file,
                                     const RegistrationTrackOptions& options = {});

}  // namespace roverkit::fusion
