#include "roverkit/devices/sim_session.hpp"

#include <cmath>

namespace roverkit::devices {
namespace {
sim::PlanarPose planar(const sim::StartPose& s) {
  return sim::PlanarPose{s.x_m, s.y_m, s.yaw_deg * 3.14159265358979323846 / 180.0};
}
}  // namespace

SimSession::SimSession(const sim::RoverConfig& rover, const sim::World& world,
                       camera::StereoRig rig, const sim::StartPose& start, std::uint64_t seed)
    : world_(world),
      seed_(seed),
      motion_(rover, world.terrain(), seed, planar(start)),
      renderer_(world, std::move(rig), rover.sim ? rover.sim->cameras : sim::RenderOptions{}) {
  const sim::PlanarPose p = planar(start);
  T_map_world_ = Eigen::Isometry3d::Identity();
  T_map_world_.linear() = Eigen::AngleAxisd(p.phi_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_map_world_.translation() = Eigen::Vector3d(p.x_m, p.y_m, motion_.z_m());
}

Eigen::Isometry3d SimSession::T_world_rover() const {
  return T_map_world_.inverse() * motion_.T_map_rover();
}

}  // namespace roverkit::devices
