#pragma once
/// @file The simulated world (issue 3): the terrain plus the objects standing on it (the target
/// science rover with its sample cache, the lander), one ray caster for all of them, and the named
/// start poses. Map frame: the terrain's frame (z up, metres). A dataset's world frame is fixed at
/// its start pose (design.md): T_map_world = start_frame(start).

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "roverkit/sim/terrain.hpp"
#include "roverkit/sim/world_config.hpp"

namespace roverkit::sim {

class MeshBvh;
struct TriangleMesh;

struct PlacedObject {
  std::string model;                 ///< "science_rover" or "lander"
  Eigen::Isometry3d T_map_object;    ///< the object's body frame in the map
  std::shared_ptr<const MeshBvh> bvh;  ///< its mesh, already in map coordinates
};

/// Where the target rover's sample cache and handle are (map frame), for the goal and HIPS issues.
struct TargetInWorld {
  Eigen::Isometry3d T_map_target;
  Eigen::Isometry3d T_map_cache;
  Eigen::Isometry3d T_map_handle;
};

struct SceneHit {
  double t_m = 0.0;                  ///< distance along the (unit) ray, m
  Eigen::Vector3d point;             ///< map frame
  Eigen::Vector3d normal;            ///< unit, map frame, facing the ray
  double albedo = 0.0;               ///< 0..1
  int object = -1;                   ///< index into objects(), -1 for the ground
};

class World {
 public:
  explicit World(const WorldConfig& config);
  static World from_file(const std::string& path);

  const Terrain& terrain() const { return *terrain_; }
  const WorldConfig& config() const { return terrain_->config(); }
  const std::vector<PlacedObject>& objects() const { return objects_; }
  /// Places one more object: `mesh` in its own frame, at T_map_object (tests, calibration targets).
  void add_object(const std::string& model, const TriangleMesh& mesh, const Eigen::Isometry3d& T_map_object);
  /// The first science rover placed, if any.
  std::optional<TargetInWorld> target() const;

  /// Nearest hit of the ray (unit dir) with the ground or an object within max_range_m.
  /// `footprint_m` is the size of the ray's pixel at 1 m (rad): the ground texture is band-limited
  /// to what a pixel resolves there (t * footprint / |cos incidence|), as a lens and sensor do.
  bool intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
                 double footprint_rad, SceneHit& hit) const;
  /// Whether anything blocks the ray within max_range_m (shadows).
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m) const;

  /// The planar start pose called `name` (WorldConfig::start), map frame.
  StartPose start(const std::string& name) const { return config().start(name); }

 private:
  std::shared_ptr<const Terrain> terrain_;
  std::vector<PlacedObject> objects_;
  std::optional<TargetInWorld> target_;
};

}  // namespace roverkit::sim
