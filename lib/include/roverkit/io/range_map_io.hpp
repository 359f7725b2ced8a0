#pragma once
/// @file Range maps on disk: PCD (binary by default, fields x y z [intensity] [sigma]) and PLY,
/// through PCL's io (kept out of this header). Non-finite points are dropped on reading (with a
/// log line) and never written.

#include <string>

#include "roverkit/core/range_map.hpp"

namespace roverkit::io {

enum class CloudFormat { kPcdBinary, kPcdAscii, kPly };

/// Reads a PCD or PLY file (chosen by content: "ply" magic, else PCD); `-` reads standard
/// input. Needs float x, y, z fields; takes `intensity` and `sigma` when present.
/// Throws InputError for a missing, truncated or corrupt file.
RangeMap read_range_map(const std::string& path_or_dash);
/// Writes atomically (or to standard output for `-`).
void write_range_map(const RangeMap& map, const std::string& path_or_dash,
                     CloudFormat format = CloudFormat::kPcdBinary);
/// Parses "pcd", "pcd-ascii", "ply" (UsageError otherwise).
CloudFormat parse_cloud_format(const std::string& name);

}  // namespace roverkit::io
