#pragma once
/// @file How the simulated cameras turn the world into 8-bit images (sim/stereo_renderer.hpp).
/// The one source of these defaults; a simulated rover's `sim: cameras:` block may override them.

namespace roverkit::sim {

struct RenderOptions {
  double max_range_m = 25.0;        ///< rays that hit nothing within this see the sky (m)
  double ambient = 0.35;            ///< diffuse sky light on any surface, fraction of full sun
  double sun_strength = 0.65;       ///< direct sun on a surface facing it, times cos(incidence)
  bool shadows = true;              ///< cast shadow rays towards the sun
  double exposure = 2.2;            ///< radiance (albedo x light) that maps to full scale 255 DN is 1/exposure
  double sky_level = 0.70;          ///< brightness of the sky, fraction of full scale
  double noise_std_dn = 1.5;        ///< Gaussian read noise per pixel, DN (8-bit), seeded per frame
  double left_gain = 1.0;           ///< left camera response gain
  double right_gain = 1.03;         ///< right camera gain: real pairs never match exactly
  double right_offset_dn = 2.0;     ///< right camera black-level offset, DN

  /// Throws InputError naming the key for a value out of range or non-finite.
  void check() const;
};

}  // namespace roverkit::sim
