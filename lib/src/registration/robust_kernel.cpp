// Robust kernels (methods.md 2.3 item 2).
#include "roverkit/registration/robust_kernel.hpp"

#include <algorithm>
#include <cmath>

#include "roverkit/core/error.hpp"

namespace roverkit::registration {

const std::vector<std::string>& robust_kernel_names() {
  static const std::vector<std::string> names = {"none",  "huber",         "cauchy",
                                                 "tukey", "geman_mcclure", "trimmed"};
  return names;
}

RobustKernel parse_robust_kernel(const std::string& name) {
  if (name == "none") return RobustKernel::kNone;
  if (name == "huber") return RobustKernel::kHuber;
  if (name == "cauchy") return RobustKernel::kCauchy;
  if (name == "tukey") return RobustKernel::kTukey;
  if (name == "geman_mcclure") return RobustKernel::kGemanMcClure;
  if (name == "trimmed") return RobustKernel::kTrimmed;
  throw InputError("robust kernel must be none, huber, cauchy, tukey, geman_mcclure or trimmed (got \"" +
                   name + "\")");
}

const char* to_string(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::kNone: return "none";
    case RobustKernel::kHuber: return "huber";
    case RobustKernel::kCauchy: return "cauchy";
    case RobustKernel::kTukey: return "tukey";
    case RobustKernel::kGemanMcClure: return "geman_mcclure";
    case RobustKernel::kTrimmed: return "trimmed";
  }
  return "?";
}

double robust_weight(RobustKernel kernel, double e, double c) {
  const double a = std::abs(e);
  switch (kernel) {
    case RobustKernel::kNone:
    case RobustKernel::kTrimmed: return 1.0;
    case RobustKernel::kHuber: return a <= c ? 1.0 : c / a;
    case RobustKernel::kCauchy: return 1.0 / (1.0 + (e / c) * (e / c));
    case RobustKernel::kTukey: {
      if (a >= c) return 0.0;
      const double u = 1.0 - (e / c) * (e / c);
      return u * u;
    }
    case RobustKernel::kGemanMcClure: {
      const double u = c * c / (c * c + e * e);
      return u * u;
    }
  }
  return 1.0;
}

double robust_weight_slope(RobustKernel kernel, double e, double c) {
  const double a = std::abs(e), u = (e / c) * (e / c);
  switch (kernel) {
    case RobustKernel::kNone:
    case RobustKernel::kTrimmed: return 0.0;
    case RobustKernel::kHuber: return a <= c ? 0.0 : -c / a;
    case RobustKernel::kCauchy: return -2.0 * u / ((1.0 + u) * (1.0 + u));
    case RobustKernel::kTukey: return a >= c ? 0.0 : -4.0 * u * (1.0 - u);
    case RobustKernel::kGemanMcClure: return -4.0 * u / ((1.0 + u) * (1.0 + u) * (1.0 + u));
  }
  return 0.0;
}

double robust_scale(const std::vector<double>& residuals, double floor) {
  if (residuals.empty()) return floor;
  std::vector<double> a(residuals.size());
  std::transform(residuals.begin(), residuals.end(), a.begin(), [](double e) { return std::abs(e); });
  const auto mid = a.begin() + static_cast<long>(a.size() / 2);
  std::nth_element(a.begin(), mid, a.end());
  return std::max(3.0 * 1.4826 * *mid, floor);
}

void robust_weights(RobustKernel kernel, const std::vector<double>& residuals, double c,
                    std::vector<double>& weights) {
  weights.resize(residuals.size());
  if (kernel == RobustKernel::kTrimmed) {
    std::vector<double> a(residuals.size());
    std::transform(residuals.begin(), residuals.end(), a.begin(), [](double e) { return std::abs(e); });
    if (a.empty()) return;
    // Keep the 75 % smallest: the cut is the keep-th smallest |e| (at least one kept).
    const std::size_t keep = std::max<std::size_t>(1, (a.size() * 3) / 4);
    std::nth_element(a.begin(), a.begin() + static_cast<long>(keep - 1), a.end());
    const double cut = a[keep - 1];
    for (std::size_t i = 0; i < residuals.size(); ++i) weights[i] = std::abs(residuals[i]) <= cut ? 1.0 : 0.0;
    return;
  }
  for (std::size_t i = 0; i < residuals.size(); ++i) weights[i] = robust_weight(kernel, residuals[i], c);
}

}  // namespace roverkit::registration
