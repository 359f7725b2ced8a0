#pragma once
/// @file Robust weights for iteratively reweighted registration (methods.md 2.3 item 2):
/// w_i = rho(e_i) / sigma_i^2, with the scale c = 3 * 1.4826 * MAD of the residuals, floored at
/// the noise.

#include <string>
#include <vector>

namespace roverkit::registration {

enum class RobustKernel {
  kNone,          ///< rho = 1
  kHuber,         ///< rho = min(1, c / |e|)
  kCauchy,        ///< rho = 1 / (1 + (e / c)^2)
  kTukey,         ///< rho = (1 - (e / c)^2)^2 for |e| < c, else 0
  kGemanMcClure,  ///< rho = (c^2 / (c^2 + e^2))^2 (the default)
  kTrimmed,       ///< rho = 1 for the 75 % smallest |e|, else 0
};

/// Parses "none", "huber", "cauchy", "tukey", "geman_mcclure", "trimmed"; InputError otherwise.
RobustKernel parse_robust_kernel(const std::string& name);
const char* to_string(RobustKernel kernel);
/// The names parse_robust_kernel accepts, for --help and error messages.
const std::vector<std::string>& robust_kernel_names();

/// rho(e) for scale c > 0 (not for kTrimmed, whose weight depends on the rank: see
/// robust_weights).
double robust_weight(RobustKernel kernel, double e, double c);

/// e * d rho / d e at e (<= 0 for these kernels; 0 for none and trimmed): the robust
/// estimator's response is sum (rho + e rho') J^T J, the bread of its sandwich covariance.
double robust_weight_slope(RobustKernel kernel, double e, double c);

/// The scale c = 3 * 1.4826 * MAD(|e|) (MAD about zero: residuals of a converged fit centre on
/// zero), floored at `floor` [m].
double robust_scale(const std::vector<double>& residuals, double floor);

/// rho for every residual (overwrites `weights`); for kTrimmed the 75 % smallest |e| get 1.
void robust_weights(RobustKernel kernel, const std::vector<double>& residuals, double c,
                    std::vector<double>& weights);

}  // namespace roverkit::registration
