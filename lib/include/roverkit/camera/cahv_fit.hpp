#pragma once
/// @file Fitting a CAHV model to 3-D points and their pixels (methods.md §5.4): a weighted,
/// normalised DLT, then weighted Levenberg–Marquardt on the reprojection error over the 12
/// numbers C, A, H, V (the §5.1 Jacobian), with the gauge fixed by dividing A, H and V by |A|
/// after each step. Used by CAHVOR linearisation (cahvor_model.hpp) and by HIPS calibration.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "roverkit/camera/cahv_model.hpp"

namespace roverkit::camera {

/// CAHV parameters as one vector (C, A, H, V) and back (the order of the LM and of a prior).
using CahvParameters = Eigen::Matrix<double, 12, 1>;
CahvParameters cahv_parameters(const CahvModel& model);

/// Weighted normalised DLT (methods.md §5.4 steps 1–3): points in the frame the model is wanted
/// in [m], their pixels; weights one per sample (> 0) or empty for all 1. Needs >= 6 samples,
/// neither coplanar nor collinear (12–20 recommended). A, H and V come out with |A| = 1 and A
/// pointing at the points' weighted centroid. Throws InputError for bad input (sizes,
/// non-finite values, weights <= 0, too few samples), ComputationError when the points are
/// degenerate.
CahvModel dlt_cahv(const std::vector<Eigen::Vector3d>& points,
                   const std::vector<Eigen::Vector2d>& pixels, int width, int height,
                   const std::vector<double>& weights = {});

struct CahvFitOptions {
  std::vector<double> weights;       ///< One per sample (> 0); empty: all 1.
  int max_iterations = 20;           ///< LM iterations (accepted or not) after the start.
  std::optional<CahvModel> initial;  ///< Warm start (online updates): skip the DLT.
  /// Hold C at this point (a known centre): the DLT's (or the warm start's) C is replaced by
  /// it and LM refines A, H and V alone.
  std::optional<Eigen::Vector3d> fixed_centre;
  /// Optional prior (theta - theta_prev)' Lambda (theta - theta_prev), theta as cahv_parameters;
  /// it steadies clustered samples. Lambda must be symmetric positive semi-definite.
  std::optional<CahvModel> prior;
  Eigen::Matrix<double, 12, 12> prior_information = Eigen::Matrix<double, 12, 12>::Zero();
};

struct CahvFitResult {
  CahvModel model;            ///< |A| = 1 (to rounding)
  double rms_px = 0.0;        ///< sqrt(sum w |r|^2 / sum w): per-sample distance RMS [px]
  double max_px = 0.0;        ///< largest residual distance [px]
  double initial_rms_px = 0;  ///< of the DLT (or the warm start) before LM [px]
  int iterations = 0;         ///< LM iterations run
  bool converged = false;     ///< the cost stopped decreasing (relative 1e-12) or is zero
  int samples = 0;
};

/// DLT (unless options.initial), then weighted LM (methods.md §5.4). Same input errors as
/// dlt_cahv; a sample behind the fitted camera is a ComputationError.
CahvFitResult fit_cahv(const std::vector<Eigen::Vector3d>& points,
                       const std::vector<Eigen::Vector2d>& pixels, int width, int height,
                       const CahvFitOptions& options = {});

/// Residual RMS and maximum [px] of a model on samples (same definitions as CahvFitResult);
/// a sample that does not project counts as infinite.
void cahv_residuals(const CahvModel& model, const std::vector<Eigen::Vector3d>& points,
                    const std::vector<Eigen::Vector2d>& pixels, const std::vector<double>& weights,
                    double& rms_px, double& max_px);

}  // namespace roverkit::camera
