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
  std::uint64_t header_lines = 0;  ///< lines up to and including end_header
};

/// Bytes of a PLY scalar type (char ... double, int8 ... float64); 0 for an unknown type.
int ply_type_size(const std::string& type);
/// True for PLY's signed integer types.
bool is_signed_ply_type(const std::string& type);
/// The `size`-byte integer at `p` (a binary PLY body's list count or scalar), in big- or
/// little-endian byte order, sign-extended where `is_signed`.
std::int64_t decode_ply_integer(const unsigned char* p, int size, bool is_signed, bool big_endian);

/// An element's start that check_ply_size could not know (ascii, or after a list element read
/// without a body).
inline constexpr std::uint64_t kUnknownOffset = ~std::uint64_t{0};

/// Parses the header from the start of `in` (through end_header). Throws InputError naming the
/// line for unknown keywords or types, a missing vertex element, a vertex element without float
/// x, y, z or with a list property, counts over 1e9, or a missing end_header.
PlyHeader parse_ply_header(std::istream& in, const std::string& file);
/// Checks that a file of `file_bytes` holds the data the header promises. Binary: exactly, so
/// missing bytes are "truncated" and extra bytes "longer than its header says" (InputError);
/// elements with list properties are sized by reading their counts from `body` (the file, any
/// position), or, without it, only the elements before the first such element are checked and
/// only for truncation. Ascii: at least two characters per value (the reader checks the rows).
/// Returns each element's first byte in the file (binary; kUnknownOffset where not known).
std::vector<std::uint64_t> check_ply_size(const PlyHeader& header, std::uint64_t file_bytes,
                                          const std::string& file, std::istream* body = nullptr);

}  // namespace roverkit::io
