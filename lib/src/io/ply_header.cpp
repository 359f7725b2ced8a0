#include "roverkit/io/ply_header.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <utility>

#include "roverkit/core/error.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::io {

namespace {
constexpr std::uint64_t kMaxCount = 1000000000ULL;
constexpr std::size_t kMaxLine = 4096;
constexpr std::size_t kMaxLines = 10000;

}  // namespace

int ply_type_size(const std::string& t) {
  static const std::map<std::string, int> sizes = {
      {"char", 1},   {"uchar", 1},   {"int8", 1},  {"uint8", 1},   {"short", 2},  {"ushort", 2},
      {"int16", 2},  {"uint16", 2},  {"int", 4},   {"uint", 4},    {"int32", 4},  {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = sizes.find(t);
  return it == sizes.end() ? 0 : it->second;
}

PlyHeader parse_ply_header(std::istream& in, const std::string& file) {
  PlyHeader h;
  std::string raw;
  std::vector<std::string_view> tok;
  std::uint64_t consumed = 0;
  std::pair<std::int64_t, int> cols{0, 0},
      rows{0, 0};  // obj_info num_cols / num_rows and their lines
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
    if (key == "comment") continue;
    if (key == "obj_info") {
      // PCL's PLYReader sizes its cloud by obj_info num_cols x num_rows (Cyberware scans): a
      // product under the vertex count makes it assert (abort the process), a larger one pads
      // the cloud with points at the origin, a negative one allocates gigabytes.
      if (tok.size() >= 3 && (tok[1] == "num_cols" || tok[1] == "num_rows")) {
        auto& [value, line] = tok[1] == "num_cols" ? cols : rows;
        if (line != 0)
          throw InputError("PLY obj_info " + std::string(tok[1]) + " given twice", file, ln);
        value = parse_int(tok[2], "PLY obj_info " + std::string(tok[1]), file, ln);
        if (value < 0 || static_cast<std::uint64_t>(value) > kMaxCount) {
          throw InputError("PLY obj_info " + std::string(tok[1]) + " out of range", file, ln);
        }
        line = ln;
      }
      continue;
    }
    if (key == "format") {
      if (tok.size() != 3 || tok[2] != "1.0") throw InputError("bad PLY format line", file, ln);
      h.format = std::string(tok[1]);
      if (h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian") {
        throw InputError("unknown PLY format '" + printable_snippet(h.format) + "'", file, ln);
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
        throw InputError("PLY element '" + printable_snippet(e.name) + "' given twice", file, ln);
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
        if (ply_type_size(p.count_type) == 0 || p.count_type == "float" ||
            p.count_type == "double" || p.count_type == "float32" || p.count_type == "float64") {
          throw InputError("bad PLY list count type", file, ln);
        }
      } else if (tok.size() == 3) {
        p.type = std::string(tok[1]);
        p.name = std::string(tok[2]);
      } else {
        throw InputError("bad PLY property line", file, ln);
      }
      if (ply_type_size(p.type) == 0)
        throw InputError("unknown PLY type '" + printable_snippet(p.type) + "'", file, ln);
      auto& props = h.elements.back().properties;
      if (std::any_of(props.begin(), props.end(), [&](const PlyProperty& o) { return o.name == p.name; })) {
        throw InputError("PLY property '" + printable_snippet(p.name) + "' given twice", file, ln);
      }
      props.push_back(p);
    } else if (key == "end_header") {
      if (tok.size() != 1) throw InputError("bad end_header line", file, ln);
      h.header_bytes = consumed;
      h.header_lines = line_no;
      break;
    } else {
      throw InputError("unknown PLY header keyword '" + printable_snippet(key) + "'", file, ln);
    }
  }
  if (h.format.empty()) throw InputError("PLY header has no format line", file);
  const auto vertex = std::find_if(h.elements.begin(), h.elements.end(),
                                   [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex == h.elements.end()) throw InputError("PLY file has no vertex element", file);
  for (const PlyProperty& p : vertex->properties) {
    if (p.is_list) throw InputError("PLY vertex element has a list property", file);
  }
  if (cols.first > 0 && rows.first > 0) {
    const auto grid = std::find_if(h.elements.begin(), h.elements.end(),
                                   [](const PlyElement& e) { return e.name == "range_grid"; });
    const std::uint64_t cells = grid != h.elements.end() ? grid->count : vertex->count;
    if (static_cast<std::uint64_t>(cols.first) * static_cast<std::uint64_t>(rows.first) != cells) {
      throw InputError("PLY obj_info num_cols x num_rows (" + std::to_string(cols.first) + " x " +
                           std::to_string(rows.first) + ") is not the " + std::to_string(cells) +
                           (grid != h.elements.end() ? " range_grid rows" : " vertices"),
                       file, std::max(cols.second, rows.second));
    }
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

namespace {
// Reads a binary PLY body at given offsets through a 64 KiB window (list counts only).
class BodyReader {
 public:
  BodyReader(std::istream& in, std::uint64_t file_bytes) : in_(in), file_bytes_(file_bytes) {}
  // The `size`-byte unsigned or signed integer at `offset` (false: past the end of the file).
  bool read_count(std::uint64_t offset, int size, bool is_signed, bool big_endian,
                  std::int64_t& out) {
    if (offset + static_cast<std::uint64_t>(size) > file_bytes_) return false;
    if (offset < start_ || offset + static_cast<std::uint64_t>(size) > start_ + len_) {
      in_.clear();
      in_.seekg(static_cast<std::streamoff>(offset));
      in_.read(buf_, sizeof buf_);
      start_ = offset;
      len_ = static_cast<std::uint64_t>(std::max<std::streamsize>(in_.gcount(), 0));
      if (static_cast<std::uint64_t>(size) > len_) return false;
    }
    out = decode_ply_integer(reinterpret_cast<const unsigned char*>(buf_ + (offset - start_)), size,
                             is_signed, big_endian);
    return true;
  }

 private:
  std::istream& in_;
  std::uint64_t file_bytes_;
  char buf_[65536];
  std::uint64_t start_ = 0, len_ = 0;
};

}  // namespace

bool is_signed_ply_type(const std::string& t) {
  return t == "char" || t == "int8" || t == "short" || t == "int16" || t == "int" || t == "int32";
}

std::int64_t decode_ply_integer(const unsigned char* p, int size, bool is_signed, bool big_endian) {
  std::uint64_t v = 0;
  for (int k = 0; k < size; ++k) {
    const unsigned byte = big_endian ? p[k] : p[size - 1 - k];
    v = (v << 8) | byte;
  }
  if (is_signed && size < 8 && (v >> (8 * size - 1)) != 0) {
    return static_cast<std::int64_t>(v) - (std::int64_t{1} << (8 * size));
  }
  return static_cast<std::int64_t>(v);
}

std::vector<std::uint64_t> check_ply_size(const PlyHeader& h, std::uint64_t file_bytes,
                                          const std::string& file, std::istream* body) {
  if (file_bytes < h.header_bytes) throw InputError("truncated PLY file", file);
  const std::uint64_t available = file_bytes - h.header_bytes;
  const bool ascii = h.format == "ascii";
  const bool big_endian = h.format == "binary_big_endian";
  std::unique_ptr<BodyReader> reader;
  std::uint64_t need = 0;
  bool exact = !ascii;
  std::vector<std::uint64_t> starts(h.elements.size(), kUnknownOffset);
  for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
    const PlyElement& e = h.elements[ei];
    if (!ascii) starts[ei] = h.header_bytes + need;
    std::uint64_t step = 0;
    bool has_list = false;
    for (const PlyProperty& p : e.properties) {
      if (p.is_list) has_list = true;
      step += static_cast<std::uint64_t>(ply_type_size(p.is_list ? p.count_type : p.type));
    }
    const auto truncated = [&] {
      return InputError("truncated PLY file: element '" + printable_snippet(e.name) + "'", file);
    };
    // ascii: at least two characters per value (a digit and a blank or the LF, which the last
    // row may lack); binary: the exact size. A list element has at least its count per item;
    // without `body`, nothing after it can be sized.
    if (ascii || !has_list || body == nullptr) {
      need += e.count * (ascii ? 2 * e.properties.size() : step);
      if (need > available + (ascii ? 1 : 0)) throw truncated();
      if (has_list) {
        exact = false;
        break;
      }
      continue;
    }
    // Binary with lists: walk the items, reading each list's count.
    if (!reader) reader = std::make_unique<BodyReader>(*body, file_bytes);
    for (std::uint64_t item = 0; item < e.count; ++item) {
      for (const PlyProperty& p : e.properties) {
        const auto size =
            static_cast<std::uint64_t>(ply_type_size(p.is_list ? p.count_type : p.type));
        if (!p.is_list) {
          need += size;
          continue;
        }
        std::int64_t n = 0;
        if (!reader->read_count(h.header_bytes + need, static_cast<int>(size),
                                is_signed_ply_type(p.count_type), big_endian, n)) {
          throw truncated();
        }
        if (n < 0) {
          throw InputError("negative list count in PLY element '" + printable_snippet(e.name) +
                               "' item " + std::to_string(item),
                           file);
        }
        need += size +
                static_cast<std::uint64_t>(n) * static_cast<std::uint64_t>(ply_type_size(p.type));
        if (need > available) throw truncated();
      }
      if (need > available) throw truncated();
    }
  }
  if (exact && need < available) {
    throw InputError(
        "PLY file is longer than its header says: " + std::to_string(available - need) +
            " bytes follow the last element (from byte " + std::to_string(h.header_bytes + need) +
            ")",
        file);
  }
  return starts;
}

}  // namespace roverkit::io
