#pragma once
/// @file The ground of the simulated world (issue 3): a height map from fractal gradient noise
/// plus rocks, soft-soil patches, and a procedural albedo texture, all built deterministically
/// from a WorldConfig. World frame, z up, metres; the map square is [-size/2, size/2]^2.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "roverkit/sim/ground_model.hpp"
#include "roverkit/sim/world_config.hpp"

namespace roverkit::sim {

/// A rock: a smooth dome h (1 - (r/R)^2)^1.5, R = diameter/2, on top of the relief.
struct Rock {
  double x_m = 0.0;           ///< centre, world x (m)
  double y_m = 0.0;           ///< centre, world y (m)
  double diameter_m = 0.0;    ///< footprint diameter (m)
  double height_m = 0.0;      ///< peak height above the relief (m)
};

/// A soft-soil disc.
struct SoilPatch {
  double x_m = 0.0;           ///< centre, world x (m)
  double y_m = 0.0;           ///< centre, world y (m)
  double radius_m = 0.0;      ///< radius where the slip has fallen to half (m)
  double slip = 0.0;          ///< slip factor inside (0..1)
};

/// Seeded 2-D gradient (Perlin) noise with a permutation from std::mt19937_64; values in about
/// [-1, 1], zero at integer lattice points, period 256.
class GradientNoise {
 public:
  explicit GradientNoise(std::uint64_t seed);
  double operator()(double x, double y) const;

 private:
  std::uint8_t perm_[512];
};

namespace detail {
/// One octave of a fractal: world metres -> noise lattice units (rotation divided by the
/// wavelength, then an offset), so the lattices of successive octaves do not line up.
struct NoiseOctave {
  double c = 1.0, s = 0.0;    ///< cos, sin of the lattice rotation over the wavelength (1/m)
  double ox = 0.0, oy = 0.0;  ///< lattice offset (lattice units)
  double amplitude = 1.0;
};
/// Sum over the octaves of amplitude * noise(lattice point).
double fractal(const GradientNoise& n, const std::vector<NoiseOctave>& octaves, double x_m, double y_m);
}  // namespace detail

class Terrain : public GroundModel {
 public:
  /// Builds the world (checks the config first). Same config, same seed -> bit-identical heights,
  /// rocks, patches and albedo.
  explicit Terrain(const WorldConfig& config);

  /// Ground height (m) at world (x, y): bilinear in the grid, clamped at the map border.
  double height(double x_m, double y_m) const override;
  /// Upward unit normal from central differences of height() one grid step apart.
  Eigen::Vector3d normal(double x_m, double y_m) const;
  /// Albedo in [0, 1]: multi-scale procedural texture (detail below the grid spacing, down to
  /// texture.finest_scale_m), offset by rocks.albedo_delta on rocks.
  double albedo(double x_m, double y_m) const;
  /// The same texture band-limited to a pixel footprint (m): octaves whose wavelength is under
  /// 1.5 footprints are left out, those between 1.5 and 3 fade in, as a lens and a pixel's area
  /// would average them; footprint 0 is albedo(x, y). Keeps far ground from aliasing into noise
  /// that differs between the two cameras.
  double albedo(double x_m, double y_m, double footprint_m) const;
  /// Slip factor: 0 on firm ground, the patch's slip inside a patch, a smooth rim of width edge_m
  /// (the largest over overlapping patches).
  double soil_slip(double x_m, double y_m) const override;

  /// First intersection of the ray origin + t dir (dir a unit vector, world frame) with the
  /// ground within the map square, for t in [0, max_range_m]. Returns false on a miss (the ray
  /// leaves the square, points at the sky or runs out of range). An origin below the ground hits
  /// at t = 0. Exact within each grid cell (the root of the bilinear patch), found by a
  /// max-height mip pyramid traversal.
  bool intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
                 double& t_m) const;

  const std::vector<Rock>& rocks() const { return rocks_; }
  const std::vector<SoilPatch>& soil_patches() const { return patches_; }
  /// Unit vector from the ground towards the sun (world frame), or none when sun.enabled is false.
  std::optional<Eigen::Vector3d> sun_direction() const { return sun_dir_; }
  const WorldConfig& config() const { return config_; }

  /// Grid: nodes_per_side()^2 heights (m), row-major with x fastest; node (i, j) is at
  /// x = -size/2 + i * resolution, y = -size/2 + j * resolution.
  int nodes_per_side() const { return n_nodes_; }
  double resolution_m() const { return res_m_; }
  double size_m() const { return size_m_; }
  const std::vector<float>& heights_m() const { return h_; }
  float node_height(int i, int j) const {
    return h_[static_cast<std::size_t>(j) * static_cast<std::size_t>(n_nodes_) +
              static_cast<std::size_t>(i)];
  }
  double min_height_m() const { return h_min_; }
  double max_height_m() const { return h_max_; }

 private:
  void build_relief();
  void place_rocks();
  void place_patches();
  void build_mip();
  double texture_noise(double x_m, double y_m, double footprint_m = 0.0) const;
  bool hit_cell(int ci, int cj, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t0,
                double t1, double& t_m) const;

  WorldConfig config_;
  double size_m_ = 0.0;
  double half_m_ = 0.0;
  double res_m_ = 0.0;
  int n_cells_ = 0;               // cells per side
  int n_nodes_ = 0;               // n_cells_ + 1
  std::vector<float> h_;          // node heights (m)
  double h_min_ = 0.0, h_max_ = 0.0;
  // mip_[k][cj * side_k + ci]: max height (m) over level-k cell (2^k x 2^k grid cells).
  std::vector<std::vector<float>> mip_;
  std::vector<int> mip_side_;
  std::vector<Rock> rocks_;
  std::vector<SoilPatch> patches_;
  // Rocks per bin (bin_m_ square bins over the map), for albedo look-ups.
  double bin_m_ = 0.25;
  int bins_per_side_ = 0;
  std::vector<std::vector<std::uint32_t>> rock_bins_;
  GradientNoise texture_noise_;
  std::vector<detail::NoiseOctave> texture_octaves_;
  std::vector<double> texture_wavelengths_m_;  // per octave, coarse to fine
  double texture_scale_ = 1.0;  // makes the octave sum unit-variance
  std::optional<Eigen::Vector3d> sun_dir_;
};

}  // namespace roverkit::sim
