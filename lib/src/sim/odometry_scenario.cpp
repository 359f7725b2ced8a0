#include "roverkit/sim/odometry_scenario.hpp"

#include <cmath>
#include <random>
#include <string>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/sim/seeded_random.hpp"

// Determinism as in terrain.cpp: std::mt19937_64 (its sequence is fixed by the standard) turned
// into numbers by our own uniform01() and Box-Muller, never std::*_distribution.

namespace roverkit::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;


class Random {
 public:
  explicit Random(std::uint64_t seed) : rng_(splitmix64(seed)) {}
  double uniform01() { return sim::uniform01(rng_); }
  double uniform(double lo, double hi) { return sim::uniform(rng_, lo, hi); }
  double normal() { return standard_normal(rng_); }

 private:
  std::mt19937_64 rng_;
};

}  // namespace

void OdometryScenarioOptions::check() const {
  auto positive = [](double v, const char* key) {
    if (!(v > 0.0 && std::isfinite(v))) throw InputError(std::string(key) + " must be finite and > 0");
  };
  auto non_negative = [](double v, const char* key) {
    if (!(v >= 0.0 && std::isfinite(v))) throw InputError(std::string(key) + " must be finite and >= 0");
  };
  positive(distance_m, "distance_m");
  positive(wheel_radius_m, "wheel_radius_m");
  positive(track_width_m, "track_width_m");
  positive(true_track_factor, "true_track_factor");
  positive(encoder_step_rad, "encoder_step_rad");
  positive(turn_step_rad, "turn_step_rad");
  non_negative(slip_min, "slip_min");
  if (!(slip_max >= slip_min && slip_max < 1.0)) throw InputError("slip_max must be in [slip_min, 1)");
  positive(slip_segment_m, "slip_segment_m");
  non_negative(wheel_noise, "wheel_noise");
  positive(registration_every_m, "registration_every_m");
  non_negative(registration_sigma_xy_m, "registration_sigma_xy_m");
  non_negative(registration_sigma_yaw_rad, "registration_sigma_yaw_rad");
}

OdometryScenario make_odometry_scenario(const OdometryScenarioOptions& o) {
  o.check();
  Random rnd(o.seed);
  const fusion::WheelGeometry truth_geometry{o.wheel_radius_m, o.track_width_m, o.true_track_factor};
  const double b_eff = truth_geometry.effective_track_m();  // the commands use the nominal (= true) chi

  OdometryScenario out;
  fusion::PlanarState truth;
  double left = 0.0, right = 0.0;
  long long step = 0;
  out.odometry.push_back(io::OdometryRow{0, 0.0, 0.0, 0.0});
  out.truth.push_back(truth);

  double slip = rnd.uniform(o.slip_min, o.slip_max);
  double since_slip_m = 0.0, since_image_m = 0.0;
  long long image_step = 0;
  fusion::PlanarState image_truth = truth;

  // An image at the current step: a registration row from the previous image, the true planar
  // motion plus noise (methods.md §2.5: dX, dY in the previous image's frame, dphi).
  auto image = [&]() {
    const Pose2 d = compose(inverse(Pose2{image_truth.x_m, image_truth.y_m, image_truth.phi_rad}),
                            Pose2{truth.x_m, truth.y_m, truth.phi_rad});
    io::RegistrationRow r;
    r.from = image_step;
    r.to = step;
    r.delta << d.x + o.registration_sigma_xy_m * rnd.normal(),
        d.y + o.registration_sigma_xy_m * rnd.normal(), 0.0, 0.0, 0.0,
        wrap_to_pi(d.phi + o.registration_sigma_yaw_rad * rnd.normal());
    r.rmse_m = o.registration_sigma_xy_m;
    r.inliers = 1000;
    r.iterations = 10;
    r.converged = true;
    Vector6d var;
    const double sx = o.registration_sigma_xy_m, sa = o.registration_sigma_yaw_rad;
    var << sx * sx, sx * sx, sx * sx, sa * sa, sa * sa, sa * sa;
    r.covariance = Matrix6d(var.asDiagonal());
    out.registrations.push_back(r);
    image_step = step;
    image_truth = truth;
    since_image_m = 0.0;
  };

  // One odometry row: commanded wheel increments dl, dr [rad].
  auto row = [&](double dl, double dr) {
    left += dl;
    right += dr;
    const double gl = (1.0 - slip) * (dl + o.wheel_noise * std::sqrt(std::abs(dl)) * rnd.normal());
    const double gr = (1.0 - slip) * (dr + o.wheel_noise * std::sqrt(std::abs(dr)) * rnd.normal());
    truth = fusion::propagate_arc(truth, gl, gr, truth_geometry);
    const double travel = o.wheel_radius_m * std::abs(0.5 * (gl + gr));
    out.distance_m += travel;
    ++step;
    out.odometry.push_back(io::OdometryRow{step, static_cast<double>(step), left, right});
    out.truth.push_back(truth);
    since_slip_m += travel;
    if (since_slip_m >= o.slip_segment_m) {
      slip = rnd.uniform(o.slip_min, o.slip_max);
      since_slip_m = 0.0;
    }
    since_image_m += o.wheel_radius_m * std::abs(0.5 * (dl + dr));
    if (since_image_m >= o.registration_every_m - 1e-9) image();
  };

  while (out.distance_m < o.distance_m) {
    double length_m = 0.0, curvature = 0.0;
    bool point_turn = false;
    if (o.path == ScenarioPath::kStraightish) {
      length_m = rnd.uniform(5.0, 10.0);
      curvature = rnd.uniform(-0.05, 0.05);
    } else {
      length_m = rnd.uniform(3.0, 8.0);
      const double kind = rnd.uniform01();
      const double sign = rnd.uniform01() < 0.5 ? -1.0 : 1.0;
      if (kind < 0.15) {
        point_turn = true;
        curvature = sign;  // +-90 deg
      } else if (kind < 0.55) {
        curvature = 0.0;
      } else {
        curvature = sign * rnd.uniform(0.2, 0.5);
      }
    }
    if (point_turn) {
      const double diff = curvature * (kPi / 2.0) * b_eff / o.wheel_radius_m;  // theta_R - theta_L
      const int n = static_cast<int>(std::ceil(0.5 * std::abs(diff) / o.turn_step_rad));
      for (int i = 0; i < n; ++i) row(-0.5 * diff / n, 0.5 * diff / n);
      continue;
    }
    const double alpha = length_m / o.wheel_radius_m;
    const int n = static_cast<int>(std::ceil(alpha / o.encoder_step_rad));
    const double a = alpha / n, dd = curvature * b_eff * a;  // kappa = R dd / (B_eff R a)
    for (int i = 0; i < n && out.distance_m < o.distance_m; ++i) row(a - 0.5 * dd, a + 0.5 * dd);
  }
  // The rover images at its last stop too (the paper's rover images at every stop); the draws
  // above are unchanged, so the run is the same with or without this last row.
  if (o.image_at_end && image_step != step) image();
  return out;
}

}  // namespace roverkit::sim
