#pragma once
/// @file A strict parser of PCD v0.7 headers (PCL's format). range_map_io checks every header
/// with it before PCL reads the data, so a corrupt header gets a precise message and never
/// reaches PCL's reader.

#include <Eigen/Geometry>
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace roverkit::io {

struct PcdField {
  std::string name;
  int size = 4;     ///< bytes per element: 1, 2, 4 or 8
  char type = 'F';  ///< 'I' signed, 'U' unsigned, 'F' float
  int count = 1;    ///< elements per point
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0;
  std::uint64_t height = 1;
  std::uint64_t points = 0;
  std::string data;                 ///< "ascii", "binary" or "binary_compressed"
  /// VIEWPOINT tx ty tz qw qx qy qz as the sensor's pose in the points' frame (PCL's meaning,
  /// RangeMap::T_map_sensor), the quaternion normalised. Identity when the header has none.
  Eigen::Isometry3d viewpoint = Eigen::Isometry3d::Identity();
  std::uint64_t header_bytes = 0;   ///< offset of the first data byte
  std::uint64_t header_lines = 0;   ///< lines up to and including DATA (data starts on the next)
  std::uint64_t point_step() const;
};

/// Parses the header from the start of `in` (up to and including the DATA line). Throws
/// InputError naming the line for unknown, repeated, out-of-order (FIELDS, SIZE, TYPE, [COUNT]
/// before POINTS) or missing entries, white-space-only lines, inconsistent counts, a field name
/// given twice (except PCL's padding '_'), fields without x/y/z, or a point count over 1e9.
PcdHeader parse_pcd_header(std::istream& in, const std::string& file);
/// Checks that a file of `file_bytes` can hold the data the header promises (binary: exactly
/// enough bytes; ascii: at least one byte per value). Throws InputError ("truncated").
/// For binary_compressed data, `compressed` and `uncompressed` are the two u32 sizes that
/// follow the header; they must fit the file, match POINTS x point step, and be within LZF's
/// largest expansion of each other.
void check_pcd_size(const PcdHeader& header, std::uint64_t file_bytes, const std::string& file,
                    std::uint32_t compressed = 0, std::uint32_t uncompressed = 0);
/// Binary data must end where the header says: after the points (binary) or the compressed
/// block (binary_compressed, `compressed` bytes), only the zero padding PCL's writer leaves (up
/// to a page, under 64 KiB) may follow. Throws InputError ("longer than its header says")
/// otherwise; reads the tail from `in`. Ascii data is checked row by row by the reader.
void check_pcd_data_end(std::istream& in, const PcdHeader& header, std::uint64_t file_bytes,
                        const std::string& file, std::uint32_t compressed = 0);
/// PCL's reader keeps applying header entries after the DATA line (skipping empty and '#'
/// lines) until a line it does not know. With `in` just after the DATA line, throws InputError
/// when the data begins with such an entry, so PCL and parse_pcd_header agree on the layout.
/// Reads from `in` (callers seek back as needed).
void check_pcd_data_start(std::istream& in, const std::string& file);

}  // namespace roverkit::io
