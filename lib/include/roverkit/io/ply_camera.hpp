#pragma once
/// @file The sensor's pose in a PLY file: the `camera` element that PCL's PLYWriter writes with
/// use_camera (view_px view_py view_pz, then x_axis*, y_axis*, z_axis*), PLY's counterpart of
/// PCD's VIEWPOINT. PCL 1.13's PLYReader does not return it (PLYReader::read copies its
/// arguments into the element instead), so range_map_io reads it here.
///
/// Layout (PCL's): view_p* is the sensor's origin in the points' frame; x_axis*, y_axis* and
/// z_axis* are the ROWS of R, the rotation that takes sensor directions into that frame
/// (RangeMap::T_map_sensor's linear part), although the names suggest its columns.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <istream>
#include <string>

#include "roverkit/io/ply_header.hpp"

namespace roverkit::io {

/// The camera element's values a pose needs, in the order view_px ... z_axisz.
inline constexpr int kPlyCameraValues = 12;
using PlyCameraValues = std::array<double, kPlyCameraValues>;

/// Slot 0-11 of a camera property in PlyCameraValues; -1 for the others (focal, k1, ...).
int ply_camera_slot(const std::string& property);

/// The header's element that holds a sensor pose: named `camera`, with one item and all twelve
/// values as scalar properties; nullptr when there is none (the map then has no sensor pose).
const PlyElement* ply_pose_camera(const PlyHeader& header);

/// The pose T_map_sensor from the values of `camera` (ply_pose_camera's element). Values of
/// float properties are taken as their shortest decimal (0.22f as 0.22). All twelve zero is an
/// element left unset: identity. Non-finite values, or axes further than 1e-3 from a rotation
/// (max |R R^T - I|, or det R < 0), are an InputError naming `file`; axes within it are made
/// exactly orthonormal.
Eigen::Isometry3d pose_from_ply_camera(const PlyElement& camera, PlyCameraValues values,
                                       const std::string& file);

/// The camera values of a binary PLY file, whose camera element starts at byte `offset` of
/// `in`. InputError when the file ends inside it.
PlyCameraValues read_binary_ply_camera(std::istream& in, const PlyHeader& header,
                                       const PlyElement& camera, std::uint64_t offset,
                                       const std::string& file);

}  // namespace roverkit::io
