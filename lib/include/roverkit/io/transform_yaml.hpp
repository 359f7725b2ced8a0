#pragma once
/// @file The transform / pose YAML of design.md: `T_<to>_<from>` as 16 row-major numbers,
/// optional `covariance` (6x6 row-major, order x y z roll pitch yaw), and diagnostics.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "roverkit/core/pose.hpp"

namespace roverkit::io {

struct TransformRecord {
  std::string to_frame;    ///< "fixed" in T_fixed_moving
  std::string from_frame;  ///< "moving"
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::optional<Matrix6d> covariance;
  /// Diagnostics in order, as YAML scalars already formatted ("0.0012", "true", "42").
  std::vector<std::pair<std::string, std::string>> diagnostics;
};

/// Reads the record; the file must hold exactly one `T_<to>_<from>` key. The 4x4 must be rigid
/// (rotation within 1e-6 of orthonormal after reading, last row 0 0 0 1); the covariance
/// symmetric with a non-negative diagonal. Throws InputError with file:line.
TransformRecord read_transform_yaml(const std::string& path_or_dash);
TransformRecord read_transform_yaml_string(const std::string& text, const std::string& name);
/// Writes the record (atomically, or to standard output for `-`).
void write_transform_yaml(const TransformRecord& record, const std::string& path_or_dash);
std::string transform_yaml_string(const TransformRecord& record);

}  // namespace roverkit::io
