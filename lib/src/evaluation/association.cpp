#include "roverkit/evaluation/association.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "roverkit/core/error.hpp"

namespace roverkit::evaluation {

Association associate(const std::vector<double>& ref_stamps, const std::vector<double>& est_stamps,
                      double max_difference_s, double offset_s) {
  if (!(max_difference_s > 0)) throw UsageError("max difference must be > 0");
  // Candidates (difference, t_ref, t_est) as associate.py forms them, but only those inside the
  // window, found by binary search instead of the full N x M product.
  std::vector<std::tuple<double, std::size_t, std::size_t>> candidates;
  for (std::size_t e = 0; e < est_stamps.size(); ++e) {
    const double t = est_stamps[e] + offset_s;
    auto it = std::lower_bound(ref_stamps.begin(), ref_stamps.end(), t - max_difference_s);
    for (; it != ref_stamps.end() && *it < t + max_difference_s; ++it) {
      const double diff = std::abs(*it - t);
      if (diff < max_difference_s) {
        candidates.emplace_back(diff, static_cast<std::size_t>(it - ref_stamps.begin()), e);
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());  // (diff, ref, est): associate.py's order
  std::vector<char> ref_used(ref_stamps.size(), 0), est_used(est_stamps.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> matches;
  for (const auto& [diff, r, e] : candidates) {
    if (ref_used[r] || est_used[e]) continue;
    ref_used[r] = est_used[e] = 1;
    matches.emplace_back(r, e);
  }
  std::sort(matches.begin(), matches.end());
  Association a;
  for (const auto& [r, e] : matches) {
    a.ref_index.push_back(r);
    a.est_index.push_back(e);
  }
  return a;
}

std::size_t closest_index(const std::vector<double>& values, double target) {
  ROVERKIT_ASSERT(!values.empty(), "closest_index on an empty list");
  const auto it = std::lower_bound(values.begin(), values.end(), target);
  if (it == values.begin()) return 0;
  if (it == values.end()) return values.size() - 1;
  const std::size_t hi = static_cast<std::size_t>(it - values.begin());
  const std::size_t lo = hi - 1;
  return (std::abs(values[hi] - target) < std::abs(values[lo] - target)) ? hi : lo;
}

}  // namespace roverkit::evaluation
