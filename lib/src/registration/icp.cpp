// The paper's hybrid ICP/IPM loop (methods.md 2.1).
#include "roverkit/registration/icp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/registration/dual_quaternion.hpp"
#include "roverkit/registration/surface_fans.hpp"

namespace roverkit::registration {
namespace {

constexpr std::size_t kMinPoints = 100;

// Finite points of a range map, in doubles.
Eigen::Matrix3Xd finite_points(const RangeMap& map) {
  Eigen::Matrix3Xd out(3, map.points.cols());
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < map.points.cols(); ++i) {
    if (!map.points.col(i).allFinite()) continue;
    out.col(n++) = map.points.col(i).cast<double>();
  }
  out.conservativeResize(3, n);
  return out;
}

}  // namespace

void RegistrationOptions::check() const {
  if (mode != "paper") throw InputError("mode must be \"paper\" (got \"" + mode + "\")");
  if (!(gate_m > 0.0) || !std::isfinite(gate_m)) throw InputError("gate_m must be > 0 and finite");
  if (!(max_iterations >= 1)) throw InputError("max_iterations must be >= 1");
  if (!(stop_rotation_deg >= 0.0)) throw InputError("stop_rotation_deg must be >= 0");
  if (!(stop_translation_m >= 0.0)) throw InputError("stop_translation_m must be >= 0");
}

RegistrationResult register_paper(const RangeMap& fixed, const RangeMap& moving,
                                  const Eigen::Isometry3d& T_init,
                                  const RegistrationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.check();
  if (!T_init.matrix().allFinite()) throw InputError("register: non-finite initial transform");

  // 1. Finite points, doubles, about the fixed centroid.
  Eigen::Matrix3Xd fixed_pts = finite_points(fixed);
  const Eigen::Matrix3Xd moving_pts = finite_points(moving);
  if (static_cast<std::size_t>(fixed_pts.cols()) < kMinPoints)
    throw InputError("register: fewer than 100 finite points in the fixed map");
  if (static_cast<std::size_t>(moving_pts.cols()) < kMinPoints)
    throw InputError("register: fewer than 100 finite points in the moving map");
  const Eigen::Vector3d centroid = fixed_pts.rowwise().mean();
  fixed_pts.colwise() -= centroid;
  const double r_rms = std::sqrt(fixed_pts.colwise().squaredNorm().mean());

  // 2. The fixed surface, once.
  const SurfaceFans fans(fixed_pts);
  const double spacing = fans.median_spacing_m();
  const double eps_rot_rad = deg_to_rad(options.stop_rotation_deg);

  // T_c = Tr(-centroid) * T: moving frame -> centred fixed frame.
  Eigen::Translation3d to_centred(-centroid);
  Eigen::Isometry3d T_c = to_centred * T_init;

  RegistrationResult result;
  const Eigen::Index nm = moving_pts.cols();
  Eigen::Matrix3Xd x(3, nm), y(3, nm);
  for (int it = 0; it < options.max_iterations; ++it) {
    // 3. Pairs: each transformed moving point with its closest point on the fans, gated.
    Eigen::Index np = 0;
    for (Eigen::Index i = 0; i < nm; ++i) {
      const Eigen::Vector3d p1 = T_c * moving_pts.col(i);
      const SurfaceMatch c = fans.closest(p1);
      if (!(c.distance_m < options.gate_m)) continue;
      x.col(np) = p1;
      y.col(np) = c.point;
      ++np;
    }
    result.inliers = static_cast<std::size_t>(np);
    if (np < 3) break;  // converged stays false

    // 4. Walker's step on the pairs; accumulate.
    const RigidSolution step = walker_dual_quaternion(x.leftCols(np), y.leftCols(np));
    if (!step.ok) break;
    T_c = step.T * T_c;
    result.iterations = it + 1;
    result.rmse_m = std::sqrt(std::max(0.0, step.residual) / static_cast<double>(np));

    // 5. The stop rule on the increment.
    const double dtheta = rotation_angle(step.T.linear());
    const double dt = step.T.translation().norm();
    const bool small = options.relative_stop
                           ? (dt < 0.01 * spacing && dtheta * r_rms < 0.01 * spacing)
                           : (dtheta < eps_rot_rad && dt < options.stop_translation_m);
    if (small) {
      result.converged = true;
      break;
    }
  }
  result.T_fixed_moving = Eigen::Translation3d(centroid) * T_c;
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace roverkit::registration
