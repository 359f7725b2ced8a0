#pragma once
/// @file The fixed cloud's surface for the paper's hybrid ICP/IPM (methods.md 2.1): a k-D tree
/// (nanoflann, kept in the .cpp) and, per point, the fan of triangles it forms with its 6
/// nearest neighbours, sorted by angle about its PCA normal. Built once per fixed cloud.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace roverkit::registration {

struct SurfaceFanOptions {
  int neighbours = 6;               ///< Neighbours per point that form its fan (paper: 6).
  /// Neighbours whose PCA gives the point's normal (at least `neighbours`; more smooths the
  /// normal of a noisy scan).
  int normal_neighbours = 6;
  double max_edge_factor = 3.0;     ///< Faces with an edge over this x the local spacing go.
  /// Faces with area under this x (local spacing)^2 go (slivers).
  double min_area_factor = 0.01;
  /// Threads that build the normals and fans (0: all cores); the fans do not depend on it.
  int threads = 1;
};

/// What a query finds on the fixed surface.
struct SurfaceMatch {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< Closest surface point c [m].
  /// Face normal at c (unit); the point's PCA normal when no face was left (IPM case).
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  std::size_t nearest = 0;      ///< Index of the nearest fixed point p2.
  bool on_face = false;         ///< False: c = p2 (p2 has no face: the IPM case).
  /// c lies inside p2's fan: on a face, on an edge through p2, or at p2 when its fan closes
  /// (a face between every two angularly consecutive neighbours); not on the fan's rim. False
  /// marks a query beyond the surface's boundary (or in a hole).
  bool interior = false;
  double distance_m = 0.0;      ///< |query - c| [m].
};

/// Surface fans of a fixed cloud. The points are copied (as given; callers centre them).
class SurfaceFans {
 public:
  /// Builds the k-D tree, the normals and the fans. Needs at least neighbours + 1 points.
  explicit SurfaceFans(const Eigen::Matrix3Xd& points, const SurfaceFanOptions& options = {});
  ~SurfaceFans();
  SurfaceFans(SurfaceFans&&) noexcept;
  SurfaceFans& operator=(SurfaceFans&&) noexcept;
  SurfaceFans(const SurfaceFans&) = delete;
  SurfaceFans& operator=(const SurfaceFans&) = delete;

  /// Nearest fixed point p2 to q, then the closest point on p2's faces (or p2 itself).
  /// `face_normal` false leaves SurfaceMatch::normal at p2's PCA normal even on a face (the
  /// default mode's residual direction), which saves the face normal's cross product and root.
  SurfaceMatch closest(const Eigen::Vector3d& q, bool face_normal = true) const;
  /// The same from a hint: p2 by greedy descent over the neighbour graph from fixed point
  /// `hint` (the last iteration's p2), falling back to the tree after 32 moves. Exact when q
  /// moved little since the hint was found (a fraction of the spacing); used by the ICP loop
  /// once its steps are small.
  SurfaceMatch closest_from(const Eigen::Vector3d& q, std::size_t hint,
                            bool face_normal = true) const;

  std::size_t size() const;                ///< Number of fixed points.
  const Eigen::Matrix3Xd& points() const;  ///< The fixed points [m].
  const Eigen::Matrix3Xd& normals() const; ///< Per-point unit PCA normals (sign arbitrary).
  std::size_t face_count() const;          ///< Total faces kept, over all fans.
  /// Point i's fan does not close (a face missing between two angularly consecutive neighbours),
  /// or one of its fan neighbours' does not: i lies on or next to the surface's boundary.
  bool near_open_fan(std::size_t i) const;
  /// Faces (index pairs of neighbours, the third vertex being point i) of point i's fan.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> fan(std::size_t i) const;
  /// Median nearest-neighbour distance over the cloud [m], over the points whose nearest
  /// neighbour is not a duplicate of them (0 when every point has a duplicate).
  double median_spacing_m() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace roverkit::registration
