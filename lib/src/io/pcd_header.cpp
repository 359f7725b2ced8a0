#include "roverkit/io/pcd_header.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::io {

std::uint64_t PcdHeader::point_step() const {
  std::uint64_t s = 0;
  for (const auto& f : fields) s += static_cast<std::uint64_t>(f.size) * static_cast<std::uint64_t>(f.count);
  return s;
}

namespace {
constexpr std::uint64_t kMaxPoints = 1000000000ULL;
constexpr std::size_t kMaxHeaderLine = 4096;
constexpr std::size_t kMaxFields = 256;
constexpr std::uint64_t kMaxLzfExpansion = 88;
constexpr std::uint64_t kMaxPadding = 65536;

std::uint64_t parse_count(std::string_view tok, const std::string& what, const std::string& file,
                          int line) {
  const auto v = parse_int(tok, what, file, line);
  if (v < 0) throw InputError(what + " must not be negative", file, line);
  return static_cast<std::uint64_t>(v);
}
}  // namespace

PcdHeader parse_pcd_header(std::istream& in, const std::string& file) {
  PcdHeader h;
  std::vector<std::string> names, sizes, types, counts;
  bool have_fields = false, have_size = false, have_type = false, have_width = false,
       have_points = false;
  std::string raw;
  std::vector<std::string_view> tok;
  std::set<std::string> seen;
  int line_no = 0;
  int fields_line = 0, size_line = 0, type_line = 0, count_line = 0;
  std::uint64_t consumed = 0;
  while (true) {
    raw.clear();
    char c;
    bool got_newline = false;
    while (in.get(c)) {
      ++consumed;
      if (c == '\n') {
        got_newline = true;
        break;
      }
      raw.push_back(c);
      if (raw.size() > kMaxHeaderLine) throw InputError("PCD header line too long", file, line_no + 1);
    }
    ++line_no;
    if (!got_newline && raw.empty()) throw InputError("truncated PCD header (no DATA line)", file);
    const std::string_view content = trim(raw);
    // PCL skips only truly empty lines: it ends its header at a line of white space (and then
    // reads from a different place than we would), so such a line is an error here.
    if (content.empty() && !raw.empty()) {
      throw InputError("blank PCD header line (white space only)", file, line_no);
    }
    if (content.empty() || content.front() == '#') {
      if (!got_newline) throw InputError("truncated PCD header (no DATA line)", file);
      continue;
    }
    split_whitespace(content, tok);
    const std::string key(tok[0]);
    // PCL applies entries in file order (a later SIZE or COUNT re-lays out the fields, POINTS
    // sizes the data with the point step known at that line): accept each entry once, and the
    // layout entries in the order FIELDS, SIZE, TYPE, [COUNT], POINTS, as the PCD format has them.
    if (!seen.insert(key == "COLUMNS" ? std::string("FIELDS") : key).second) {
      throw InputError("repeated PCD header entry '" + printable_snippet(key) + "'", file, line_no);
    }
    const auto require_before = [&](const char* earlier) {
      if (seen.count(earlier) == 0) {
        throw InputError("PCD header entry " + printable_snippet(key) + " before " + earlier, file,
                         line_no);
      }
    };
    if (key == "SIZE") require_before("FIELDS");
    if (key == "TYPE") require_before("SIZE");
    if (key == "COUNT") require_before("TYPE");
    if (key == "POINTS") require_before("TYPE");
    if (key == "COUNT" && have_points) {
      throw InputError("PCD header entry COUNT after POINTS", file, line_no);
    }
    const auto rest = [&] {
      std::vector<std::string> v;
      for (std::size_t i = 1; i < tok.size(); ++i) v.emplace_back(tok[i]);
      return v;
    };
    if (key == "VERSION") {
      // 0.7 and the older .7 / 0.6 spellings are accepted as PCL does.
    } else if (key == "FIELDS" || key == "COLUMNS") {
      names = rest();
      have_fields = true;
      fields_line = line_no;
    } else if (key == "SIZE") {
      sizes = rest();
      have_size = true;
      size_line = line_no;
    } else if (key == "TYPE") {
      types = rest();
      have_type = true;
      type_line = line_no;
    } else if (key == "COUNT") {
      counts = rest();
      count_line = line_no;
    } else if (key == "WIDTH") {
      if (tok.size() != 2) throw InputError("WIDTH needs one value", file, line_no);
      h.width = parse_count(tok[1], "WIDTH", file, line_no);
      have_width = true;
    } else if (key == "HEIGHT") {
      if (tok.size() != 2) throw InputError("HEIGHT needs one value", file, line_no);
      h.height = parse_count(tok[1], "HEIGHT", file, line_no);
    } else if (key == "VIEWPOINT") {
      if (tok.size() != 8) throw InputError("VIEWPOINT needs 7 values", file, line_no);
      // tx ty tz qw qx qy qz: the sensor's pose in the points' frame (PCL's meaning; the points
      // are read as they are, the pose kept as RangeMap::T_map_sensor). A quaternion that is not
      // a rotation is a corrupt header.
      double v[8] = {};
      for (std::size_t i = 1; i < 8; ++i) v[i] = parse_double(tok[i], "VIEWPOINT", file, line_no);
      const double qn = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
      if (!(std::abs(qn - 1.0) < 1e-3))
        throw InputError("VIEWPOINT's quaternion (qw qx qy qz) is not of unit length", file,
                         line_no);
      h.viewpoint = pose_from_tq({v[1], v[2], v[3]}, Eigen::Quaterniond(v[4], v[5], v[6], v[7]));
    } else if (key == "POINTS") {
      if (tok.size() != 2) throw InputError("POINTS needs one value", file, line_no);
      h.points = parse_count(tok[1], "POINTS", file, line_no);
      have_points = true;
    } else if (key == "DATA") {
      if (tok.size() != 2) throw InputError("DATA needs one value", file, line_no);
      h.data = std::string(tok[1]);
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed") {
        throw InputError("unknown PCD DATA type '" + printable_snippet(h.data) + "'", file,
                         line_no);
      }
      if (!got_newline) throw InputError("truncated PCD file (no data)", file);
      h.header_bytes = consumed;
      h.header_lines = static_cast<std::uint64_t>(line_no);
      break;
    } else {
      throw InputError("unknown PCD header entry '" + printable_snippet(key) + "'", file, line_no);
    }
    if (!got_newline) throw InputError("truncated PCD header (no DATA line)", file);
  }
  if (!have_fields || !have_size || !have_type || !have_width || !have_points) {
    throw InputError("PCD header lacks FIELDS, SIZE, TYPE, WIDTH or POINTS", file, line_no);
  }
  if (names.empty() || names.size() > kMaxFields)
    throw InputError("bad PCD FIELDS", file, fields_line);
  if (sizes.size() != names.size() || types.size() != names.size() ||
      (!counts.empty() && counts.size() != names.size())) {
    throw InputError("PCD FIELDS, SIZE, TYPE and COUNT differ in length", file);
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    PcdField f;
    f.name = names[i];
    // A name given twice would be read from one place by name and laid out twice by PCL; only
    // PCL's padding fields '_' may repeat.
    if (f.name != "_" && std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(i),
                                   f.name) != names.begin() + static_cast<std::ptrdiff_t>(i)) {
      throw InputError("PCD field '" + printable_snippet(f.name) + "' given twice", file,
                       fields_line);
    }
    const auto size = parse_int(sizes[i], "SIZE", file, size_line);
    if (size != 1 && size != 2 && size != 4 && size != 8) {
      throw InputError("PCD SIZE must be 1, 2, 4 or 8", file, size_line);
    }
    f.size = static_cast<int>(size);
    if (types[i].size() != 1 || std::string("IUF").find(types[i][0]) == std::string::npos) {
      throw InputError("PCD TYPE must be I, U or F", file, type_line);
    }
    f.type = types[i][0];
    if (f.type == 'F' && f.size != 4 && f.size != 8) {
      throw InputError("PCD float fields need SIZE 4 or 8", file, size_line);
    }
    const auto count = counts.empty() ? 1 : parse_int(counts[i], "COUNT", file, count_line);
    if (count < 1 || count > 100000) throw InputError("PCD COUNT out of range", file, count_line);
    f.count = static_cast<int>(count);
    h.fields.push_back(f);
  }
  for (const char* axis : {"x", "y", "z"}) {
    const auto it = std::find_if(h.fields.begin(), h.fields.end(),
                                 [&](const PcdField& f) { return f.name == axis; });
    if (it == h.fields.end()) throw InputError(std::string("PCD has no '") + axis + "' field", file);
    if (it->type != 'F' || it->count != 1) throw InputError("PCD x, y, z must be float scalars", file);
  }
  // PCL unpacks compressed data without the padding fields '_' but at offsets that count them:
  // every field after one would come out garbled.
  if (h.data == "binary_compressed" &&
      std::any_of(h.fields.begin(), h.fields.end(), [](const PcdField& f) { return f.name == "_"; })) {
    throw InputError("PCD binary_compressed data with a padding field '_' (PCL misreads it)", file);
  }
  if (h.points > kMaxPoints || h.width > kMaxPoints || h.height > kMaxPoints) {
    throw InputError("PCD point count is implausibly large", file);
  }
  if (h.width * h.height != h.points) {
    throw InputError("PCD WIDTH x HEIGHT does not equal POINTS", file);
  }
  return h;
}

void check_pcd_size(const PcdHeader& h, std::uint64_t file_bytes, const std::string& file,
                    std::uint32_t compressed, std::uint32_t uncompressed) {
  if (file_bytes < h.header_bytes) throw InputError("truncated PCD file", file);
  const std::uint64_t available = file_bytes - h.header_bytes;
  if (h.data == "binary") {
    if (available < h.points * h.point_step()) {
      throw InputError("truncated PCD file: " + std::to_string(h.points) + " points need " +
                           std::to_string(h.points * h.point_step()) + " bytes, " +
                           std::to_string(available) + " present",
                       file);
    }
  } else if (h.data == "ascii") {
    std::uint64_t values = 0;
    for (const auto& f : h.fields) values += static_cast<std::uint64_t>(f.count);
    if (available < h.points * values) throw InputError("truncated PCD file", file);
  } else {  // binary_compressed: two u32 sizes, then the LZF data
    if (available < 8 || compressed > available - 8) throw InputError("truncated PCD file", file);
    if (uncompressed != h.points * h.point_step()) {
      throw InputError("compressed PCD data size does not match POINTS", file);
    }
    // LZF expands at most 88-fold (3 bytes of back reference -> 264 bytes): a larger promise is
    // corrupt, and would make PCL allocate up to 2 x 4 GiB for a file of a few bytes.
    if (uncompressed > kMaxLzfExpansion * static_cast<std::uint64_t>(compressed)) {
      throw InputError("corrupt compressed PCD data: " + std::to_string(compressed) +
                           " bytes cannot expand to " + std::to_string(uncompressed),
                       file);
    }
  }
}

void check_pcd_data_end(std::istream& in, const PcdHeader& h, std::uint64_t file_bytes,
                        const std::string& file, std::uint32_t compressed) {
  if (h.data == "ascii") return;  // the ascii reader checks its rows itself
  const std::uint64_t data =
      h.data == "binary" ? h.points * h.point_step() : 8 + std::uint64_t{compressed};
  const std::uint64_t end = h.header_bytes + data;
  if (file_bytes <= end) return;  // a short file is check_pcd_size's
  const std::uint64_t extra = file_bytes - end;
  const auto longer = [&] {
    return InputError("PCD file is longer than its header says: " + std::to_string(extra) +
                          " bytes follow the data of POINTS " + std::to_string(h.points) +
                          " (from byte " + std::to_string(end) + ")",
                      file);
  };
  // PCL's PCDWriter::writeBinary stretches its file to a page past the data: up to a page of
  // zero bytes may follow (the largest page is 64 KiB); anything else is data the header hides.
  if (extra >= kMaxPadding) throw longer();
  std::string tail(static_cast<std::size_t>(extra), '\0');
  in.clear();
  in.seekg(static_cast<std::streamoff>(end));
  in.read(tail.data(), static_cast<std::streamsize>(extra));
  if (static_cast<std::uint64_t>(in.gcount()) != extra)
    throw InputError("cannot read the end of the PCD file", file);
  if (tail.find_first_not_of('\0') != std::string::npos) throw longer();
}

void check_pcd_data_start(std::istream& in, const std::string& file) {
  // PCL's header loop goes on after DATA: it skips empty and '#' lines and applies any line whose
  // first word starts with an entry name, until a line it does not know. So the data must not
  // begin with such lines, or PCL lays out (and writes) the data differently from the header we
  // checked.
  static const char* const kEntries[] = {"VERSION", "FIELDS", "COLUMNS", "SIZE",   "TYPE", "COUNT",
                                         "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  // Its words are split as operator>> does, on C-locale white space.
  const auto is_space = [](char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
  };
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::size_t b = 0;
    while (b < line.size() && is_space(line[b])) ++b;
    std::size_t e = b;
    while (e < line.size() && !is_space(line[e])) ++e;
    const std::string_view word(line.data() + b, e - b);
    if (!word.empty() && word.front() == '#') continue;
    for (const char* entry : kEntries) {
      if (word.substr(0, std::strlen(entry)) == entry) {
        throw InputError("PCD data begins with a header entry (" + std::string(entry) +
                             "), which PCL would apply",
                         file);
      }
    }
    return;
  }
}

}  // namespace roverkit::io
