#pragma once
/// @file A range map made ready for the default registration mode once, for every registration
/// it takes part in: register --dataset registers each map as the fixed one for pairs_back pairs
/// and as the moving one for as many, and register_best_of one pair from several guesses. It
/// holds the usable points in Morton order and the finest level, and builds each pyramid level's
/// cloud, and the surface fans where the map is the fixed one, on first use. register_maps on
/// prepared maps gives bit for bit the result it gives on the range maps.

#include <Eigen/Geometry>
#include <Eigen/StdVector>
#include <cstddef>
#include <memory>
#include <vector>

#include "roverkit/core/range_map.hpp"
#include "roverkit/registration/icp.hpp"

namespace roverkit::registration {

class PreparedMap {
 public:
  /// Applies options' min_range_m and max_range_m (the usable points), orders them and makes the
  /// finest level at options.voxel_m. Keeps `map` for the paper mode. Registrations on this map
  /// must use the same min_range_m, max_range_m, voxel_m and normal_neighbours.
  PreparedMap(std::shared_ptr<const RangeMap> map, const RegistrationOptions& options);
  ~PreparedMap();
  PreparedMap(PreparedMap&&) noexcept;
  PreparedMap& operator=(PreparedMap&&) noexcept;
  PreparedMap(const PreparedMap&) = delete;
  PreparedMap& operator=(const PreparedMap&) = delete;

  const RangeMap& map() const;        ///< The map as given.
  std::size_t usable_points() const;  ///< Finite points within the range limits.
  std::size_t far_points() const;     ///< Dropped as far outliers (RegistrationResult).
  std::size_t duplicate_points() const;  ///< Exact duplicates dropped (RegistrationResult).

  struct Impl;  // lib/src/registration/prepared_map_impl.hpp
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// register_maps (icp.hpp) on prepared maps; safe to call from several threads on the same maps.
/// @throws InputError as register_maps, and where the maps were prepared with other
///         min_range_m, max_range_m, voxel_m or normal_neighbours than `options`.
RegistrationResult register_maps(const PreparedMap& fixed, const PreparedMap& moving,
                                 const Eigen::Isometry3d& T_init,
                                 const RegistrationOptions& options = {});

/// register_best_of (icp.hpp) on prepared maps: the fixed map's fans are built once for every
/// guess.
RegistrationResult register_best_of(
    const PreparedMap& fixed, const PreparedMap& moving,
    const std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>& guesses,
    const RegistrationOptions& options = {}, std::size_t* chosen = nullptr);

}  // namespace roverkit::registration
