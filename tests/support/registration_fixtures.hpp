#pragma once
// Shared fixtures of the registration tests: the Stanford bunny scans (read once) and a rigid
// motion applied to a range map.

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include "roverkit/core/pose.hpp"
#include "roverkit/core/range_map.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit_test_config.hpp"

namespace roverkit::test {

/// ../shared/data/bunny/ (the Stanford bunny scans and the reference T_bun000_bun045).
inline std::string bunny_dir() { return std::string(ROVERKIT_SHARED_DATA_DIR) + "/bunny/"; }

/// A wavy grid, z = 0.02 sin(20 x) cos(15 y), n x n points at `step` from (0, 0) [m].
inline RangeMap wavy_grid(int n = 40, double step = 0.01) {
  RangeMap m;
  m.points.resize(3, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = i * step, y = j * step;
      m.points.col(i * n + j) =
          Eigen::Vector3f(float(x), float(y), float(0.02 * std::sin(20 * x) * std::cos(15 * y)));
    }
  return m;
}

/// in with its points moved by `offset` and its sensor left where it was (off the sensor's
/// origin, where the minimum-range filter drops a point at (0, 0, 0)).
inline RangeMap shifted_points(const RangeMap& in, const Eigen::Vector3d& offset) {
  RangeMap out = in.transformed(Eigen::Isometry3d(Eigen::Translation3d(offset)));
  out.T_map_sensor = in.T_map_sensor;
  return out;
}

/// bun000.ply / bun045.ply, read once (40,256 / 40,097 finite points).
inline const RangeMap& bun000() {
  static const RangeMap m = io::read_range_map(bunny_dir() + "bun000.ply");
  return m;
}
inline const RangeMap& bun045() {
  static const RangeMap m = io::read_range_map(bunny_dir() + "bun045.ply");
  return m;
}

/// The reference T_bun000_bun045 (bun.conf as a 4x4 text file), its rotation made exactly
/// orthonormal; read once.
inline const Eigen::Isometry3d& T_bun000_bun045() {
  static const Eigen::Isometry3d T = [] {
    std::ifstream in(bunny_dir() + "T_bun000_bun045.txt");
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) in >> M(i / 4, i % 4);
    if (!in) throw std::runtime_error("cannot read " + bunny_dir() + "T_bun000_bun045.txt");
    Eigen::Isometry3d out;
    out.matrix() = M;
    out.linear() = nearest_rotation(M.topLeftCorner<3, 3>());
    return out;
  }();
  return T;
}

}  // namespace roverkit::test
