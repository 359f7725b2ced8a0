#pragma once
/// @file Timestamp association of two trajectories, exactly as the TUM RGB-D benchmark's
/// associate.py does it: every pair with |t_ref - (t_est + offset)| < max_difference is a
/// candidate; candidates are taken greedily in order of increasing difference (ties: earlier
/// reference, then earlier estimate), each stamp at most once; the result is in reference order.

#include <cstddef>
#include <vector>

namespace roverkit::evaluation {

struct Association {
  std::vector<std::size_t> ref_index;  ///< index into the reference, increasing
  std::vector<std::size_t> est_index;  ///< matching index into the estimate
  std::size_t size() const { return ref_index.size(); }
};

/// @param ref_stamps, est_stamps  increasing stamps [s]
/// @param max_difference_s  strict bound on |t_ref - (t_est + offset_s)| [s], > 0
/// @param offset_s  added to estimate stamps (TUM's --offset) [s]
Association associate(const std::vector<double>& ref_stamps, const std::vector<double>& est_stamps,
                      double max_difference_s, double offset_s = 0.0);

/// Index of the element of increasing `values` closest to `target` (ties: the lower index), as
/// the TUM tools' find_closest_index. `values` must not be empty.
std::size_t closest_index(const std::vector<double>& values, double target);

}  // namespace roverkit::evaluation
