#include "roverkit/sim/world.hpp"

#include <cmath>

#include "roverkit/core/error.hpp"
#include "roverkit/sim/mesh_bvh.hpp"
#include "roverkit/sim/target_models.hpp"
#include "roverkit/sim/triangle_mesh.hpp"

namespace roverkit::sim {
namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

World::World(const WorldConfig& config) : terrain_(std::make_shared<Terrain>(config)) {
  for (const ObjectPlacement& p : config.objects) {
    const double z = terrain_->height(p.x_m, p.y_m) - p.sink_m;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(p.x_m, p.y_m, z);
    T.linear() = Eigen::AngleAxisd(p.yaw_deg * kDegToRad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    PlacedObject o;
    o.model = p.model;
    o.T_map_object = T;
    if (p.model == "science_rover") {
      ScienceRover rover = make_science_rover();
      o.bvh = std::make_shared<MeshBvh>(rover.mesh.transformed(T));
      if (!target_) target_ = TargetInWorld{T, T * rover.T_target_cache, T * rover.T_target_handle};
    } else if (p.model == "lander") {
      o.bvh = std::make_shared<MeshBvh>(make_lander().transformed(T));
    } else {
      throw InputError("unknown object model '" + p.model + "'");
    }
    objects_.push_back(std::move(o));
  }
}

void World::add_object(const std::string& model, const TriangleMesh& mesh,
                       const Eigen::Isometry3d& T_map_object) {
  PlacedObject o;
  o.model = model;
  o.T_map_object = T_map_object;
  o.bvh = std::make_shared<MeshBvh>(mesh.transformed(T_map_object));
  objects_.push_back(std::move(o));
}

World World::from_file(const std::string& path) { return World(read_world_config(path)); }

std::optional<TargetInWorld> World::target() const { return target_; }

bool World::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
                      double footprint_rad, SceneHit& hit) const {
  double best = max_range_m;
  bool found = false;
  double t_ground = 0.0;
  if (terrain_->intersect(origin, dir, max_range_m, t_ground)) {
    best = t_ground;
    found = true;
    hit.object = -1;
  }
  MeshHit mh;
  int best_object = -1;
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    if (objects_[k].bvh->intersect(origin, dir, best, mh) && mh.t < best) {
      best = mh.t;
      best_object = static_cast<int>(k);
      hit.normal = mh.normal;
      hit.albedo = mh.albedo;
      found = true;
    }
  }
  if (!found) return false;
  hit.t_m = best;
  hit.point = origin + best * dir;
  hit.object = best_object;
  if (best_object < 0) {
    Eigen::Vector3d n = terrain_->normal(hit.point.x(), hit.point.y());
    const double cos_inc = std::max(0.2, std::abs(n.dot(dir)));
    hit.normal = n;
    hit.albedo = terrain_->albedo(hit.point.x(), hit.point.y(), best * footprint_rad / cos_inc);
  }
  return true;
}

bool World::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                     double max_range_m) const {
  for (const PlacedObject& o : objects_) {
    if (o.bvh->occluded(origin, dir, max_range_m)) return true;
  }
  double t = 0.0;
  return terrain_->intersect(origin, dir, max_range_m, t);
}

}  // namespace roverkit::sim
