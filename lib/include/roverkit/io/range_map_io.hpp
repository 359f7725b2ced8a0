#pragma once
/// @file Range maps on disk: PCD (binary by default, fields x y z [intensity] [sigma]) and PLY,
/// through PCL's io (kept out of this header) for binary data; ascii bodies are parsed here,
/// strictly. Non-finite points are dropped on reading (with a log line) and never written.

#include <string>

#include "roverkit/core/range_map.hpp"

namespace roverkit::io {

enum class CloudFormat { kPcdBinary, kPcdAscii, kPly };

/// Reads a PCD or PLY file (PLY when it starts with the "ply" magic or, having none, is named
/// `.ply`; PCD otherwise); `-` reads standard input. Needs float x, y, z fields; takes
/// `intensity` and `sigma` when present. Throws InputError for a missing, empty, truncated or
/// corrupt file: ascii tokens that are not numbers of their field's type, rows of the wrong
/// width, more or fewer rows than the header's count (file:line), binary data longer or shorter
/// than the header says (PCL's zero padding after binary PCD data excepted), a field given
/// twice, or a finite point whose sigma (a 1-sigma range uncertainty) is negative or not finite.
/// A sigma of 0 is read as it is (registration then ignores the map's sigma). The sensor's pose
/// (RangeMap::T_map_sensor) comes from PCD's VIEWPOINT or PLY's camera element (ply_camera.hpp);
/// identity without one.
RangeMap read_range_map(const std::string& path_or_dash);
/// Writes atomically (or to standard output for `-`). PCD, binary or ascii, is written by
/// roverkit, to a file or to standard output alike: exactly PCL's header and the records (no
/// zero padding, which PCL's binary writer leaves; ascii values in shortest round-trip digits),
/// what PCL's reader expects. The sensor's pose goes into every format: PCD's VIEWPOINT
/// exactly, PLY's camera element (PCL's writer) in single precision.
void write_range_map(const RangeMap& map, const std::string& path_or_dash,
                     CloudFormat format = CloudFormat::kPcdBinary);
/// Parses "pcd", "pcd-ascii", "ply" (UsageError otherwise).
CloudFormat parse_cloud_format(const std::string& name);

}  // namespace roverkit::io
