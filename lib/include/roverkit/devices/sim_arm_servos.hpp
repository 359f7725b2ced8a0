#pragma once
/// @file The `sim` arm backend: three position-controlled joints that move towards their goals at
/// the commanded rate on the simulated clock, refusing goals outside the joint limits (as the
/// Dynamixel path refuses them before anything is sent). The cue's optics belong to HIPS.

#include <Eigen/Core>

#include "roverkit/devices/arm_servos.hpp"
#include "roverkit/devices/clock.hpp"

namespace roverkit::devices {

struct JointLimits {
  Eigen::Vector3d min_rad = Eigen::Vector3d::Constant(-3.14159265358979323846);
  Eigen::Vector3d max_rad = Eigen::Vector3d::Constant(3.14159265358979323846);
};

/// `joint_limits` of an arm YAML (design.md "arm": a list of three [min, max] pairs, rad); the
/// full kinematics are read by the HIPS module. No key: +-pi per joint.
JointLimits read_joint_limits(const std::string& arm_yaml_path);

class SimArmServos : public ArmServos {
 public:
  SimArmServos(Clock& clock, JointLimits limits, Eigen::Vector3d q_start = Eigen::Vector3d::Zero());

  void open() override { opened_ = true; }
  DeviceHealth health() override;
  void arm() override { armed_ = true; }
  void stop() noexcept override;  ///< holds the present position
  std::string backend() const override { return "sim"; }

  Eigen::Vector3d read() override;
  void start_move(const Eigen::Vector3d& q, double rate_rad_s) override;
  MoveState poll() override;
  void relax() override { torque_ = false; }

 private:
  Clock& clock_;
  JointLimits limits_;
  bool opened_ = false, armed_ = false, torque_ = true, moving_ = false;
  Eigen::Vector3d q_from_, q_goal_;
  double rate_ = 0.0;
  std::int64_t start_ns_ = 0;
};

}  // namespace roverkit::devices
