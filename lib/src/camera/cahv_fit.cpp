#include "roverkit/camera/cahv_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <string>

#include "roverkit/core/error.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::camera {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Samples {
  const std::vector<Eigen::Vector3d>& points;
  const std::vector<Eigen::Vector2d>& pixels;
  std::vector<double> weights;  // all filled
};

Samples check_samples(const std::vector<Eigen::Vector3d>& points,
                      const std::vector<Eigen::Vector2d>& pixels,
                      const std::vector<double>& weights, const char* who) {
  const std::string w = who;
  if (points.size() != pixels.size()) {
    throw InputError(w + ": " + std::to_string(points.size()) + " points but " +
                     std::to_string(pixels.size()) + " pixels");
  }
  if (!weights.empty() && weights.size() != points.size()) {
    throw InputError(w + ": " + std::to_string(weights.size()) + " weights for " +
                     std::to_string(points.size()) + " samples");
  }
  if (points.size() < 6) {
    throw InputError(w + ": a CAHV fit needs at least 6 samples, got " +
                     std::to_string(points.size()));
  }
  Samples s{points, pixels, weights.empty() ? std::vector<double>(points.size(), 1.0) : weights};
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!points[k].allFinite() || !pixels[k].allFinite()) {
      throw InputError(w + ": sample " + std::to_string(k) + " is not finite");
    }
    if (!(s.weights[k] > 0.0) || !std::isfinite(s.weights[k])) {
      throw InputError(w + ": weight " + std::to_string(k) + " must be finite and > 0, got " +
                       io::format_double(s.weights[k]));
    }
  }
  return s;
}

// Weighted Hartley normalisation of n-vectors: centre, then scale the weighted mean distance
// from the centre to sqrt(n). Returns the (n+1)x(n+1) similarity.
template <int N>
Eigen::Matrix<double, N + 1, N + 1> hartley(const std::vector<Eigen::Matrix<double, N, 1>>& x,
                                            const std::vector<double>& w) {
  Eigen::Matrix<double, N, 1> centre = Eigen::Matrix<double, N, 1>::Zero();
  double sw = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    centre += w[k] * x[k];
    sw += w[k];
  }
  centre /= sw;
  double mean = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) mean += w[k] * (x[k] - centre).norm();
  mean /= sw;
  if (!(mean > 0.0)) throw ComputationError("CAHV fit: all samples coincide");
  const double s = std::sqrt(static_cast<double>(N)) / mean;
  Eigen::Matrix<double, N + 1, N + 1> T = Eigen::Matrix<double, N + 1, N + 1>::Identity();
  T.template topLeftCorner<N, N>() *= s;
  T.template topRightCorner<N, 1>() = -s * centre;
  return T;
}

double cost_of(const CahvParameters& th, const Samples& s,
               const std::optional<CahvParameters>& prior,
               const Eigen::Matrix<double, 12, 12>& info) {
  const Eigen::Vector3d C = th.segment<3>(0), A = th.segment<3>(3), H = th.segment<3>(6),
                        V = th.segment<3>(9);
  double cost = 0.0;
  for (std::size_t k = 0; k < s.points.size(); ++k) {
    const Eigen::Vector3d d = s.points[k] - C;
    const double rho = d.dot(A);
    if (!(rho > 0.0)) return kInf;
    const Eigen::Vector2d r = s.pixels[k] - Eigen::Vector2d(d.dot(H) / rho, d.dot(V) / rho);
    cost += s.weights[k] * r.squaredNorm();
  }
  if (prior) {
    const CahvParameters e = th - *prior;
    cost += e.dot(info * e);
  }
  return std::isfinite(cost) ? cost : kInf;
}

void normalise_gauge(CahvParameters& th) {
  const double n = th.segment<3>(3).norm();
  th.segment<9>(3) /= n;
}

}  // namespace

CahvParameters cahv_parameters(const CahvModel& model) {
  CahvParameters th;
  th << model.C(), model.A(), model.H(), model.V();
  return th;
}

void cahv_residuals(const CahvModel& model, const std::vector<Eigen::Vector3d>& points,
                    const std::vector<Eigen::Vector2d>& pixels, const std::vector<double>& weights,
                    double& rms_px, double& max_px) {
  double sum = 0.0;
  double sw = 0.0;
  max_px = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double w = weights.empty() ? 1.0 : weights[k];
    Eigen::Vector2d px;
    const double e = model.project_point(points[k], px) ? (px - pixels[k]).norm() : kInf;
    sum += w * e * e;
    sw += w;
    max_px = std::max(max_px, e);
  }
  rms_px = sw > 0.0 ? std::sqrt(sum / sw) : 0.0;
}

CahvModel dlt_cahv(const std::vector<Eigen::Vector3d>& points,
                   const std::vector<Eigen::Vector2d>& pixels, int width, int height,
                   const std::vector<double>& weights) {
  const Samples s = check_samples(points, pixels, weights, "dlt_cahv");
  const std::size_t n = points.size();

  // 1. Normalise (weighted Hartley): sqrt(3) for the points, sqrt(2) for the pixels.
  const Eigen::Matrix4d T3 = hartley<3>(points, s.weights);
  const Eigen::Matrix3d T2 = hartley<2>(pixels, s.weights);
  {
    // Coplanar or collinear points leave the DLT without a unique solution.
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d q = T3.topLeftCorner<3, 3>() * points[k] + T3.topRightCorner<3, 1>();
      cov += s.weights[k] * q * q.transpose();
    }
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues();
    if (!(ev(0) > 1e-10 * ev(2))) {
      throw ComputationError("CAHV fit: the points are coplanar or collinear");
    }
  }

  // 2. The DLT rows, scaled by sqrt(w).
  Eigen::MatrixXd D(2 * n, 12);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector4d X = T3 * points[k].homogeneous();
    const Eigen::Vector3d x = T2 * pixels[k].homogeneous();
    const double sw = std::sqrt(s.weights[k]);
    const Eigen::Index r = 2 * static_cast<Eigen::Index>(k);
    D.row(r) << sw * X.transpose(), Eigen::RowVector4d::Zero(), -sw * x.x() * X.transpose();
    D.row(r + 1) << Eigen::RowVector4d::Zero(), sw * X.transpose(), -sw * x.y() * X.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(D, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv(10) > 1e-12 * sv(0))) {
    throw ComputationError("CAHV fit: the samples do not determine a camera (DLT rank < 11)");
  }
  const Eigen::VectorXd m = svd.matrixV().col(11);
  Eigen::Matrix<double, 3, 4> Mn;
  Mn << m.segment<4>(0).transpose(), m.segment<4>(4).transpose(), m.segment<4>(8).transpose();
  const Eigen::Matrix<double, 3, 4> M = T2.inverse() * Mn * T3;

  // 3. Extract CAHV.
  const double scale = M.block<1, 3>(2, 0).norm();
  if (!(scale > 0.0)) throw ComputationError("CAHV fit: the DLT has no axis (A = 0)");
  Eigen::Vector3d A = M.block<1, 3>(2, 0).transpose() / scale;
  Eigen::Vector3d H = M.block<1, 3>(0, 0).transpose() / scale;
  Eigen::Vector3d V = M.block<1, 3>(1, 0).transpose() / scale;
  const Eigen::Matrix3d M3 = M.leftCols<3>();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(M3);
  if (!lu.isInvertible()) throw ComputationError("CAHV fit: the DLT's 3x3 part is singular");
  const Eigen::Vector3d C = -lu.solve(M.col(3));
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double sw = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    centroid += s.weights[k] * points[k];
    sw += s.weights[k];
  }
  centroid /= sw;
  if (A.dot(centroid - C) < 0.0) {
    A = -A;
    H = -H;
    V = -V;
  }
  return CahvModel(width, height, C, A, H, V);
}

CahvFitResult fit_cahv(const std::vector<Eigen::Vector3d>& points,
                       const std::vector<Eigen::Vector2d>& pixels, int width, int height,
                       const CahvFitOptions& options) {
  const Samples s = check_samples(points, pixels, options.weights, "fit_cahv");
  if (options.max_iterations < 0) throw InputError("fit_cahv: max_iterations must be >= 0");
  CahvModel start =
      options.initial ? *options.initial : dlt_cahv(points, pixels, width, height, s.weights);
  if (options.fixed_centre) {
    if (!options.fixed_centre->allFinite()) throw InputError("fit_cahv: fixed_centre not finite");
    start = CahvModel(width, height, *options.fixed_centre, start.A(), start.H(), start.V());
  }
  std::optional<CahvParameters> prior;
  if (options.prior) prior = cahv_parameters(*options.prior);
  const Eigen::Matrix<double, 12, 12>& info = options.prior_information;

  CahvParameters th = cahv_parameters(start);
  normalise_gauge(th);
  double cost = cost_of(th, s, prior, info);
  if (!std::isfinite(cost)) {
    throw ComputationError("fit_cahv: a sample lies behind the starting camera");
  }
  CahvFitResult result{start, 0.0, 0.0, 0.0, 0, false, static_cast<int>(points.size())};
  double max0 = 0.0;
  cahv_residuals(start, points, pixels, s.weights, result.initial_rms_px, max0);

  double lambda = 1e-3;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (cost == 0.0) {
      result.converged = true;
      break;
    }
    ++result.iterations;
    // Normal equations of the weighted reprojection error (the §5.1 Jacobian).
    Eigen::Matrix<double, 12, 12> N = Eigen::Matrix<double, 12, 12>::Zero();
    CahvParameters g = CahvParameters::Zero();
    const Eigen::Vector3d C = th.segment<3>(0), A = th.segment<3>(3), H = th.segment<3>(6),
                          V = th.segment<3>(9);
    for (std::size_t k = 0; k < points.size(); ++k) {
      const Eigen::Vector3d d = points[k] - C;
      const double rho = d.dot(A);
      const double x = d.dot(H) / rho;
      const double y = d.dot(V) / rho;
      Eigen::Matrix<double, 2, 12> J = Eigen::Matrix<double, 2, 12>::Zero();
      J.block<1, 3>(0, 0) = (-(H - x * A) / rho).transpose();
      J.block<1, 3>(0, 3) = (-x * d / rho).transpose();
      J.block<1, 3>(0, 6) = (d / rho).transpose();
      J.block<1, 3>(1, 0) = (-(V - y * A) / rho).transpose();
      J.block<1, 3>(1, 3) = (-y * d / rho).transpose();
      J.block<1, 3>(1, 9) = (d / rho).transpose();
      const Eigen::Vector2d r = pixels[k] - Eigen::Vector2d(x, y);
      N += s.weights[k] * J.transpose() * J;
      g += s.weights[k] * J.transpose() * r;
    }
    if (prior) {
      N += info;
      g -= info * (th - *prior);
    }
    if (options.fixed_centre) {  // no step in C
      N.topRows<3>().setZero();
      N.leftCols<3>().setZero();
      N.topLeftCorner<3, 3>().setIdentity();
      g.head<3>().setZero();
    }
    Eigen::Matrix<double, 12, 1> D = N.diagonal();
    const double dmax = D.maxCoeff();
    for (int i = 0; i < 12; ++i) D(i) = std::max(D(i), 1e-15 * dmax);

    bool accepted = false;
    double new_cost = cost;
    while (lambda < 1e12) {
      Eigen::Matrix<double, 12, 12> Nd = N;
      Nd.diagonal() += lambda * D;
      const CahvParameters step = Nd.ldlt().solve(g);
      CahvParameters trial = th + step;
      if (step.allFinite() && trial.segment<3>(3).norm() > 0.0) {
        normalise_gauge(trial);
        new_cost = cost_of(trial, s, prior, info);
        if (new_cost < cost) {
          th = trial;
          accepted = true;
          lambda = std::max(lambda / 10.0, 1e-12);
          break;
        }
      }
      lambda *= 10.0;
    }
    if (!accepted) {  // no step lowers the cost: a minimum to rounding level
      result.converged = true;
      break;
    }
    const double decrease = cost - new_cost;
    cost = new_cost;
    if (decrease <= 1e-12 * (cost + decrease)) {
      result.converged = true;
      break;
    }
  }
  result.model = CahvModel(width, height, th.segment<3>(0), th.segment<3>(3), th.segment<3>(6),
                           th.segment<3>(9));
  cahv_residuals(result.model, points, pixels, s.weights, result.rms_px, result.max_px);
  return result;
}

}  // namespace roverkit::camera
