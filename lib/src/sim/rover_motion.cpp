#include "roverkit/sim/rover_motion.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "roverkit/core/pose.hpp"

namespace roverkit::sim {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

/// sin(x)/x, with its series near 0 (methods.md §3.2).
double sinc(double x) { return std::abs(x) < 1e-6 ? 1.0 - x * x / 6.0 : std::sin(x) / x; }

std::int64_t quantise(double theta_rad, int counts_per_rev) {
  return static_cast<std::int64_t>(std::floor(theta_rad * counts_per_rev / kTwoPi));
}

}  // namespace

WheelCommand drive_command(double distance_m, const RoverConfig& config) {
  const double theta_rad = distance_m / config.wheel_radius;
  return {theta_rad, theta_rad};
}

WheelCommand turn_command(double angle_rad, const RoverConfig& config) {
  const double theta_rad =
      angle_rad * (config.effective_track_factor * config.track_width / 2.0) / config.wheel_radius;
  return {-theta_rad, theta_rad};
}

RoverMotion::RoverMotion(RoverConfig config, const GroundModel& ground, std::uint64_t seed,
                         const PlanarPose& start)
    : config_(std::move(config)),
      params_(config_.sim ? *config_.sim : SimRoverParams{}),
      ground_(ground),
      rng_(seed + params_.seed_offset),
      pose_(start) {
  config_.check();
  pose_.phi_rad = wrap_to_pi(pose_.phi_rad);
  last_track_factor_ = config_.true_track_factor();
  follow_ground();
}

void RoverMotion::apply(const WheelCommand& cmd) {
  // One dig-in draw per command, always (the noise stream does not depend on the command).
  std::normal_distribution<double> unit(0.0, 1.0);
  const double e = std::clamp(unit(rng_), -3.0, 3.0) * params_.dig_in_std;

  const double r_true_m = config_.true_wheel_radius();
  const double biggest_rad = std::max(std::abs(cmd.left_rad), std::abs(cmd.right_rad));
  const int n = std::max(1, static_cast<int>(std::ceil(biggest_rad / params_.substep_wheel_rad)));
  const double d_left_rad = cmd.left_rad / n;
  const double d_right_rad = cmd.right_rad / n;
  for (int i = 0; i < n; ++i) {
    const double soil = std::clamp(ground_.soil_slip(pose_.x_m, pose_.y_m), 0.0, 1.0);
    last_slip_ = params_.firm_slip + params_.soil_slip_gain * soil;
    last_track_factor_ = config_.true_track_factor() + params_.track_factor_soil_gain * soil;
    const double track_eff_m = last_track_factor_ * config_.track_width;

    const double d_alpha_rad = (d_left_rad + d_right_rad) / 2.0;
    const double d_diff_rad = d_right_rad - d_left_rad;
    // Along track: slip shortens it, the slope foreshortens its horizontal projection.
    const double ds_m = r_true_m * d_alpha_rad * (1.0 - last_slip_) * std::cos(pitch_rad_);
    const double dphi_rad = r_true_m * d_diff_rad / track_eff_m * (1.0 + e);
    const double c_m = ds_m * sinc(dphi_rad / 2.0);
    pose_.x_m += c_m * std::cos(pose_.phi_rad + dphi_rad / 2.0);
    pose_.y_m += c_m * std::sin(pose_.phi_rad + dphi_rad / 2.0);
    pose_.phi_rad = wrap_to_pi(pose_.phi_rad + dphi_rad);
    follow_ground();
  }
  // The wheels turned by exactly the command (one sum, so encoders see it without round-off).
  wheel_rad_.left_rad += cmd.left_rad;
  wheel_rad_.right_rad += cmd.right_rad;
}

void RoverMotion::follow_ground() {
  // Wheel contacts in the body's horizontal frame (yaw only): x fore/aft, y left/right.
  std::vector<Eigen::Vector2d> contacts_m;
  const double half_wb_m = config_.wheelbase / 2.0;
  const double half_track_m = config_.track_width / 2.0;
  const std::vector<double> xs_m = config_.wheels == 6
                                       ? std::vector<double>{half_wb_m, 0.0, -half_wb_m}
                                       : std::vector<double>{half_wb_m, -half_wb_m};
  for (double x : xs_m) {
    contacts_m.emplace_back(x, half_track_m);
    contacts_m.emplace_back(x, -half_track_m);
  }
  const double c = std::cos(pose_.phi_rad);
  const double s = std::sin(pose_.phi_rad);
  const auto k = static_cast<Eigen::Index>(contacts_m.size());
  Eigen::MatrixXd A(k, 3);
  Eigen::VectorXd h_m(k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const Eigen::Vector2d& p = contacts_m[static_cast<std::size_t>(i)];
    h_m(i) = ground_.height(pose_.x_m + c * p.x() - s * p.y(), pose_.y_m + s * p.x() + c * p.y());
    A.row(i) << 1.0, p.x(), p.y();
  }
  // Least-squares plane z = a + b·x + c·y through the contact heights.
  const Eigen::Vector3d abc = A.colPivHouseholderQr().solve(h_m);
  // Lift it until no wheel is below the ground: the most protruding contact touches.
  const double lift_m = std::max(0.0, (h_m - A * abc).maxCoeff());
  z_m_ = abc(0) + lift_m;
  // Body z along the plane normal (-b, -c, 1): pitch = -atan(b) (nose down positive),
  // roll = asin(c/|n|) (left side up positive).
  pitch_rad_ = -std::atan(abc(1));
  roll_rad_ = std::asin(abc(2) / std::sqrt(1.0 + abc(1) * abc(1) + abc(2) * abc(2)));
}

Eigen::Isometry3d RoverMotion::T_map_rover() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(pose_.phi_rad, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_rad_, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_rad_, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose_.x_m, pose_.y_m, z_m_);
  return T;
}

EncoderCounts RoverMotion::encoder_counts() const {
  const int cpr = params_.encoder_counts_per_rev;
  return {quantise(wheel_rad_.left_rad, cpr), quantise(wheel_rad_.right_rad, cpr)};
}

WheelRad RoverMotion::encoder_rad() const {
  const EncoderCounts n = encoder_counts();
  const double rad_per_count = kTwoPi / params_.encoder_counts_per_rev;
  return {static_cast<double>(n.left) * rad_per_count,
          static_cast<double>(n.right) * rad_per_count};
}

}  // namespace roverkit::sim
