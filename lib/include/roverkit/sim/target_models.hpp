#pragma once
/// @file The simulated world's objects (issue 3): the target "science rover" with the sample cache
/// on its rear deck, and a lander. Each is built in its own body frame (REP 103: x forward, y left,
/// z up, origin on the ground under the object's centre, metres) as a union of closed primitives
/// (triangle_mesh.hpp) that touch or overlap, so every part is a closed surface and the whole is
/// closed from outside. Albedos differ between parts so that stereo sees their edges.
///
/// The same functions write the committed models in data/models (see data/models/README.md);
/// change the geometry here, then regenerate those files.

#include <Eigen/Geometry>

#include "roverkit/sim/triangle_mesh.hpp"

namespace roverkit::sim {

/// Part albedos (0..1).
namespace target_albedo {
constexpr float kWheel = 0.10f;
constexpr float kBody = 0.55f;
constexpr float kSolarDeck = 0.15f;
constexpr float kSuspension = 0.40f;  ///< struts, rocker beams, axles
constexpr float kMast = 0.60f;
constexpr float kCameraHead = 0.30f;
constexpr float kLens = 0.05f;
constexpr float kAntenna = 0.50f;
constexpr float kCache = 0.80f;
constexpr float kHandle = 0.70f;
constexpr float kLanderBase = 0.60f;
constexpr float kLanderPetal = 0.20f;  ///< solar cells
constexpr float kLanderInstrument = 0.45f;
constexpr float kLanderDish = 0.75f;
}  // namespace target_albedo

/// A FIDO/Sojourner-sized six-wheeled rover (about 0.70 x 0.66 x 0.90 m):
/// - body 0.60 x 0.40 x 0.15 m, bottom at z = 0.20, top at 0.35; on it a solar-panel deck
///   0.64 x 0.44 x 0.01 m (top at z = 0.36);
/// - six wheels (radius 0.10, width 0.08, 24-sided cylinders, axis along y) at x = -0.25, 0, 0.25,
///   y = +-0.29, centre z = 0.10, so each touches the ground z = 0 (a vertex exactly at the
///   bottom); each on a vertical strut and axle from a rocker beam along the body's side;
/// - a mast at x = 0.22 up to a camera head (top at z = 0.90) with two lenses looking forward,
///   an antenna at the rear left;
/// - the sample cache (make_sample_cache) on the rear deck, at x = -0.18, y = -0.08.
struct ScienceRover {
  TriangleMesh mesh;                 ///< in the rover's body frame ("target")
  /// The cache container's frame: the centre of its base, axes parallel to the rover's; its base
  /// lies on the deck (z = 0.36).
  Eigen::Isometry3d T_target_cache = Eigen::Isometry3d::Identity();
  /// The grasp point: the middle of the handle's top bar (on its centre line). x along the bar
  /// (the rover's x), z the approach direction of a gripper coming from above, so z points DOWN
  /// into the handle (a half turn about x: y points right); the fingers close along y.
  Eigen::Isometry3d T_target_handle = Eigen::Isometry3d::Identity();
};

ScienceRover make_science_rover();

/// The sample cache alone, in its own frame (origin at the centre of the container's base, z up):
/// a container 0.10 (x) x 0.08 (y) x 0.06 (z) m, and on its lid a U-shaped handle along x: a bar
/// 1 cm thick, 6 cm wide outside, its top 3 cm above the lid (z = 0.09), the top bar's centre line
/// at z = 0.085; the legs go 2 mm into the lid. The goal issue's a-priori cache model.
TriangleMesh make_sample_cache();
/// T_cache_handle of make_sample_cache(): the grasp point (ScienceRover::T_target_handle's
/// convention) in the cache frame.
Eigen::Isometry3d sample_cache_T_cache_handle();

/// A Mars Pathfinder-like lander (about 2.6 m across with its petals open, 1.05 m tall):
/// - a base 0.42 m high whose outline is an equilateral triangle of side 1.4 m with its corners
///   cut 0.2 m (a hexagon 1.04 m across the flats, 1.2 m across the corners), with an instrument
///   box on top (z up to 0.50);
/// - three petals (hexagonal slabs 1.0 m wide at the hinge, 1.04 m long, 3 cm thick, solar cells)
///   hinged on the long sides, lying open with their tips on the ground, tilted 3, 4 and 5 deg;
/// - a camera mast (camera head 0.95 to 1.05 m), a high-gain dish on a post, a low-gain antenna.
TriangleMesh make_lander();

}  // namespace roverkit::sim
