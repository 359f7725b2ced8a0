#include "roverkit/sim/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "roverkit/core/error.hpp"
#include "roverkit/sim/seeded_random.hpp"

// Determinism: every random number comes from std::mt19937_64, whose output sequence the C++
// standard fixes, turned into doubles by our own uniform01() below (no std::*_distribution,
// whose algorithms are implementation-defined), so a seed gives bit-identical worlds for a given
// build; across platforms only libm's last-bit differences in pow/cos/sin could show (we target
// libstdc++/glibc, never -ffast-math). Each part of the world draws from its own stream (stream_seed), so changing,
// say, the rock density leaves the relief and the texture unchanged.
//
// Speed of intersect(): the max-height mip pyramid skips empty space in O(log n) levels, and the
// grid cell the ray finally meets is solved exactly (the bilinear patch along a line is a
// quadratic in t). Measured on the default pit.yaml world (12 m at 1 cm; builds in ~0.2 s), from
// 0.5 m above the ground with a 10 m range, one core of the 2-core dev VM, Release (-O2):
// 2.8e6 rays/s at 10-60 deg below the horizon (mean hit 1.1 m), 1.3e6 rays/s for grazing rays at
// 2-10 deg (mean hit 4.5 m, a third leave the map); albedo() ~7e6-1e7 calls/s. 640x480x2 at 2
// pairs/s needs 1.2e6 rays/s, so one core suffices and rows can be split over threads.

namespace roverkit::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;


/// Independent seed for one part of the world.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  return splitmix64(splitmix64(seed) ^ (stream * 0xD1B54A32D192ED03ULL));
}
enum Stream : std::uint64_t { kRelief = 1, kRocks = 2, kSoil = 3, kTexture = 4 };


double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
double lerp(double a, double b, double t) { return a + t * (b - a); }
double smoothstep01(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

std::vector<detail::NoiseOctave> make_octaves(std::mt19937_64& rng, int count, double coarse_wavelength_m,
                                 double persistence) {
  std::vector<detail::NoiseOctave> octaves;
  double wavelength_m = coarse_wavelength_m;
  double amplitude = 1.0;
  for (int k = 0; k < count; ++k) {
    const double angle = uniform(rng, 0.0, 2.0 * kPi);
    detail::NoiseOctave o;
    o.c = std::cos(angle) / wavelength_m;
    o.s = std::sin(angle) / wavelength_m;
    o.ox = uniform(rng, 0.0, 256.0);
    o.oy = uniform(rng, 0.0, 256.0);
    o.amplitude = amplitude;
    octaves.push_back(o);
    wavelength_m *= 0.5;
    amplitude *= persistence;
  }
  return octaves;
}

}  // namespace

double detail::fractal(const GradientNoise& n, const std::vector<NoiseOctave>& octaves, double x_m,
                       double y_m) {
  double sum = 0.0;
  for (const NoiseOctave& o : octaves) sum += o.amplitude * n(o.c * x_m - o.s * y_m + o.ox, o.s * x_m + o.c * y_m + o.oy);
  return sum;
}

// ---------------------------------------------------------------------------------------------

GradientNoise::GradientNoise(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 256; ++i) perm_[i] = static_cast<std::uint8_t>(i);
  for (int i = 255; i > 0; --i) {  // Fisher-Yates with our own (portable) index draw
    const auto j = static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1));
    std::swap(perm_[i], perm_[j]);
  }
  for (int i = 0; i < 256; ++i) perm_[256 + i] = perm_[i];
}

double GradientNoise::operator()(double x, double y) const {
  const double fx0 = std::floor(x), fy0 = std::floor(y);
  const double fx = x - fx0, fy = y - fy0;
  const int X = static_cast<int>(static_cast<std::int64_t>(fx0) & 255);
  const int Y = static_cast<int>(static_cast<std::int64_t>(fy0) & 255);
  // 8 gradients: axes and diagonals (diagonals unit length).
  constexpr double kD = 0.70710678118654752;
  static constexpr double kGx[8] = {1.0, -1.0, 0.0, 0.0, kD, -kD, kD, -kD};
  static constexpr double kGy[8] = {0.0, 0.0, 1.0, -1.0, kD, kD, -kD, -kD};
  auto grad = [&](int ix, int iy, double dx, double dy) {
    const int h = perm_[perm_[ix] + iy] & 7;
    return kGx[h] * dx + kGy[h] * dy;
  };
  const double n00 = grad(X, Y, fx, fy);
  const double n10 = grad(X + 1, Y, fx - 1.0, fy);
  const double n01 = grad(X, Y + 1, fx, fy - 1.0);
  const double n11 = grad(X + 1, Y + 1, fx - 1.0, fy - 1.0);
  const double u = fade(fx), v = fade(fy);
  // Perlin 2-D peaks at about +-0.7; scale to about [-1, 1].
  return 1.4142135623730951 * lerp(lerp(n00, n10, u), lerp(n01, n11, u), v);
}

// ---------------------------------------------------------------------------------------------

Terrain::Terrain(const WorldConfig& config)
    : config_(config), texture_noise_(stream_seed(config.seed, kTexture)) {
  config_.check();
  size_m_ = config_.terrain.size_m;
  half_m_ = 0.5 * size_m_;
  n_cells_ = std::max(2, static_cast<int>(std::lround(size_m_ / config_.terrain.resolution_m)));
  n_nodes_ = n_cells_ + 1;
  res_m_ = size_m_ / n_cells_;  // the square is covered exactly

  build_relief();
  place_rocks();
  place_patches();
  build_mip();

  // Texture: octaves from coarse_scale_m down to (not below) finest_scale_m.
  const TextureConfig& tx = config_.texture;
  std::mt19937_64 rng(splitmix64(stream_seed(config_.seed, kTexture)));
  const int n_oct = 1 + static_cast<int>(std::floor(std::log2(tx.coarse_scale_m / tx.finest_scale_m) + 1e-9));
  texture_octaves_ = make_octaves(rng, n_oct, tx.coarse_scale_m, tx.persistence);
  for (const detail::NoiseOctave& o : texture_octaves_) {
    texture_wavelengths_m_.push_back(1.0 / std::hypot(o.c, o.s));
  }
  // Unit variance: the octave sum's standard deviation over 4096 random points.
  texture_scale_ = 1.0;
  double sum = 0.0, sum2 = 0.0;
  constexpr int kSamples = 4096;
  for (int i = 0; i < kSamples; ++i) {
    const double v = texture_noise(uniform(rng, -half_m_, half_m_), uniform(rng, -half_m_, half_m_));
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / kSamples;
  const double sd = std::sqrt(std::max(0.0, sum2 / kSamples - mean * mean));
  texture_scale_ = sd > 1e-12 ? 1.0 / sd : 1.0;

  if (config_.sun.enabled) {
    const double az = config_.sun.azimuth_deg * kPi / 180.0;
    const double el = config_.sun.elevation_deg * kPi / 180.0;
    sun_dir_ = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  }
}

void Terrain::build_relief() {
  const TerrainNoiseConfig& tc = config_.terrain;
  const GradientNoise noise(stream_seed(config_.seed, kRelief));
  std::mt19937_64 rng(splitmix64(stream_seed(config_.seed, kRelief)));
  const std::vector<detail::NoiseOctave> octaves = make_octaves(rng, tc.octaves, tc.base_wavelength_m, tc.persistence);

  const auto n = static_cast<std::size_t>(n_nodes_);
  std::vector<double> relief(n * n);
  double sum = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const double y = -half_m_ + static_cast<double>(j) * res_m_;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = -half_m_ + static_cast<double>(i) * res_m_;
      const double v = detail::fractal(noise, octaves, x, y);
      relief[j * n + i] = v;
      sum += v;
    }
  }
  const double mean = sum / static_cast<double>(relief.size());
  double ss = 0.0;
  for (double v : relief) ss += (v - mean) * (v - mean);
  const double rms = std::sqrt(ss / static_cast<double>(relief.size()));
  const double scale = (tc.rms_height_m > 0.0 && rms > 1e-12) ? tc.rms_height_m / rms : 0.0;
  // The relief is 0 at the origin (the start pose stands on z = 0).
  const double at_origin = (detail::fractal(noise, octaves, 0.0, 0.0) - mean) * scale;

  h_.assign(n * n, 0.0f);
  for (std::size_t j = 0; j < n; ++j) {
    const double y = -half_m_ + static_cast<double>(j) * res_m_;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = -half_m_ + static_cast<double>(i) * res_m_;
      const double z = (relief[j * n + i] - mean) * scale - at_origin + tc.slope_dzdx * x + tc.slope_dzdy * y;
      h_[j * n + i] = static_cast<float>(z);
    }
  }
}

void Terrain::place_rocks() {
  const RockConfig& rc = config_.rocks;
  std::mt19937_64 rng(stream_seed(config_.seed, kRocks));
  const auto count = static_cast<std::size_t>(std::llround(rc.density_per_m2 * size_m_ * size_m_));
  // Truncated power law by inversion: N(>D) ~ D^-b - Dmax^-b on [Dmin, Dmax].
  const double b = rc.sfd_exponent;
  const double p_min = std::pow(rc.min_diameter_m, -b), p_max = std::pow(rc.max_diameter_m, -b);
  rocks_.clear();
  rocks_.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    Rock r;
    r.diameter_m = std::pow(p_min - uniform01(rng) * (p_min - p_max), -1.0 / b);
    r.diameter_m = std::clamp(r.diameter_m, rc.min_diameter_m, rc.max_diameter_m);
    r.height_m = rc.height_ratio * r.diameter_m;
    const double radius_m = 0.5 * r.diameter_m;
    bool placed = false;
    for (int attempt = 0; attempt < 1000 && !placed; ++attempt) {
      r.x_m = uniform(rng, -half_m_ + radius_m, half_m_ - radius_m);
      r.y_m = uniform(rng, -half_m_ + radius_m, half_m_ - radius_m);
      placed = std::hypot(r.x_m, r.y_m) >= rc.clear_radius_m + radius_m;
    }
    if (placed) rocks_.push_back(r);
  }

  // Stamp the domes h (1 - (r/R)^2)^1.5 into a layer (max where rocks overlap), then add it.
  const auto n = static_cast<std::size_t>(n_nodes_);
  std::vector<float> layer(n * n, 0.0f);
  for (const Rock& r : rocks_) {
    const double radius_m = 0.5 * r.diameter_m;
    const int i0 = std::max(0, static_cast<int>(std::ceil((r.x_m - radius_m + half_m_) / res_m_)));
    const int i1 = std::min(n_cells_, static_cast<int>(std::floor((r.x_m + radius_m + half_m_) / res_m_)));
    const int j0 = std::max(0, static_cast<int>(std::ceil((r.y_m - radius_m + half_m_) / res_m_)));
    const int j1 = std::min(n_cells_, static_cast<int>(std::floor((r.y_m + radius_m + half_m_) / res_m_)));
    for (int j = j0; j <= j1; ++j) {
      const double dy = -half_m_ + j * res_m_ - r.y_m;
      for (int i = i0; i <= i1; ++i) {
        const double dx = -half_m_ + i * res_m_ - r.x_m;
        const double q = 1.0 - (dx * dx + dy * dy) / (radius_m * radius_m);
        if (q <= 0.0) continue;
        const auto z = static_cast<float>(r.height_m * q * std::sqrt(q));
        float& cell = layer[static_cast<std::size_t>(j) * n + static_cast<std::size_t>(i)];
        cell = std::max(cell, z);
      }
    }
  }
  for (std::size_t k = 0; k < h_.size(); ++k) h_[k] += layer[k];

  // Bins for albedo look-ups.
  bins_per_side_ = std::max(1, static_cast<int>(std::ceil(size_m_ / bin_m_)));
  rock_bins_.assign(static_cast<std::size_t>(bins_per_side_) * static_cast<std::size_t>(bins_per_side_), {});
  for (std::size_t k = 0; k < rocks_.size(); ++k) {
    const Rock& r = rocks_[k];
    const double radius_m = 0.5 * r.diameter_m;
    const auto bin = [&](double v) {
      return std::clamp(static_cast<int>(std::floor((v + half_m_) / bin_m_)), 0, bins_per_side_ - 1);
    };
    for (int bj = bin(r.y_m - radius_m); bj <= bin(r.y_m + radius_m); ++bj)
      for (int bi = bin(r.x_m - radius_m); bi <= bin(r.x_m + radius_m); ++bi)
        rock_bins_[static_cast<std::size_t>(bj * bins_per_side_ + bi)].push_back(static_cast<std::uint32_t>(k));
  }
}

void Terrain::place_patches() {
  const SoilConfig& sc = config_.soil;
  std::mt19937_64 rng(stream_seed(config_.seed, kSoil));
  patches_.clear();
  for (int k = 0; k < sc.patches; ++k) {
    SoilPatch p;
    p.radius_m = uniform(rng, sc.radius_min_m, sc.radius_max_m);
    p.x_m = uniform(rng, -half_m_ + p.radius_m, half_m_ - p.radius_m);
    p.y_m = uniform(rng, -half_m_ + p.radius_m, half_m_ - p.radius_m);
    p.slip = sc.slip;
    patches_.push_back(p);
  }
}

void Terrain::build_mip() {
  mip_.clear();
  mip_side_.clear();
  // Level 0: the max of each cell's 4 corners bounds its bilinear patch.
  int side = n_cells_;
  std::vector<float> level(static_cast<std::size_t>(side) * static_cast<std::size_t>(side));
  for (int cj = 0; cj < side; ++cj)
    for (int ci = 0; ci < side; ++ci)
      level[static_cast<std::size_t>(cj * side + ci)] =
          std::max({node_height(ci, cj), node_height(ci + 1, cj), node_height(ci, cj + 1),
                    node_height(ci + 1, cj + 1)});
  mip_.push_back(std::move(level));
  mip_side_.push_back(side);
  while (side > 1) {
    const int next = (side + 1) / 2;
    const std::vector<float>& prev = mip_.back();
    std::vector<float> up(static_cast<std::size_t>(next) * static_cast<std::size_t>(next),
                          -std::numeric_limits<float>::infinity());
    for (int cj = 0; cj < side; ++cj)
      for (int ci = 0; ci < side; ++ci) {
        float& m = up[static_cast<std::size_t>((cj / 2) * next + ci / 2)];
        m = std::max(m, prev[static_cast<std::size_t>(cj * side + ci)]);
      }
    mip_.push_back(std::move(up));
    mip_side_.push_back(next);
    side = next;
  }
  const auto [lo, hi] = std::minmax_element(h_.begin(), h_.end());
  h_min_ = static_cast<double>(*lo);
  h_max_ = static_cast<double>(*hi);
}

// ---------------------------------------------------------------------------------------------

double Terrain::height(double x_m, double y_m) const {
  const double gx = std::clamp((x_m + half_m_) / res_m_, 0.0, static_cast<double>(n_cells_));
  const double gy = std::clamp((y_m + half_m_) / res_m_, 0.0, static_cast<double>(n_cells_));
  // NaN coordinates fall through clamp unchanged; treat them as the map centre rather than UB.
  const int i = std::isnan(gx) ? n_cells_ / 2 : std::min(static_cast<int>(gx), n_cells_ - 1);
  const int j = std::isnan(gy) ? n_cells_ / 2 : std::min(static_cast<int>(gy), n_cells_ - 1);
  const double u = std::isnan(gx) ? 0.0 : gx - i, v = std::isnan(gy) ? 0.0 : gy - j;
  const double h00 = static_cast<double>(node_height(i, j));
  const double h10 = static_cast<double>(node_height(i + 1, j));
  const double h01 = static_cast<double>(node_height(i, j + 1));
  const double h11 = static_cast<double>(node_height(i + 1, j + 1));
  return (1.0 - v) * ((1.0 - u) * h00 + u * h10) + v * ((1.0 - u) * h01 + u * h11);
}

Eigen::Vector3d Terrain::normal(double x_m, double y_m) const {
  const double e = res_m_;
  const double dhdx = (height(x_m + e, y_m) - height(x_m - e, y_m)) / (2.0 * e);
  const double dhdy = (height(x_m, y_m + e) - height(x_m, y_m - e)) / (2.0 * e);
  return Eigen::Vector3d(-dhdx, -dhdy, 1.0).normalized();
}

double Terrain::texture_noise(double x_m, double y_m, double footprint_m) const {
  if (!(footprint_m > 0.0)) {
    return detail::fractal(texture_noise_, texture_octaves_, x_m, y_m) * texture_scale_;
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < texture_octaves_.size(); ++k) {
    const double ratio = texture_wavelengths_m_[k] / footprint_m;
    if (ratio <= 1.5) break;  // octaves go coarse to fine: the rest are finer still
    const double w = ratio >= 3.0 ? 1.0 : (ratio - 1.5) / 1.5;
    const detail::NoiseOctave& o = texture_octaves_[k];
    sum += w * o.amplitude * texture_noise_(o.c * x_m - o.s * y_m + o.ox, o.s * x_m + o.c * y_m + o.oy);
  }
  return sum * texture_scale_;
}

double Terrain::albedo(double x_m, double y_m) const { return albedo(x_m, y_m, 0.0); }

double Terrain::albedo(double x_m, double y_m, double footprint_m) const {
  const TextureConfig& tx = config_.texture;
  double a = tx.base_albedo + tx.contrast * texture_noise(x_m, y_m, footprint_m);
  const double bx = std::floor((x_m + half_m_) / bin_m_), by = std::floor((y_m + half_m_) / bin_m_);
  if (bx >= 0.0 && by >= 0.0 && bx < bins_per_side_ && by < bins_per_side_) {
    double on_rock = 0.0;  // 1 well inside a rock, fading to 0 at its rim
    for (std::uint32_t k : rock_bins_[static_cast<std::size_t>(static_cast<int>(by) * bins_per_side_ + static_cast<int>(bx))]) {
      const Rock& r = rocks_[k];
      const double radius_m = 0.5 * r.diameter_m;
      const double q = 1.0 - ((x_m - r.x_m) * (x_m - r.x_m) + (y_m - r.y_m) * (y_m - r.y_m)) / (radius_m * radius_m);
      if (q > 0.0) on_rock = std::max(on_rock, smoothstep01(4.0 * q));
    }
    a += config_.rocks.albedo_delta * on_rock;
  }
  return std::clamp(a, 0.0, 1.0);
}

double Terrain::soil_slip(double x_m, double y_m) const {
  const double edge_m = config_.soil.edge_m;
  double slip = config_.soil.background_slip;
  for (const SoilPatch& p : patches_) {
    const double r = std::hypot(x_m - p.x_m, y_m - p.y_m);
    const double w = edge_m > 0.0 ? 1.0 - smoothstep01((r - (p.radius_m - 0.5 * edge_m)) / edge_m)
                                  : (r <= p.radius_m ? 1.0 : 0.0);
    slip = std::max(slip, p.slip * w);
  }
  return slip;
}

// ---------------------------------------------------------------------------------------------

bool Terrain::hit_cell(int ci, int cj, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                       double t0, double t1, double& t_m) const {
  // Height along the ray inside the cell: h(u, v) = a + b u + c v + e u v, u and v linear in t,
  // so f(s) = z(t0 + s) - h = A + B s + C s^2 for s in [0, L].
  const double a = static_cast<double>(node_height(ci, cj));
  const double b = static_cast<double>(node_height(ci + 1, cj)) - a;
  const double c = static_cast<double>(node_height(ci, cj + 1)) - a;
  const double e = static_cast<double>(node_height(ci + 1, cj + 1)) - a - b - c;
  const double u0 = (o.x() + t0 * d.x() + half_m_) / res_m_ - ci;
  const double v0 = (o.y() + t0 * d.y() + half_m_) / res_m_ - cj;
  const double du = d.x() / res_m_, dv = d.y() / res_m_;
  const double A = o.z() + t0 * d.z() - (a + b * u0 + c * v0 + e * u0 * v0);
  const double B = d.z() - (b * du + c * dv + e * (u0 * dv + v0 * du));
  const double C = -e * du * dv;
  const double L = t1 - t0;
  if (A <= 0.0) {
    t_m = t0;
    return true;
  }
  double s = std::numeric_limits<double>::infinity();
  if (std::abs(C) * L <= 1e-12 * (std::abs(B) + 1e-300)) {
    if (B < 0.0) s = -A / B;
  } else {
    const double disc = B * B - 4.0 * A * C;
    if (disc >= 0.0) {
      const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
      const double r1 = q / C, r2 = q != 0.0 ? A / q : std::numeric_limits<double>::infinity();
      if (r1 >= 0.0) s = std::min(s, r1);
      if (r2 >= 0.0) s = std::min(s, r2);
    }
  }
  if (s <= L) {
    t_m = t0 + s;
    return true;
  }
  if (A + L * (B + C * L) <= 0.0) {  // round-off at the far edge
    t_m = t1;
    return true;
  }
  return false;
}

bool Terrain::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                        double max_range_m, double& t_m) const {
  if (!(max_range_m > 0.0) || !origin.allFinite() || !dir.allFinite()) return false;
  double t0 = 0.0, t1 = max_range_m;
  // Clip to the map square (slabs in x and y).
  for (int axis = 0; axis < 2; ++axis) {
    const double o = origin[axis], d = dir[axis];
    if (d == 0.0) {
      if (o < -half_m_ || o > half_m_) return false;
    } else {
      double ta = (-half_m_ - o) / d, tb = (half_m_ - o) / d;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
  }
  // Clip in z: above h_max there is nothing to hit; below h_min the ray is surely under ground.
  if (dir.z() >= 0.0) {
    if (origin.z() > h_max_) return false;
  } else {
    if (origin.z() > h_max_) t0 = std::max(t0, (h_max_ - origin.z()) / dir.z());
    t1 = std::min(t1, (h_min_ - origin.z()) / dir.z() + 1e-9);
  }
  if (t0 > t1) return false;

  const int top = static_cast<int>(mip_.size()) - 1;
  const double gox = (origin.x() + half_m_) / res_m_, goy = (origin.y() + half_m_) / res_m_;
  const double gdx = dir.x() / res_m_, gdy = dir.y() / res_m_;
  constexpr double kNudge_m = 1e-9;  // looks up the cell just past a boundary
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double t = t0;
  int level = top;
  while (true) {
    const double tn = t + kNudge_m;
    const int i0 = std::clamp(static_cast<int>(std::floor(gox + tn * gdx)), 0, n_cells_ - 1);
    const int j0 = std::clamp(static_cast<int>(std::floor(goy + tn * gdy)), 0, n_cells_ - 1);
    const int ci = i0 >> level, cj = j0 >> level;
    const double x_lo = ci << level, x_hi = std::min((ci + 1) << level, n_cells_);
    const double y_lo = cj << level, y_hi = std::min((cj + 1) << level, n_cells_);
    const double tx = gdx > 0.0 ? (x_hi - gox) / gdx : gdx < 0.0 ? (x_lo - gox) / gdx : kInf;
    const double ty = gdy > 0.0 ? (y_hi - goy) / gdy : gdy < 0.0 ? (y_lo - goy) / gdy : kInf;
    const double t_next = std::max(std::min({tx, ty, t1}), std::min(t + kNudge_m, t1));
    const double z_max = static_cast<double>(
        mip_[static_cast<std::size_t>(level)][static_cast<std::size_t>(cj * mip_side_[static_cast<std::size_t>(level)] + ci)]);
    const double z_low = origin.z() + std::min(t * dir.z(), t_next * dir.z());
    if (z_low <= z_max) {
      if (level > 0) {
        --level;
        continue;
      }
      if (hit_cell(ci, cj, origin, dir, t, t_next, t_m)) return true;
    }
    if (t_next >= t1) return false;
    t = t_next;
    level = std::min(level + 1, top);
  }
}

}  // namespace roverkit::sim
