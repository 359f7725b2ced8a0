#include "roverkit/fusion/ekf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <utility>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"

namespace roverkit::fusion {
namespace {

using Vector5d = Eigen::Matrix<double, 5, 1>;
using Matrix5d = Eigen::Matrix<double, 5, 5>;

double sinc(double x) { return std::abs(x) < 1e-6 ? 1.0 - x * x / 6.0 : std::sin(x) / x; }
/// d sinc / dx.
double dsinc(double x) {
  return std::abs(x) < 1e-4 ? -x / 3.0 : (x * std::cos(x) - std::sin(x)) / (x * x);
}

/// Sub-steps of one increment, as propagate_arc takes them (methods.md §3.2).
int substep_count(double dl, double dr, double max_substep_rad) {
  const double extent = std::max(std::abs(0.5 * (dl + dr)), 0.5 * std::abs(dr - dl));
  return std::max(1, static_cast<int>(std::ceil(extent / max_substep_rad)));
}

/// One sub-step of the augmented model: new state, Jacobian (5x5) and the heading at mid-arc.
/// The effective geometry of (k_s, k_b) is R' = k_s R, B_eff' = k_s B_geom / k_b, so that
/// propagate_arc gives Delta s = k_s R Delta alpha and Delta phi = k_b R Delta theta_d / B_geom.
Vector5d augmented_substep(const Vector5d& x, double dl, double dr, const WheelGeometry& g,
                           double max_substep_rad, Matrix5d* F, double* mid_heading) {
  const double k_s = x(3), k_b = x(4);
  const WheelGeometry gk{k_s * g.wheel_radius_m, g.track_width_m, k_s / k_b};
  Eigen::Matrix3d F3;
  const PlanarState s =
      propagate_arc(PlanarState{x(0), x(1), x(2)}, dl, dr, gk, max_substep_rad, &F3);
  const double a = 0.5 * (dl + dr), dd = dr - dl;
  const double gturn = g.wheel_radius_m * dd / g.track_width_m;  // Delta phi = k_b gturn
  const double half = 0.5 * k_b * gturn;
  const double th = x(2) + half;
  const double chord = k_s * g.wheel_radius_m * a * sinc(half);
  const double dc_dks = g.wheel_radius_m * a * sinc(half);
  const double dc_dkb = k_s * g.wheel_radius_m * a * dsinc(half) * 0.5 * gturn;
  const double c = std::cos(th), sn = std::sin(th);
  if (F) {
    F->setIdentity();
    F->topLeftCorner<3, 3>() = F3;
    (*F)(0, 3) = dc_dks * c;
    (*F)(1, 3) = dc_dks * sn;
    (*F)(0, 4) = dc_dkb * c - chord * sn * 0.5 * gturn;
    (*F)(1, 4) = dc_dkb * sn + chord * c * 0.5 * gturn;
    (*F)(2, 4) = gturn;
  }
  if (mid_heading) *mid_heading = th;
  Vector5d out = x;
  out(0) = s.x_m;
  out(1) = s.y_m;
  out(2) = s.phi_rad;
  return out;
}

/// The filter: core state (3 or 5) followed by 3-vectors of clones [X, Y, phi].
class Filter {
 public:
  Filter(const WheelGeometry& g, const EkfOptions& o)
      : g_(g), o_(o), n_(o.estimate_slip_track ? 5 : 3) {
    x_ = Eigen::VectorXd::Zero(n_);
    P_ = Eigen::MatrixXd::Identity(n_, n_) * o.initial_variance;
    if (n_ == 5) {
      x_(3) = 1.0;
      x_(4) = 1.0 / g.track_factor;
      P_(3, 3) = o.sigma_slip0 * o.sigma_slip0;
      const double sb = o.sigma_track0 / g.track_factor;
      P_(4, 4) = sb * sb;
    }
    reset_checkpoint();
  }

  Eigen::Vector3d pose() const { return x_.head<3>(); }
  /// Includes the unestimated slip's share (slip_bias_sigma) since the last update.
  Eigen::Matrix3d pose_covariance() const {
    Eigen::Matrix3d P = P_.topLeftCorner<3, 3>();
    if (slip_bias_on()) P += o_.slip_bias_sigma * o_.slip_bias_sigma * bias_ * bias_.transpose();
    return P;
  }
  Eigen::Vector2d slip_track() const {
    return n_ == 5 ? Eigen::Vector2d(x_(3), x_(4)) : Eigen::Vector2d(1.0, 1.0 / g_.track_factor);
  }
  Eigen::Matrix2d slip_track_covariance() const {
    return n_ == 5 ? Eigen::Matrix2d(P_.block<2, 2>(3, 3)) : Eigen::Matrix2d::Zero();
  }

  /// Propagates over wheel increments [rad] (methods.md §3.2-3.3, §3.5).
  void propagate(double dl_total, double dr_total) {
    const int m = substep_count(dl_total, dr_total, o_.max_substep_rad);
    const double dl = dl_total / m, dr = dr_total / m;
    const int dim = static_cast<int>(x_.size());
    for (int k = 0; k < m; ++k) {
      Eigen::MatrixXd Fc;
      double th = 0.0, radius = 0.0;
      const Eigen::Vector3d x_before = x_.head<3>();
      x_.head(n_) = core_substep(x_.head(n_), dl, dr, &Fc, &th, &radius);
      Eigen::MatrixXd F = Eigen::MatrixXd::Identity(dim, dim);
      F.topLeftCorner(n_, n_) = Fc;
      const Eigen::MatrixXd Q = process_noise(dl, dr, th, radius);
      P_ = F * P_ * F.transpose();
      P_.topLeftCorner(n_, n_) += Q;
      A_ = Fc * A_;
      Qacc_ = Fc * Qacc_ * Fc.transpose() + Q;
      if (slip_bias_on()) bias_ = Fc * bias_ + slip_sensitivity(x_before, dl, dr);
    }
    increments_.emplace_back(dl_total, dr_total);
  }

  /// d [X, Y, phi] / d slip of one sub-step from x, with the slip s scaling both wheels' ground
  /// rotation by (1 - s) (methods.md §3.7's slip): Delta s = (1 - s) R Delta alpha, Delta phi =
  /// (1 - s) R Delta theta_d / B_eff, at s = 0; the chord c = Delta s sinc(Delta phi / 2) at
  /// th = phi + Delta phi / 2 (§3.2).
  Eigen::Vector3d slip_sensitivity(const Eigen::Vector3d& x, double dl, double dr) const {
    const double a = 0.5 * (dl + dr), dd = dr - dl;
    const double turn = g_.wheel_radius_m * dd / g_.effective_track_m();  // nominal Delta phi
    const double half = 0.5 * turn, th = x(2) + half;
    const double chord = g_.wheel_radius_m * a * sinc(half);
    const double dchord = chord + g_.wheel_radius_m * a * dsinc(half) * half;  // d c / d(1 - s)
    const double c = std::cos(th), sn = std::sin(th);
    return -Eigen::Vector3d(dchord * c - chord * sn * half, dchord * sn + chord * c * half, turn);
  }

  /// One sub-step of the core state [X, Y, phi] or [X, Y, phi, k_s, k_b] (n_), with its
  /// Jacobian F (n_ x n_), the heading at mid-arc and the effective wheel radius k_s R [m].
  Eigen::VectorXd core_substep(const Eigen::VectorXd& core, double dl, double dr,
                               Eigen::MatrixXd* F, double* th, double* radius) const {
    if (n_ == 5) {
      Matrix5d F5;
      const Vector5d x5 = augmented_substep(core, dl, dr, g_, o_.max_substep_rad, &F5, th);
      *radius = core(3) * g_.wheel_radius_m;
      *F = F5;
      return x5;
    }
    Eigen::Matrix3d F3;
    const PlanarState s =
        propagate_arc(PlanarState{core(0), core(1), core(2)}, dl, dr, g_, o_.max_substep_rad, &F3);
    *th = core(2) + 0.5 * g_.wheel_radius_m * (dr - dl) / g_.effective_track_m();
    *radius = g_.wheel_radius_m;
    *F = F3;
    return Eigen::Vector3d(s.x_m, s.y_m, s.phi_rad);
  }

  /// The core state propagated from `core` over the increments since the checkpoint, in the
  /// sub-steps propagate() took, with both wheels' ground rotation scaled by (1 - slip) (slip 0
  /// without slip_bias_sigma), its Jacobian A = d result / d core (n_ x n_) and, with
  /// slip_bias_sigma, b = d result / d slip.
  Eigen::VectorXd repropagate(Eigen::VectorXd core, double slip, Eigen::MatrixXd* A,
                              Eigen::Vector3d* b) const {
    *A = Eigen::MatrixXd::Identity(n_, n_);
    b->setZero();
    const double k = 1.0 - slip;
    for (const auto& [dl_total, dr_total] : increments_) {
      const int m = substep_count(dl_total, dr_total, o_.max_substep_rad);
      const double dl = k * dl_total / m, dr = k * dr_total / m;
      for (int i = 0; i < m; ++i) {
        Eigen::MatrixXd Fc;
        double th = 0.0, radius = 0.0;
        const Eigen::Vector3d before = core.head<3>();
        core = core_substep(core, dl, dr, &Fc, &th, &radius);
        *A = Fc * *A;
        // d/ds of the sub-step at (1 - s)(dl, dr) is slip_sensitivity there over (1 - s).
        if (slip_bias_on())
          *b = Fc.topLeftCorner<3, 3>() * *b + slip_sensitivity(before, dl, dr) / k;
      }
    }
    return core;
  }

  /// Q1 of methods.md §3.3 for one sub-step (n_ x n_), always with |Delta alpha|, |Delta theta_d|.
  Eigen::MatrixXd process_noise(double dl, double dr, double th, double radius) const {
    const double a = 0.5 * (dl + dr), dd = dr - dl, aa = std::abs(a);
    const double c = std::cos(th), s = std::sin(th);
    Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n_, n_);
    Q(0, 0) = (o_.q_long * c * c + o_.q_lat * s * s) * aa;
    Q(1, 1) = (o_.q_long * s * s + o_.q_lat * c * c) * aa;
    Q(0, 1) = Q(1, 0) = (o_.q_long - o_.q_lat) * c * s * aa;
    Q(2, 2) = o_.q_phi * aa + o_.q_turn * std::abs(dd);
    // Exact discretisation of the heading noise over the sub-step (its lateral effect).
    const double lat = o_.q_phi * radius * radius * aa * aa * aa / 3.0;
    Q(0, 0) += lat * s * s;
    Q(1, 1) += lat * c * c;
    Q(0, 1) -= lat * s * c;
    Q(1, 0) -= lat * s * c;
    const double cross = o_.q_phi * radius * a * aa / 2.0;
    Q(0, 2) = Q(2, 0) = -s * cross;
    Q(1, 2) = Q(2, 1) = c * cross;
    if (n_ == 5) {
      const double e = 0.5 * (std::abs(dl) + std::abs(dr));
      Q(3, 3) = o_.q_slip * e;
      Q(4, 4) = o_.q_track * e;
    }
    return Q;
  }

  /// Appends a clone of the current [X, Y, phi] for `step` (P_aug = [[P, P], [P, P]]).
  void add_clone(long long step) {
    fold_slip_bias();
    const int d = static_cast<int>(x_.size());
    Eigen::VectorXd x(d + 3);
    x << x_, x_.head<3>();
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(d + 3, d + 3);
    P.topLeftCorner(d, d) = P_;
    P.block(d, 0, 3, d) = P_.topRows(3);
    P.block(0, d, d, 3) = P_.leftCols(3);
    P.block(d, d, 3, 3) = P_.topLeftCorner<3, 3>();
    x_ = std::move(x);
    P_ = std::move(P);
    clones_.emplace_back(step, d);
    reset_checkpoint();
  }

  /// Marginalises the clone of `step` out.
  void drop_clone(long long step) {
    const auto it = std::find_if(clones_.begin(), clones_.end(),
                                 [&](const auto& c) { return c.first == step; });
    ROVERKIT_ASSERT(it != clones_.end(), "dropping a clone that does not exist");
    const int off = it->second, d = static_cast<int>(x_.size());
    std::vector<int> keep;
    for (int i = 0; i < d; ++i)
      if (i < off || i >= off + 3) keep.push_back(i);
    // Marginalising deletes rows and columns; clones do not move in propagation, so the same
    // deletion applies to the checkpoint (same layout) and its increments stay valid.
    auto without = [&](Eigen::VectorXd& xv, Eigen::MatrixXd& Pm) {
      Eigen::VectorXd x(d - 3);
      Eigen::MatrixXd P(d - 3, d - 3);
      for (int i = 0; i < d - 3; ++i) {
        x(i) = xv(keep[i]);
        for (int j = 0; j < d - 3; ++j) P(i, j) = Pm(keep[i], keep[j]);
      }
      xv = std::move(x);
      Pm = std::move(P);
    };
    without(x_, P_);
    without(cp_x_, cp_P_);
    clones_.erase(it);
    for (auto& c : clones_)
      if (c.second > off) c.second -= 3;
  }

  Eigen::Vector3d clone_pose(long long step) const { return x_.segment<3>(clone_offset(step)); }

  /// Relative update against the clone of `step` (methods.md §3.4, M3). False when gated.
  bool update_clone(long long step, const Eigen::Vector3d& delta, const Eigen::Matrix3d& Rm,
                    const Eigen::MatrixXd* project, double* chi2) {
    if (o_.update_iterations > 1) return update_clone_iterated(step, delta, Rm, project, chi2);
    const int off = clone_offset(step);
    Eigen::Matrix3d Hx, Hc;
    const Eigen::Vector3d h = relative_pose(x_.head<3>(), x_.segment<3>(off), &Hx, &Hc);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, x_.size());
    H.leftCols<3>() = Hx;
    H.block(0, off, 3, 3) = Hc;
    Eigen::Vector3d r = delta - h;
    r(2) = wrap_to_pi(r(2));
    return update(H, r, Rm, project, chi2);
  }

  /// Absolute update of [X, Y, phi] with z (the naive and rpe modes). False when gated.
  bool update_absolute(const Eigen::Vector3d& z, const Eigen::Matrix3d& R,
                       const Eigen::MatrixXd* project, double* chi2) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, x_.size());
    H.leftCols<3>().setIdentity();
    Eigen::Vector3d r = z - x_.head<3>();
    r(2) = wrap_to_pi(r(2));
    return update(H, r, R, project, chi2);
  }

 private:
  /// The checkpoint is the state after the last update, clone or start; since then only
  /// propagation (the increments) happened, so the current state is a function of it and of the
  /// accumulated process noise: core = F(core_cp) + w, w ~ N(0, Qacc_), A_ = dF/dcore_cp.
  void reset_checkpoint() {
    cp_x_ = x_;
    cp_P_ = P_;
    increments_.clear();
    A_ = Eigen::MatrixXd::Identity(n_, n_);
    Qacc_ = Eigen::MatrixXd::Zero(n_, n_);
  }

  /// Iterated EKF update against the clone of `step` (Bell & Cathey 1993, Gauss-Newton on the
  /// MAP cost), relinearising the propagation since the checkpoint as well as h: the variables
  /// are y = [s, w], s the checkpoint state (core and clones), w the process noise accumulated
  /// since (added to the core), with prior [s_cp, 0], blockdiag(P_cp, Qacc). Each iteration
  /// re-propagates the core from s, linearises the measurement g(y) = h(x(y)) of methods.md §3.4
  /// there and takes y = y_prior + K (z - g(y_i) - G (y_prior - y_i)); the gate tests the final
  /// linearisation's innovation (the MAP cost; the EKF's chi^2 on the first iteration). The
  /// state goes back through x = x(y_i) + M (y - y_i), M = dx/dy, and P = M P_y+ M^T, so one
  /// iteration is the EKF. False when gated (nothing changes).
  bool update_clone_iterated(long long step, const Eigen::Vector3d& delta,
                             const Eigen::Matrix3d& Rm, const Eigen::MatrixXd* project,
                             double* chi2) {
    // With slip_bias_sigma the interval's slip is a variable of y too (the last entry, prior 0
    // and sigma^2), so its effect is relinearised with the rest.
    const int nb = slip_bias_on() ? 1 : 0;
    const int d = static_cast<int>(x_.size()), off = clone_offset(step), ny = d + n_ + nb;
    Eigen::VectorXd y_prior = Eigen::VectorXd::Zero(ny);
    y_prior.head(d) = cp_x_;
    Eigen::MatrixXd Py = Eigen::MatrixXd::Zero(ny, ny);
    Py.topLeftCorner(d, d) = cp_P_;
    Py.block(d, d, n_, n_) = Qacc_;
    if (nb) Py(ny - 1, ny - 1) = o_.slip_bias_sigma * o_.slip_bias_sigma;
    // The headings in y (core and clones) wrap in differences.
    std::vector<int> angles = {2};
    for (const auto& c : clones_) angles.push_back(c.second + 2);

    Eigen::VectorXd y = y_prior, y_next, x_lin;
    Eigen::MatrixXd M, G, K, R;
    Eigen::VectorXd r_lin;
    for (int it = 0; it < o_.update_iterations; ++it) {
      Eigen::MatrixXd A;
      Eigen::Vector3d b = bias_;
      if (it == 0) {  // the propagated state itself
        x_lin = x_;
        A = A_;
      } else {
        x_lin = y.head(d);
        x_lin.head(n_) = repropagate(y.head(n_), nb ? y(ny - 1) : 0.0, &A, &b) + y.segment(d, n_);
        x_lin(2) = wrap_to_pi(x_lin(2));
      }
      M = Eigen::MatrixXd::Zero(d, ny);
      M.topLeftCorner(n_, n_) = A;
      M.block(n_, n_, d - n_, d - n_).setIdentity();
      M.block(0, d, n_, n_).setIdentity();
      if (nb) M.block(0, ny - 1, 3, 1) = b;
      Eigen::Matrix3d Hx, Hc;
      const Eigen::Vector3d h = relative_pose(x_lin.head<3>(), x_lin.segment<3>(off), &Hx, &Hc);
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, d);
      H.leftCols<3>() = Hx;
      H.block(0, off, 3, 3) = Hc;
      Eigen::VectorXd dy = y_prior - y;
      for (int a : angles) dy(a) = wrap_to_pi(dy(a));
      G = H * M;
      Eigen::Vector3d r3 = delta - h;
      r3(2) = wrap_to_pi(r3(2));
      r3 -= G * dy;
      r3(2) = wrap_to_pi(r3(2));
      R = Rm;
      r_lin = r3;
      if (project) {
        G = *project * G;
        r_lin = *project * r3;
        R = *project * Rm * project->transpose();
      }
      const Eigen::MatrixXd PGt = Py * G.transpose();
      const Eigen::LLT<Eigen::MatrixXd> llt(G * PGt + R);
      if (llt.info() != Eigen::Success) {
        *chi2 = std::numeric_limits<double>::infinity();
        return false;
      }
      *chi2 = r_lin.dot(llt.solve(r_lin));
      K = llt.solve(PGt.transpose()).transpose();
      y_next = y_prior + K * r_lin;
      if (n_ == 5) {  // the re-propagation needs positive k_s, k_b (as update() keeps them)
        y_next(3) = std::clamp(y_next(3), 0.05, 20.0);
        y_next(4) = std::clamp(y_next(4), 0.05, 20.0);
      }
      if (nb) y_next(ny - 1) = std::min(y_next(ny - 1), 0.95);  // and a positive 1 - slip
      Eigen::VectorXd step_y = y_next - y;
      for (int a : angles) step_y(a) = wrap_to_pi(step_y(a));
      const bool done = step_y.cwiseAbs().maxCoeff() <= o_.iteration_tolerance;
      if (done || it + 1 == o_.update_iterations) {
        y_next = y + step_y;  // y_next - y_lin, angles unwrapped, for the mapping back
        break;
      }
      y = y_next;
    }
    if (!(*chi2 <= gate_for(project))) return false;
    x_ = x_lin + M * (y_next - y);
    const Eigen::MatrixXd IKG = Eigen::MatrixXd::Identity(ny, ny) - K * G;
    const Eigen::MatrixXd Py_post = IKG * Py * IKG.transpose() + K * R * K.transpose();
    P_ = M * Py_post * M.transpose();
    bias_.setZero();  // the interval's slip is marginalised into P; the next one starts anew
    finish_update();
    return true;
  }

  /// The unestimated slip (EkfOptions::slip_bias_sigma) is a constant over each interval between
  /// updates (a Schmidt consider parameter, Schmidt 1966): its sensitivity bias_ = dx/ds grows
  /// over the interval, so its variance grows as the interval squared, as a bias does, where
  /// white noise grows linearly. Before an update or a clone its share sigma^2 b b^T joins P (and
  /// the checkpoint's noise), and the next interval's slip starts anew.
  bool slip_bias_on() const { return n_ == 3 && o_.slip_bias_sigma > 0.0; }
  void fold_slip_bias() {
    if (!slip_bias_on()) return;
    const Eigen::Matrix3d B = o_.slip_bias_sigma * o_.slip_bias_sigma * bias_ * bias_.transpose();
    P_.topLeftCorner<3, 3>() += B;
    Qacc_ += B;
    bias_.setZero();
  }

  /// The gate for a full (3-dof) or projected (k-dof) row: gate_chi2 scaled by the ratio of the
  /// 99 % chi-square quantiles for k and 3 dof.
  double gate_for(const Eigen::MatrixXd* project) const {
    static constexpr double kChi2_99[4] = {0.0, 6.635, 9.210, 11.345};
    return project ? o_.gate_chi2 * kChi2_99[project->rows()] / kChi2_99[3] : o_.gate_chi2;
  }

  /// After an accepted update: P symmetrised, angles wrapped, k_s and k_b kept physical, and a
  /// new checkpoint.
  void finish_update() {
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    x_(2) = wrap_to_pi(x_(2));
    for (const auto& c : clones_) x_(c.second + 2) = wrap_to_pi(x_(c.second + 2));
    if (n_ == 5) {  // keep the geometry physical if an update overshoots (propagate_arc needs > 0)
      x_(3) = std::clamp(x_(3), 0.05, 20.0);
      x_(4) = std::clamp(x_(4), 0.05, 20.0);
    }
    reset_checkpoint();
  }

  int clone_offset(long long step) const {
    for (const auto& c : clones_)
      if (c.first == step) return c.second;
    ROVERKIT_ASSERT(false, "no clone for the step");
    return 0;
  }

  /// Gated EKF update, Joseph form, then symmetrised; angles wrapped. With `project` (k x 3),
  /// only the projected measurement project * r is used (a degenerate row's observable part),
  /// gated at gate_chi2 scaled by the ratio of the 99 % chi-square quantiles for k and 3 dof.
  bool update(const Eigen::MatrixXd& H3, const Eigen::Vector3d& r3, const Eigen::Matrix3d& R3,
              const Eigen::MatrixXd* project, double* chi2) {
    fold_slip_bias();
    Eigen::MatrixXd H = H3, R = R3;
    Eigen::VectorXd r = r3;
    const double gate = gate_for(project);
    if (project) {
      H = *project * H3;
      r = *project * r3;
      R = *project * R3 * project->transpose();
    }
    const Eigen::MatrixXd PHt = P_ * H.transpose();
    const Eigen::MatrixXd S = H * PHt + R;
    const Eigen::LLT<Eigen::MatrixXd> llt(S);
    const double d2 =
        llt.info() == Eigen::Success ? r.dot(llt.solve(r)) : std::numeric_limits<double>::infinity();
    *chi2 = d2;
    if (!(d2 <= gate)) return false;
    const Eigen::MatrixXd K = llt.solve(PHt.transpose()).transpose();  // P H^T S^-1
    x_ += K * r;
    const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(x_.size(), x_.size()) - K * H;
    P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
    finish_update();
    return true;
  }

  WheelGeometry g_;
  EkfOptions o_;
  int n_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  std::vector<std::pair<long long, int>> clones_;  ///< step, offset in x_
  // The checkpoint (see reset_checkpoint): state, covariance, the wheel increments [rad] since,
  // the core's Jacobian over them and the core's process noise accumulated over them.
  Eigen::VectorXd cp_x_;
  Eigen::MatrixXd cp_P_;
  std::vector<std::pair<double, double>> increments_;
  Eigen::MatrixXd A_, Qacc_;
  Eigen::Vector3d bias_ =
      Eigen::Vector3d::Zero();  ///< d [X, Y, phi] / d slip since the last update
};

bool finite(double v) { return std::isfinite(v); }

std::string row_name(const io::RegistrationRow& r) {
  return "registration row " + std::to_string(r.from) + " -> " + std::to_string(r.to);
}

/// Inverse of a planar delta and its Jacobian.
Eigen::Vector3d invert_delta(const Eigen::Vector3d& d, Eigen::Matrix3d* J) {
  const double c = std::cos(d(2)), s = std::sin(d(2));
  if (J) {
    *J << -c, -s, s * d(0) - c * d(1), s, -c, c * d(0) + s * d(1), 0.0, 0.0, -1.0;
  }
  return Eigen::Vector3d(-c * d(0) - s * d(1), s * d(0) - c * d(1), wrap_to_pi(-d(2)));
}

/// The directions of a degenerate row's planar measurement that registration still observes
/// (Zhang, Kaess, Singh 2016; methods.md §2.4): eigenvectors of D R_m D, D = diag(1/s_xy,
/// 1/s_xy, 1/s_yaw) with the options' observable sigmas, whose eigenvalue is below 1; returned as
/// the rows of a k x 3 projection (0 rows: nothing observable, or no covariance in the row).
Eigen::MatrixXd observable_directions(const io::RegistrationRow& row, const Eigen::Matrix3d& Rm,
                                      const EkfOptions& o) {
  if (!row.covariance || !o.use_degenerate_observable) return Eigen::MatrixXd(0, 3);
  const Eigen::Vector3d d(1.0 / o.observable_sigma_xy_m, 1.0 / o.observable_sigma_xy_m,
                          1.0 / o.observable_sigma_yaw_rad);
  const Eigen::Matrix3d N = d.asDiagonal() * Rm * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(N);
  std::vector<Eigen::RowVector3d> keep;
  for (int k = 0; k < 3; ++k) {
    if (es.eigenvalues()(k) < 1.0) keep.push_back(es.eigenvectors().col(k).transpose() * d.asDiagonal());
  }
  Eigen::MatrixXd P(static_cast<int>(keep.size()), 3);
  for (std::size_t k = 0; k < keep.size(); ++k) P.row(static_cast<int>(k)) = keep[k];
  return P;
}

}  // namespace

std::string to_string(MeasurementMode mode) {
  switch (mode) {
    case MeasurementMode::kNaive: return "naive";
    case MeasurementMode::kRpe: return "rpe";
    case MeasurementMode::kClone: return "clone";
  }
  return "clone";
}

MeasurementMode parse_measurement_mode(const std::string& name) {
  if (name == "naive") return MeasurementMode::kNaive;
  if (name == "rpe") return MeasurementMode::kRpe;
  if (name == "clone") return MeasurementMode::kClone;
  throw InputError("meas_mode must be naive, rpe or clone, not '" + name + "'");
}

void EkfOptions::check() const {
  // Noise and tolerances past 1e6 (in their units: m, rad, per rad of wheel turn) mean nothing
  // and overflow the covariance once squared and propagated (a 1e300 sigma).
  constexpr double kMax = 1e6;
  auto at_most = [](double v, const char* key) {
    if (v > kMax) throw InputError(std::string(key) + " must be at most 1e6");
  };
  auto non_negative = [&](double v, const char* key) {
    if (!(v >= 0.0 && std::isfinite(v)))
      throw InputError(std::string(key) + " must be finite and >= 0");
    at_most(v, key);
  };
  auto positive = [&](double v, const char* key) {
    if (!(v > 0.0 && std::isfinite(v)))
      throw InputError(std::string(key) + " must be finite and > 0");
    at_most(v, key);
  };
  non_negative(q_long, "q_long");
  non_negative(q_lat, "q_lat");
  non_negative(q_phi, "q_phi");
  non_negative(q_turn, "q_turn");
  non_negative(initial_variance, "initial_variance");
  positive(max_substep_rad, "max_substep_rad");
  positive(registration_sigma_xy_m, "registration_sigma_xy_m");
  positive(registration_sigma_yaw_rad, "registration_sigma_yaw_rad");
  // A gate this wide (1e9, say) turns the gate off: no cap.
  if (!(gate_chi2 > 0.0 && std::isfinite(gate_chi2)))
    throw InputError("gate_chi2 must be finite and > 0");
  if (update_iterations < 1) throw InputError("update_iterations must be >= 1");
  non_negative(iteration_tolerance, "iteration_tolerance");
  non_negative(slip_bias_sigma, "slip_bias_sigma");
  non_negative(q_slip, "q_slip");
  non_negative(q_track, "q_track");
  non_negative(sigma_slip0, "sigma_slip0");
  non_negative(sigma_track0, "sigma_track0");
  positive(observable_sigma_xy_m, "observable_sigma_xy_m");
  positive(observable_sigma_yaw_rad, "observable_sigma_yaw_rad");
}

Eigen::Vector3d planar_delta(const io::RegistrationRow& row) {
  const Pose2 p = planar_from_pose(row.T_from_to());
  return Eigen::Vector3d(p.x, p.y, p.phi);
}

Eigen::Matrix3d planar_delta_covariance(const io::RegistrationRow& row, const EkfOptions& o) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  if (row.covariance) {
    const int idx[3] = {0, 1, 5};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R(i, j) = (*row.covariance)(idx[i], idx[j]);
  } else {
    R.diagonal() << o.registration_sigma_xy_m * o.registration_sigma_xy_m,
        o.registration_sigma_xy_m * o.registration_sigma_xy_m,
        o.registration_sigma_yaw_rad * o.registration_sigma_yaw_rad;
  }
  return R;
}

Eigen::Vector3d relative_pose(const Eigen::Vector3d& x, const Eigen::Vector3d& x_c,
                              Eigen::Matrix3d* H_x, Eigen::Matrix3d* H_c) {
  const double dx = x(0) - x_c(0), dy = x(1) - x_c(1);
  const double c = std::cos(x_c(2)), s = std::sin(x_c(2));
  const Eigen::Vector3d h(c * dx + s * dy, -s * dx + c * dy, wrap_to_pi(x(2) - x_c(2)));
  if (H_x) *H_x << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
  if (H_c) *H_c << -c, -s, h(1), s, -c, -h(0), 0.0, 0.0, -1.0;
  return h;
}

Eigen::Vector3d compose_planar(const Eigen::Vector3d& x_j, const Eigen::Vector3d& d,
                               Eigen::Matrix3d* J) {
  const double c = std::cos(x_j(2)), s = std::sin(x_j(2));
  if (J) *J << 1.0, 0.0, -s * d(0) - c * d(1), 0.0, 1.0, c * d(0) - s * d(1), 0.0, 0.0, 1.0;
  return Eigen::Vector3d(x_j(0) + c * d(0) - s * d(1), x_j(1) + s * d(0) + c * d(1),
                         wrap_to_pi(x_j(2) + d(2)));
}

Eigen::Matrix<double, 5, 1> propagate_augmented(const Eigen::Matrix<double, 5, 1>& x, double dl,
                                                double dr, const WheelGeometry& g,
                                                double max_substep_rad,
                                                Eigen::Matrix<double, 5, 5>* Phi) {
  ROVERKIT_ASSERT(x(3) > 0.0 && x(4) > 0.0, "k_s and k_b must be positive");
  const int m = substep_count(dl, dr, max_substep_rad);
  Vector5d s = x;
  if (Phi) Phi->setIdentity();
  for (int k = 0; k < m; ++k) {
    Matrix5d F;
    s = augmented_substep(s, dl / m, dr / m, g, max_substep_rad, &F, nullptr);
    if (Phi) *Phi = F * *Phi;
  }
  return s;
}

EkfResult run_ekf(const std::vector<io::OdometryRow>& odometry,
                  const std::vector<io::RegistrationRow>& registrations,
                  const WheelGeometry& geometry, const EkfOptions& options,
                  const std::string& odometry_file, const std::string& registration_file,
                  const std::vector<long long>& image_steps) {
  options.check();
  if (!(geometry.wheel_radius_m > 0.0 && geometry.track_width_m > 0.0 &&
        geometry.track_factor > 0.0 && std::isfinite(geometry.effective_track_m()))) {
    throw InputError("wheel_radius, track_width and effective_track_factor must be > 0");
  }
  EkfResult out;
  if (odometry.empty()) return out;

  // Odometry: finite, steps strictly increasing (the reader checks too; rows may come from
  // elsewhere). Rows are named by their 1-based data row (comments may shift file lines).
  std::map<long long, std::size_t> index;
  for (std::size_t i = 0; i < odometry.size(); ++i) {
    const io::OdometryRow& o = odometry[i];
    const std::string where = "odometry row " + std::to_string(i + 1) + " (step " + std::to_string(o.step) + ")";
    if (!finite(o.time_s) || !finite(o.left_rad) || !finite(o.right_rad)) {
      throw InputError(where + ": non-finite value", odometry_file);
    }
    if (i > 0 && !(o.step > odometry[i - 1].step)) {
      throw InputError(where + ": step is out of order or repeated", odometry_file);
    }
    index.emplace(o.step, i);
  }

  // Registration rows, grouped by the later odometry index they end at.
  struct Use {
    std::size_t row;
    std::size_t earlier;
    bool inverted;
  };
  std::vector<std::vector<Use>> at(odometry.size());
  std::vector<int> needed(odometry.size(), 0);
  std::vector<bool> named(odometry.size(), false), ended(odometry.size(), false);
  std::map<std::pair<std::size_t, std::size_t>, int> seen;
  for (std::size_t k = 0; k < registrations.size(); ++k) {
    const io::RegistrationRow& r = registrations[k];
    const auto from = index.find(r.from), to = index.find(r.to);
    if (from == index.end() || to == index.end()) {
      const long long bad = from == index.end() ? r.from : r.to;
      throw InputError(row_name(r) + ": step " + std::to_string(bad) + " is not an odometry step",
                       registration_file, r.line);
    }
    if (r.from == r.to) throw InputError(row_name(r) + ": from == to", registration_file, r.line);
    for (int i = 0; i < 6; ++i) {
      if (!finite(r.delta(i))) throw InputError(row_name(r) + ": non-finite delta", registration_file, r.line);
    }
    if (r.covariance) {
      if (!r.covariance->allFinite()) {
        throw InputError(row_name(r) + ": non-finite covariance", registration_file, r.line);
      }
      const Eigen::Matrix3d Rm = planar_delta_covariance(r, options);
      const Eigen::LLT<Eigen::Matrix3d> llt(Rm);
      if (llt.info() != Eigen::Success || !((Rm - Rm.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * Rm.cwiseAbs().maxCoeff())) {
        throw InputError(row_name(r) + ": the x, y, yaw covariance is not symmetric positive definite",
                         registration_file, r.line);
      }
    }
    const bool inverted = from->second > to->second;
    const std::size_t earlier = inverted ? to->second : from->second;
    const std::size_t later = inverted ? from->second : to->second;
    const auto [it, fresh] = seen.emplace(std::make_pair(earlier, later), r.line);
    if (!fresh) {
      throw InputError(row_name(r) + ": the step pair is already measured on line " +
                           std::to_string(it->second),
                       registration_file, r.line);
    }
    at[later].push_back(Use{k, earlier, inverted});
    ++needed[earlier];
    named[earlier] = named[later] = true;
    ended[later] = true;
  }

  for (const long long step : image_steps) {
    const auto it = index.find(step);
    if (it == index.end())
      throw InputError("image step " + std::to_string(step) + " is not an odometry step", odometry_file);
    named[it->second] = true;
  }

  Filter f(geometry, options);
  std::map<std::size_t, std::pair<Eigen::Vector3d, Eigen::Matrix3d>> posterior;  // naive / rpe
  // Roll and pitch of the rover at each step relative to the first (level_registration): set at
  // the later step of each converged, non-degenerate row from its earlier step's; a step no such
  // row reaches keeps the last tilt before it.
  std::vector<std::optional<Eigen::Matrix3d>> tilt(odometry.size());
  tilt[0] = Eigen::Matrix3d::Identity();
  const auto tilt_at = [&](std::size_t i) {
    for (std::size_t k = i + 1; k-- > 0;)
      if (tilt[k]) return *tilt[k];
    return Eigen::Matrix3d::Identity().eval();
  };
  bool first_image = true;
  out.steps.reserve(odometry.size());
  for (std::size_t i = 0; i < odometry.size(); ++i) {
    if (i > 0) {
      f.propagate(odometry[i].left_rad - odometry[i - 1].left_rad,
                  odometry[i].right_rad - odometry[i - 1].right_rad);
    }
    if (named[i]) {
      if (!ended[i] && !first_image) {
        ++out.missing;
        out.events.push_back(EkfEvent{EkfEvent::Kind::kMissing, odometry[i].step, 0, 0.0});
      }
      first_image = false;
    }
    // Covariance intersection over the converged rows ending here (intersect_shared_rows).
    const auto converged_here = std::count_if(
        at[i].begin(), at[i].end(), [&](const Use& u) { return registrations[u.row].converged; });
    const double shared_scale =
        options.intersect_shared_rows
            ? static_cast<double>(std::max<std::ptrdiff_t>(1, converged_here))
            : 1.0;
    // One row's update (or the reason it was not used).
    auto use_row = [&](const Use& u) {
      const io::RegistrationRow& r = registrations[u.row];
      const long long earlier_step = odometry[u.earlier].step;
      if (!r.converged) {
        ++out.not_converged;
        out.events.push_back(EkfEvent{EkfEvent::Kind::kNotConverged, odometry[i].step, r.line, 0.0});
        return;
      }
      {
        Eigen::Vector3d delta = planar_delta(r);
        Eigen::Matrix3d Rm = shared_scale * planar_delta_covariance(r, options);
        if (u.inverted) {
          Eigen::Matrix3d J;
          delta = invert_delta(delta, &J);
          Rm = J * Rm * J.transpose();
        }
        if (options.level_registration) {
          // The motion earlier -> later in the earlier step's level frame; its planar part
          // replaces the row's (the covariance keeps the row's axes: the tilt is a few degrees).
          const Eigen::Isometry3d T_el = u.inverted ? r.T_from_to().inverse() : r.T_from_to();
          const Eigen::Matrix3d L = tilt_at(u.earlier);
          Eigen::Isometry3d T_level = Eigen::Isometry3d::Identity();
          T_level.linear() = L * T_el.linear();
          T_level.translation() = L * T_el.translation();
          const Pose2 level = planar_from_pose(T_level);
          delta = Eigen::Vector3d(level.x, level.y, level.phi);
          if (!r.degenerate && !tilt[i]) {
            // Tilt of the later step: its attitude with the yaw (level.phi, ZYX) taken out.
            tilt[i] = Eigen::AngleAxisd(-level.phi, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                      T_level.linear();
          }
        }
        Eigen::MatrixXd project;
        if (r.degenerate) project = observable_directions(r, Rm, options);
        if (r.degenerate && project.rows() == 0) {
          ++out.degenerate;
          out.events.push_back(EkfEvent{EkfEvent::Kind::kDegenerate, odometry[i].step, r.line, 0.0});
          return;
        }
        const Eigen::MatrixXd* proj = r.degenerate ? &project : nullptr;
        if (r.degenerate) ++out.partial;
        double chi2 = 0.0;
        bool ok = false;
        if (options.meas_mode == MeasurementMode::kClone) {
          ok = f.update_clone(earlier_step, delta, Rm, proj, &chi2);
        } else {
          const auto& [xj, Pj] = posterior.at(u.earlier);
          Eigen::Matrix3d J;
          const Eigen::Vector3d z = compose_planar(xj, delta, &J);
          const Eigen::Matrix3d R =
              options.meas_mode == MeasurementMode::kRpe ? Eigen::Matrix3d(Rm + J * Pj * J.transpose()) : Rm;
          ok = f.update_absolute(z, R, proj, &chi2);
        }
        if (ok) {
          ++out.used;
        } else {
          ++out.gated;
          out.events.push_back(EkfEvent{EkfEvent::Kind::kGated, odometry[i].step, r.line, chi2});
        }
      }
    };
    for (const Use& u : at[i]) {
      use_row(u);
      if (--needed[u.earlier] == 0) {
        if (options.meas_mode == MeasurementMode::kClone) f.drop_clone(odometry[u.earlier].step);
        posterior.erase(u.earlier);
      }
    }
    EkfStep s;
    s.step = odometry[i].step;
    s.time_s = odometry[i].time_s;
    s.alpha_rad = 0.5 * (odometry[i].left_rad + odometry[i].right_rad);
    const Eigen::Vector3d x = f.pose();
    s.state = PlanarState{x(0), x(1), x(2)};
    s.covariance = f.pose_covariance();
    if (!x.allFinite() || !s.covariance.allFinite()) {
      // Finite inputs far out of any physical range (a wheel turning 1e300 rad) overflow.
      throw ComputationError("odometry row " + std::to_string(i + 1) + " (step " +
                                 std::to_string(odometry[i].step) +
                                 "): the filter's state or covariance is no longer finite",
                             odometry_file);
    }
    out.steps.push_back(s);
    if (needed[i] > 0) {  // cloned after this step's updates, usable row or not
      if (options.meas_mode == MeasurementMode::kClone) {
        f.add_clone(odometry[i].step);
      } else {
        posterior.emplace(i, std::make_pair(x, s.covariance));
      }
    }
  }
  out.slip_track = f.slip_track();
  out.slip_track_covariance = f.slip_track_covariance();
  return out;
}

}  // namespace roverkit::fusion
