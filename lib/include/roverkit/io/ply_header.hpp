#pragma once
/// @file A strict parser of PLY headers. range_map_io checks every PLY header with it before
/// PCL's PLYReader sees the file: PCL 1.13 asserts (aborts the process) on some malformed files,
/// e.g. a list property in the vertex element.

#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace roverkit::io {

struct PlyProperty {
  std::string name;
  std::string type;        ///< scalar type (char, uchar, short, ..., float, double, int8 ... float64)
  bool is_list = false;
  std::string count_type;  ///< list properties: the type of the element count
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  std::string format;  ///< ascii, binary_little_endian or binary_big_endian
  std::vector<PlyElement> elements;
  std::uint64_t header_bytes = 0;  ///< offset of the first data byte
};

/// Parses the header from the start of `in` (through end_header). Throws InputError naming the
/// line for unknown keywords or types, a missing vertex element, a vertex element without float
/// x, y, z or with a list property, counts over 1e9, or a missing end_header.
PlyHeader parse_ply_header(std::istream& in, const std::string& file);
/// Checks that a binary file of `file_bytes` can hold the elements before the first one with a
/// list property (their size is fixed). Throws InputError ("truncated").
void check_ply_size(const PlyHeader& header, std::uint64_t file_bytes, const std::string& file);

}  // namespace roverkit::io
