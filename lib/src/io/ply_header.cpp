#include "roverkit/io/ply_header.hpp"

#include <algorithm>
#include <map>

#include "roverkit/core/error.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::io {

namespace {
constexpr std::uint64_t kMaxCount = 1000000000ULL;
constexpr std::size_t kMaxLine = 4096;
constexpr std::size_t kMaxLines = 10000;

// Bytes of a PLY scalar type (0: unknown type).
int type_size(const std::string& t) {
  static const std::map<std::string, int> sizes = {
      {"char", 1},   {"uchar", 1},   {"int8", 1},  {"uint8", 1},   {"short", 2},  {"ushort", 2},
      {"int16", 2},  {"uint16", 2},  {"int", 4},   {"uint", 4},    {"int32", 4},  {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = sizes.find(t);
  return it == sizes.end() ? 0 : it->second;
}
}  // namespace

PlyHeader parse_ply_header(std::istream& in, const std::string& file) {
  PlyHeader h;
  std::string raw;
  std::vector<std::string_view> tok;
  std::uint64_t consumed = 0;
  for (std::size_t line_no = 1;; ++line_no) {
    if (line_no > kMaxLines) throw InputError("PLY header too long", file);
    raw.clear();
    char c;
    bool newline = false;
    while (in.get(c)) {
      ++consumed;
      if (c == '\n') {
        newline = true;
        break;
      }
      raw.push_back(c);
      if (raw.size() > kMaxLine) throw InputError("PLY header line too long", file, static_cast<int>(line_no));
    }
    if (!newline) throw InputError("truncated PLY header (no end_header)", file);
    const int ln = static_cast<int>(line_no);
    if (!raw.empty() && raw.back() == '\r') {
      throw InputError("PLY header lines must end in LF, not CR LF", file, ln);
    }
    split_whitespace(raw, tok);
    if (line_no == 1) {
      if (raw != "ply") throw InputError("not a PLY file (no 'ply' line)", file, 1);
      continue;
    }
    if (tok.empty()) throw InputError("empty PLY header line", file, ln);
    const std::string key(tok[0]);
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (tok.size() != 3 || tok[2] != "1.0") throw InputError("bad PLY format line", file, ln);
      h.format = std::string(tok[1]);
      if (h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian") {
        throw InputError("unknown PLY format '" + h.format.substr(0, 32) + "'", file, ln);
      }
    } else if (key == "element") {
      if (tok.size() != 3) throw InputError("PLY element needs a name and a count", file, ln);
      PlyElement e;
      e.name = std::string(tok[1]);
      const auto n = parse_int(tok[2], "element count", file, ln);
      if (n < 0 || static_cast<std::uint64_t>(n) > kMaxCount) {
        throw InputError("PLY element count out of range", file, ln);
      }
      e.count = static_cast<std::uint64_t>(n);
      if (std::any_of(h.elements.begin(), h.elements.end(),
                      [&](const PlyElement& o) { return o.name == e.name; })) {
        throw InputError("PLY element '" + e.name.substr(0, 32) + "' given twice", file, ln);
      }
      h.elements.push_back(e);
    } else if (key == "property") {
      if (h.elements.empty()) throw InputError("PLY property before any element", file, ln);
      PlyProperty p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.is_list = true;
        p.count_type = std::string(tok[2]);
        p.type = std::string(tok[3]);
        p.name = std::string(tok[4]);
        if (type_size(p.count_type) == 0 || p.count_type == "float" || p.count_type == "double" ||
            p.count_type == "float32" || p.count_type == "float64") {
          throw InputError("bad PLY list count type", file, ln);
        }
      } else if (tok.size() == 3) {
        p.type = std::string(tok[1]);
        p.name = std::string(tok[2]);
      } else {
        throw InputError("bad PLY property line", file, ln);
      }
      if (type_size(p.type) == 0) throw InputError("unknown PLY type '" + p.type.substr(0, 32) + "'", file, ln);
      auto& props = h.elements.back().properties;
      if (std::any_of(props.begin(), props.end(), [&](const PlyProperty& o) { return o.name == p.name; })) {
        throw InputError("PLY property '" + p.name.substr(0, 32) + "' given twice", file, ln);
      }
      props.push_back(p);
    } else if (key == "end_header") {
      if (tok.size() != 1) throw InputError("bad end_header line", file, ln);
      h.header_bytes = consumed;
      break;
    } else {
      throw InputError("unknown PLY header keyword '" + key.substr(0, 32) + "'", file, ln);
    }
  }
  if (h.format.empty()) throw InputError("PLY header has no format line", file);
  const auto vertex = std::find_if(h.elements.begin(), h.elements.end(),
                                   [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex == h.elements.end()) throw InputError("PLY file has no vertex element", file);
  for (const PlyProperty& p : vertex->properties) {
    if (p.is_list) throw InputError("PLY vertex element has a list property", file);
  }
  for (const char* axis : {"x", "y", "z"}) {
    const auto it = std::find_if(vertex->properties.begin(), vertex->properties.end(),
                                 [&](const PlyProperty& p) { return p.name == axis; });
    if (it == vertex->properties.end()) throw InputError(std::string("PLY vertex has no '") + axis + "'", file);
    if (it->type != "float" && it->type != "float32" && it->type != "double" && it->type != "float64") {
      throw InputError("PLY x, y, z must be float or double", file);
    }
  }
  return h;
}

void check_ply_size(const PlyHeader& h, std::uint64_t file_bytes, const std::string& file) {
  if (file_bytes < h.header_bytes) throw InputError("truncated PLY file", file);
  const std::uint64_t available = file_bytes - h.header_bytes;
  std::uint64_t need = 0;
  for (const PlyElement& e : h.elements) {
    std::uint64_t step = 0;
    bool has_list = false;
    for (const PlyProperty& p : e.properties) {
      if (p.is_list) has_list = true;
      step += static_cast<std::uint64_t>(type_size(p.is_list ? p.count_type : p.type));
    }
    // ascii: at least two characters per value; binary: the exact size. A list element has at
    // least its count per item; nothing after it can be sized.
    need += e.count * (h.format == "ascii" ? 2 * e.properties.size() : step);
    if (need > available) throw InputError("truncated PLY file: element '" + e.name.substr(0, 32) + "'", file);
    if (has_list) break;
  }
}

}  // namespace roverkit::io
