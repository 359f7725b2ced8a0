#include "roverkit/devices/sim_arm_servos.hpp"

#include <algorithm>
#include <cmath>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::devices {

JointLimits read_joint_limits(const std::string& arm_yaml_path) {
  JointLimits limits;
  const YAML::Node root = io::load_yaml_file(arm_yaml_path);
  const std::string file = io::display_name(arm_yaml_path);
  if (!root.IsMap()) throw InputError("an arm file must be a YAML map", file, io::yaml_line(root));
  const YAML::Node list = root["joint_limits"];
  if (!list) return limits;
  if (!list.IsSequence() || list.size() != 3) {
    throw InputError("'joint_limits' must be three [min, max] pairs (rad)", file, io::yaml_line(list));
  }
  for (std::size_t j = 0; j < 3; ++j) {
    const YAML::Node pair = list[j];
    if (!pair.IsSequence() || pair.size() != 2) {
      throw InputError("'joint_limits' must be three [min, max] pairs (rad)", file, io::yaml_line(pair));
    }
    const double lo = io::yaml_to_double(pair[0], "'joint_limits'", file);
    const double hi = io::yaml_to_double(pair[1], "'joint_limits'", file);
    if (!(lo < hi)) throw InputError("'joint_limits': min must be below max", file, io::yaml_line(pair));
    limits.min_rad[static_cast<Eigen::Index>(j)] = lo;
    limits.max_rad[static_cast<Eigen::Index>(j)] = hi;
  }
  return limits;
}

SimArmServos::SimArmServos(Clock& clock, JointLimits limits, Eigen::Vector3d q_start)
    : clock_(clock), limits_(limits), q_from_(q_start), q_goal_(q_start) {}

DeviceHealth SimArmServos::health() {
  DeviceHealth h;
  h.ok = opened_;
  h.detail = opened_ ? "sim arm: ok" : "sim arm: not open";
  return h;
}

Eigen::Vector3d SimArmServos::read() {
  if (!moving_) return q_goal_;
  const double t = static_cast<double>(clock_.now_mono_ns() - start_ns_) * 1e-9;
  Eigen::Vector3d q = q_from_;
  for (int j = 0; j < 3; ++j) {
    const double d = q_goal_[j] - q_from_[j];
    const double step = std::min(std::abs(d), rate_ * t);
    q[j] += std::copysign(step, d);
  }
  return q;
}

void SimArmServos::start_move(const Eigen::Vector3d& q, double rate_rad_s) {
  if (!opened_) throw InternalError("sim arm: start_move before open()");
  if (!armed_) throw ComputationError("sim arm: motion refused, not armed");
  if (!(rate_rad_s > 0.0) || !q.allFinite()) throw InternalError("sim arm: bad move");
  for (int j = 0; j < 3; ++j) {
    if (q[j] < limits_.min_rad[j] || q[j] > limits_.max_rad[j]) {
      throw InputError("arm goal q" + std::to_string(j + 1) + " = " + std::to_string(q[j]) +
                       " rad is outside the joint limits");
    }
  }
  q_from_ = read();
  q_goal_ = q;
  rate_ = rate_rad_s;
  start_ns_ = clock_.now_mono_ns();
  moving_ = true;
  torque_ = true;
}

MoveState SimArmServos::poll() {
  if (!moving_) return MoveState::kDone;
  const double t = static_cast<double>(clock_.now_mono_ns() - start_ns_) * 1e-9;
  if (rate_ * t >= (q_goal_ - q_from_).cwiseAbs().maxCoeff()) {
    moving_ = false;
    return MoveState::kDone;
  }
  return MoveState::kRunning;
}

void SimArmServos::stop() noexcept {
  if (!moving_) return;
  q_goal_ = read();
  moving_ = false;
}

}  // namespace roverkit::devices
