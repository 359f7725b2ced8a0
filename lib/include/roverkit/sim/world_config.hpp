#pragma once
/// @file The parameters of a simulated world (issue 3): terrain relief, rocks, soft soil, ground
/// texture and sun. This struct is the one source of defaults; data/worlds/pit.yaml documents
/// the same keys. A world is fully determined by its config (seed included).
///
/// YAML layout (every key optional, the default below when absent; unknown keys are errors):
///   seed: 1
///   terrain: {size_m, resolution_m, octaves, base_wavelength_m, rms_height_m, persistence,
///             slope_dzdx, slope_dzdy}
///   rocks:   {density_per_m2, sfd_exponent, min_diameter_m, max_diameter_m, height_ratio,
///             clear_radius_m, albedo_delta}
///   soil:    {patches, radius_min_m, radius_max_m, slip, edge_m, background_slip}
///   texture: {base_albedo, contrast, coarse_scale_m, finest_scale_m, persistence}
///   sun:     {enabled, azimuth_deg, elevation_deg}
///   objects: [{model: science_rover|lander, x_m, y_m, yaw_deg, sink_m}, ...]
///   starts:  {<name>: {x_m, y_m, yaw_deg}, ...}     (the start "origin" = 0, 0, 0 always exists)

#include <cstdint>
#include <string>
#include <vector>

namespace roverkit::sim {

/// Fractal (multi-octave gradient noise) relief of the ground, world frame (z up), metres.
struct TerrainNoiseConfig {
  double size_m = 12.0;             ///< side of the square map, centred on the origin (m)
  double resolution_m = 0.01;       ///< grid spacing of the height map (m); size/resolution cells
  int octaves = 7;                  ///< noise octaves (1..16); wavelength halves per octave
  double base_wavelength_m = 4.0;   ///< wavelength of the coarsest octave (m)
  double rms_height_m = 0.04;       ///< RMS of the fractal relief about its mean (m); 0 = flat
  double persistence = 0.5;         ///< amplitude ratio of successive octaves (0..1]
  double slope_dzdx = 0.0;          ///< planar tilt added to the relief, dz/dx (dimensionless)
  double slope_dzdy = 0.0;          ///< planar tilt added to the relief, dz/dy (dimensionless)
};

/// Rocks: a truncated power-law size-frequency distribution, cumulative N(>D) ~ D^-b.
struct RockConfig {
  double density_per_m2 = 2.0;      ///< rocks per m^2 with diameter >= min_diameter_m
  double sfd_exponent = 2.5;        ///< b of N(>D) ~ D^-b (Mars-like ~2.5)
  double min_diameter_m = 0.03;     ///< smallest rock placed (m)
  double max_diameter_m = 0.30;     ///< largest rock placed (m)
  double height_ratio = 0.5;        ///< rock height / diameter (dimensionless)
  double clear_radius_m = 0.5;      ///< no rock within this distance of the origin (start pose) (m)
  double albedo_delta = 0.05;       ///< added to the ground albedo on a rock (may be negative)
};

/// Soft-soil patches: discs where the rover model slips more.
struct SoilConfig {
  int patches = 3;                  ///< number of patches (0..1000)
  double radius_min_m = 0.4;        ///< smallest patch radius (m)
  double radius_max_m = 1.0;        ///< largest patch radius (m)
  double slip = 0.6;                ///< slip factor inside a patch (0 firm .. 1 no traction)
  double edge_m = 0.15;             ///< width of the smooth transition at the rim (m)
  double background_slip = 0.0;     ///< slip factor of the ground outside the patches (0 firm .. 1)
};

/// Ground albedo texture: multi-scale gradient noise from coarse_scale_m down to finest_scale_m,
/// so stereo finds texture at the scale the cameras resolve.
struct TextureConfig {
  double base_albedo = 0.25;        ///< mean albedo (0..1)
  double contrast = 0.08;           ///< standard deviation of the albedo before clamping (0..1)
  double coarse_scale_m = 0.64;     ///< wavelength of the coarsest texture octave (m)
  double finest_scale_m = 0.005;    ///< wavelength of the finest texture octave (m)
  double persistence = 0.8;         ///< amplitude ratio of successive octaves (0..1]
};

/// Optional sun, for shading by the renderer.
struct SunConfig {
  bool enabled = true;              ///< false: no sun (ambient only)
  double azimuth_deg = 135.0;       ///< counter-clockwise from world +x (like heading), degrees
  double elevation_deg = 45.0;      ///< above the horizon, degrees (0, 90]
};

/// One object standing on the ground (sim/target_models.hpp): its body frame (REP 103, origin on
/// the ground under its centre) is placed at (x, y) of the map, turned by yaw, its origin at the
/// ground height there minus sink_m (so wheels and petals settle into the relief).
struct ObjectPlacement {
  std::string model;                ///< "science_rover" or "lander"
  double x_m = 0.0;                 ///< map x of the object's origin (m)
  double y_m = 0.0;                 ///< map y (m)
  double yaw_deg = 0.0;             ///< heading of the object's x axis, CCW from map +x (deg)
  double sink_m = 0.01;             ///< how far the object sits into the ground (m, >= 0)
  int line = 0;                     ///< line in the world file (messages)
};

/// A named rover start pose in the map (drive-rover --start NAME). The world frame of a dataset
/// is fixed at the start pose (design.md), so ground truth is expressed relative to it.
struct StartPose {
  std::string name;
  double x_m = 0.0;                 ///< map x of the rover's body origin (m)
  double y_m = 0.0;                 ///< map y (m)
  double yaw_deg = 0.0;             ///< heading, CCW from map +x (deg)
};

struct WorldConfig {
  std::uint64_t seed = 1;           ///< every random choice of the world derives from this
  TerrainNoiseConfig terrain;
  RockConfig rocks;
  SoilConfig soil;
  TextureConfig texture;
  SunConfig sun;
  std::vector<ObjectPlacement> objects;  ///< nothing by default
  std::vector<StartPose> starts;         ///< named starts besides "origin"

  /// The start called `name` ("origin" is 0, 0, 0 unless the file redefines it); InputError
  /// listing the known names when there is none.
  StartPose start(const std::string& name) const;

  /// The largest start or planned heading magnitude accepted (deg): a finite yaw beyond it is a
  /// typo, and yaw_deg * pi overflows to inf (then NaN poses) near 1e308.
  static constexpr double kMaxYawDeg = 360.0;

  /// Half the side of the safe area (m): the map less 1 m at each edge, so the rover and what
  /// its cameras see are on the terrain. Starts must lie inside it, and drive-rover refuses a
  /// plan whose dead-reckoned path leaves it.
  double safe_half_extent_m() const { return 0.5 * terrain.size_m - 1.0; }
  /// Whether (x, y) of the map lies strictly inside the safe area (NaN does not).
  bool inside_safe_area(double x_m, double y_m) const;

  /// Whether a start pose lies within the safe area, with a finite heading in
  /// [-kMaxYawDeg, kMaxYawDeg]. Named starts must (check()); drive-rover --start x,y,yaw must
  /// too (check_start).
  bool inside_start_area(const StartPose& start) const;
  /// InputError (no file: the caller adds it) saying where the map is, or what is wrong with the
  /// heading, when !inside_start_area.
  void check_start(const StartPose& start) const;

  /// Throws InputError naming the key ("rocks.max_diameter_m ...") for a bad or non-finite value.
  void check() const;
};

/// Reads a world YAML file (layout above), then check()s it. Throws InputError with the file (and
/// the line for syntax errors, wrong types and unknown keys).
WorldConfig read_world_config(const std::string& path);
/// Same, from YAML text; `name` is used in messages.
WorldConfig parse_world_config(const std::string& yaml_text, const std::string& name);

}  // namespace roverkit::sim
