// PCD and PLY through PCL's io; binary PCD is written, and ascii bodies are parsed, here.
// PCL headers stay in this file (compile time, design.md).
#include "roverkit/io/range_map_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>

#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/pcd_header.hpp"
#include "roverkit/io/ply_camera.hpp"
#include "roverkit/io/ply_header.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::io {

namespace fs = std::filesystem;

namespace {

void quiet_pcl() {
  static const bool once = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)once;
}

// A uniquely named scratch file in the temp directory (PCL reads and writes paths only),
// removed when it goes out of scope, whatever happens in between.
struct ScratchFile {
  fs::path path;
  ScratchFile() {
    std::string name = (fs::temp_directory_path() / "roverkit-cloud-XXXXXX").string();
    const int fd = ::mkstemp(name.data());
    if (fd < 0) throw OutputError("cannot create a temporary file", name);
    ::close(fd);
    path = name;
  }
  ~ScratchFile() {
    std::error_code ec;
    fs::remove(path, ec);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
};

// Standard input copied into a scratch file.
struct StdinFile : ScratchFile {
  StdinFile() {
    const std::string data = read_input_text("-");
    std::ofstream out(path, std::ios::binary);
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    if (!out) throw InputError("cannot buffer standard input", "<stdin>");
  }
};

// Reads element `k` of field `f` of point `i` as a double, whatever its stored type.
double field_value(const pcl::PCLPointCloud2& c, const pcl::PCLPointField& f, std::size_t i) {
  const std::uint8_t* p = c.data.data() + i * c.point_step + f.offset;
  switch (f.datatype) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return static_cast<double>(v); }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& c, const std::string& name) {
  for (const auto& f : c.fields)
    if (f.name == name) return &f;
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Ascii bodies, read here rather than by PCL: PCL turns a token it cannot parse into 0 or NaN
// (the point silently moves or vanishes), reads short rows from the next line or not at all,
// and ignores rows beyond the header's count. Every token must be a number of its field's type
// (the whole token), every row must have exactly the header's values, and the rows must be
// exactly the header's count (file:line for each). from_chars is also faster than PCL's streams.

enum class Num { kF32, kF64, kI8, kU8, kI16, kU16, kI32, kU32, kI64, kU64 };

Num pcd_num(const PcdField& f) {
  if (f.type == 'F') return f.size == 4 ? Num::kF32 : Num::kF64;
  const bool s = f.type == 'I';
  switch (f.size) {
    case 1:
      return s ? Num::kI8 : Num::kU8;
    case 2:
      return s ? Num::kI16 : Num::kU16;
    case 4:
      return s ? Num::kI32 : Num::kU32;
    default:
      return s ? Num::kI64 : Num::kU64;
  }
}

Num ply_num(const std::string& t) {
  if (t == "float" || t == "float32") return Num::kF32;
  if (t == "double" || t == "float64") return Num::kF64;
  if (t == "char" || t == "int8") return Num::kI8;
  if (t == "uchar" || t == "uint8") return Num::kU8;
  if (t == "short" || t == "int16") return Num::kI16;
  if (t == "ushort" || t == "uint16") return Num::kU16;
  if (t == "int" || t == "int32") return Num::kI32;
  return Num::kU32;  // uint, uint32 (parse_ply_header knows no other)
}

enum class Parsed { kOk, kNotANumber, kOutOfRange };

// The whole token [b, e) as a number of type t (a leading '+' allowed, as C's strtod does; "nan"
// and "inf" in float fields, whose points are dropped later). A float that underflows is 0 (or
// subnormal), as strtod gives it; one that overflows its type is out of range.
Parsed parse_number(const char* b, const char* e, Num t, double& out) {
  const char* p = b;
  if (p != e && *p == '+') {
    ++p;
    if (p == e || *p == '-' || *p == '+') return Parsed::kNotANumber;
  }
  if (t == Num::kF32 || t == Num::kF64) {
    std::from_chars_result r{};
    if (t == Num::kF32) {
      float v = 0.f;
      r = std::from_chars(p, e, v);
      out = static_cast<double>(v);
    } else {
      r = std::from_chars(p, e, out);
    }
    if (r.ptr != e) return Parsed::kNotANumber;
    if (r.ec == std::errc::result_out_of_range) {
      const std::string token(p, e);
      const double d = std::strtod(token.c_str(), nullptr);
      if (!(std::fabs(d) < 1.0)) return Parsed::kOutOfRange;
      out = t == Num::kF32 ? static_cast<double>(static_cast<float>(d)) : d;
      return Parsed::kOk;
    }
    return r.ec == std::errc() ? Parsed::kOk : Parsed::kNotANumber;
  }
  const bool is_signed = t == Num::kI8 || t == Num::kI16 || t == Num::kI32 || t == Num::kI64;
  if (is_signed) {
    std::int64_t v = 0;
    const auto r = std::from_chars(p, e, v);
    if (r.ptr != e || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range))
      return Parsed::kNotANumber;
    if (r.ec == std::errc::result_out_of_range) return Parsed::kOutOfRange;
    const std::int64_t lim = t == Num::kI8    ? 127
                             : t == Num::kI16 ? 32767
                             : t == Num::kI32 ? 2147483647
                                              : INT64_MAX;
    if (v > lim || v < -lim - 1) return Parsed::kOutOfRange;
    out = static_cast<double>(v);
    return Parsed::kOk;
  }
  if (p != e && *p == '-') return Parsed::kOutOfRange;
  std::uint64_t v = 0;
  const auto r = std::from_chars(p, e, v);
  if (r.ptr != e || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range))
    return Parsed::kNotANumber;
  if (r.ec == std::errc::result_out_of_range) return Parsed::kOutOfRange;
  const std::uint64_t lim = t == Num::kU8    ? 255u
                            : t == Num::kU16 ? 65535u
                            : t == Num::kU32 ? 4294967295u
                                             : UINT64_MAX;
  if (v > lim) return Parsed::kOutOfRange;
  out = static_cast<double>(v);
  return Parsed::kOk;
}

// The values of one point that a RangeMap keeps.
// kGrid: the first vertex index of a PLY range_grid row (NaN when the row's list is empty);
// kCamera + slot: a value of PLY's camera element (ply_camera_slot).
enum Target : int {
  kNone = -1,
  kX = 0,
  kY = 1,
  kZ = 2,
  kIntensity = 3,
  kSigma = 4,
  kGrid = 5,
  kCamera = 6,
  kTargets = kCamera + kPlyCameraValues
};

Target target_of(const std::string& name) {
  if (name == "x") return kX;
  if (name == "y") return kY;
  if (name == "z") return kZ;
  if (name == "intensity") return kIntensity;
  if (name == "sigma") return kSigma;
  return kNone;
}

// One value of a row: its type, where it goes, and what to call it in a message.
struct Slot {
  Num type;
  int target;            // Target, or kNone (a list's target takes its first item)
  std::string what;      // "PCD field 'y'"
  bool is_list = false;  // PLY: a list count; `list_type` is its items' type
  Num list_type = Num::kF32;
};

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// A text body, line by line, with the file's line numbers.
class Lines {
 public:
  Lines(const char* begin, const char* end, std::uint64_t first_line)
      : begin_(begin), p_(begin), end_(end), next_line_(first_line) {}
  // The next line [b, e) without its LF; false at the end of the data.
  bool next(const char*& b, const char*& e) {
    if (p_ >= end_) return false;
    b = p_;
    const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
    e = nl ? static_cast<const char*>(nl) : end_;
    p_ = nl ? e + 1 : end_;
    line_ = next_line_++;
    return true;
  }
  int line() const { return line_ > 0x7fffffffULL ? 0 : static_cast<int>(line_); }
  // True when the last line returned ends the file without a LF (a file cut short, typically).
  bool unterminated() const { return p_ == end_ && end_ != begin_ && end_[-1] != '\n'; }

 private:
  const char* begin_;
  const char* p_;
  const char* end_;
  std::uint64_t next_line_;
  std::uint64_t line_ = 0;
};

const char* skip_blanks(const char* p, const char* e) {
  while (p < e && is_blank(*p)) ++p;
  return p;
}
const char* token_end(const char* p, const char* e) {
  while (p < e && !is_blank(*p)) ++p;
  return p;
}
std::size_t count_tokens(const char* p, const char* e) {
  std::size_t n = 0;
  for (p = skip_blanks(p, e); p < e; p = skip_blanks(token_end(p, e), e)) ++n;
  return n;
}

[[noreturn]] void bad_token(const Slot& s, Num t, const char* b, const char* e, Parsed why,
                            const std::string& file, int line) {
  const bool is_float = t == Num::kF32 || t == Num::kF64;
  const std::string token = printable_snippet(std::string_view(b, static_cast<std::size_t>(e - b)));
  throw InputError(s.what + ": '" + token + "' " +
                       (why == Parsed::kOutOfRange ? std::string("is out of range for its type")
                        : is_float                 ? "is not a number"
                                                   : "is not an integer"),
                   file, line);
}

// Parses one row [b, e) into `v` (targets) by `slots`; returns the number of values read, or
// the count the row really has when it has a different number (then `ok` is false).
std::size_t parse_row(const char* b, const char* e, const std::vector<Slot>& slots, double* v,
                      bool& ok, const std::string& file, int line) {
  const char* p = b;
  std::size_t values = 0;
  ok = false;
  // The next token as a number of type t into x; false at the end of the row.
  const auto next = [&](const Slot& s, Num t, double& x) {
    p = skip_blanks(p, e);
    if (p == e) return false;
    const char* u = token_end(p, e);
    const Parsed r = parse_number(p, u, t, x);
    if (r != Parsed::kOk) bad_token(s, t, p, u, r, file, line);
    ++values;
    p = u;
    return true;
  };
  for (const Slot& s : slots) {
    double x = 0.0;
    if (!next(s, s.type, x)) return values;
    if (!s.is_list) {
      if (s.target != kNone) v[s.target] = x;
      continue;
    }
    if (x < 0) throw InputError(s.what + ": negative list count", file, line);
    const auto n = static_cast<std::uint64_t>(x);
    for (std::uint64_t k = 0; k < n; ++k) {
      double y = 0.0;
      if (!next(s, s.list_type, y)) return values;
      if (k == 0 && s.target != kNone) v[s.target] = y;
    }
  }
  p = skip_blanks(p, e);
  if (p != e) return values + count_tokens(p, e);
  ok = true;
  return values;
}

// Where the values of the kept fields go, and the point's checks (sigma, design.md: a 1-sigma
// range uncertainty in metres, so finite and not negative wherever the point itself is finite).
struct PointSink {
  RangeMap map;
  bool intensity = false, sigma = false;

  void start(std::size_t n) {
    map.points.resize(3, static_cast<Eigen::Index>(n));
    if (intensity) map.intensity.resize(n);
    if (sigma) map.sigma.resize(n);
  }
  void put(std::size_t i, const double* v, const std::string& file, int line) {
    const auto col = static_cast<Eigen::Index>(i);
    for (int a = 0; a < 3; ++a) map.points(a, col) = static_cast<float>(v[a]);
    if (intensity) map.intensity[i] = static_cast<float>(v[kIntensity]);
    if (sigma) {
      map.sigma[i] = static_cast<float>(v[kSigma]);
      if (!(map.sigma[i] >= 0.f && std::isfinite(map.sigma[i])) &&
          map.points.col(col).allFinite()) {
        check_sigma(map.sigma[i], "", file, line);
      }
    }
  }
  static void check_sigma(float s, const std::string& which, const std::string& file, int line) {
    if (std::isfinite(s) && s >= 0.f) return;
    throw InputError("sigma" + which + " is " + format_float(s) +
                         ": a 1-sigma range uncertainty (m) must be finite and not negative",
                     file, line);
  }
};

std::string read_whole_file(const fs::path& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes;
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (!in || ec) throw InputError("cannot read the file", name);
  bytes.resize(static_cast<std::size_t>(size));
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (static_cast<std::uint64_t>(in.gcount()) != size)
    throw InputError("cannot read the file", name);
  return bytes;
}

RangeMap read_ascii_pcd(const fs::path& path, const PcdHeader& h, const std::string& name) {
  const std::string bytes = read_whole_file(path, name);
  std::vector<Slot> slots;
  PointSink sink;
  for (const PcdField& f : h.fields) {
    for (int k = 0; k < f.count; ++k) {
      const Target t = k == 0 ? target_of(f.name) : kNone;
      if (t == kIntensity) sink.intensity = true;
      if (t == kSigma) sink.sigma = true;
      slots.push_back({pcd_num(f), t,
                       "PCD field '" + printable_snippet(f.name) + "'" +
                           (f.count > 1 ? "[" + std::to_string(k) + "]" : std::string()),
                       false, Num::kF32});
    }
  }
  const std::size_t n = static_cast<std::size_t>(h.points);
  sink.start(n);
  Lines lines(bytes.data() + h.header_bytes, bytes.data() + bytes.size(), h.header_lines + 1);
  const char* b = nullptr;
  const char* e = nullptr;
  double v[6] = {};
  std::size_t i = 0;
  while (i < n) {
    if (!lines.next(b, e)) {
      throw InputError("truncated PCD data: POINTS " + std::to_string(n) + ", the file has " +
                           std::to_string(i) + " rows",
                       name, lines.line());
    }
    // PCL skips empty lines in ascii data; so do we (lines of blanks too).
    if (skip_blanks(b, e) == e) continue;
    bool ok = false;
    const std::size_t got = parse_row(b, e, slots, v, ok, name, lines.line());
    if (!ok && got < slots.size() && lines.unterminated()) {
      throw InputError("truncated PCD data: the file ends inside point " + std::to_string(i + 1) +
                           " of " + std::to_string(n),
                       name, lines.line());
    }
    if (!ok) {
      throw InputError("PCD row has " + std::to_string(got) + " values, the header's fields need " +
                           std::to_string(slots.size()),
                       name, lines.line());
    }
    sink.put(i++, v, name, lines.line());
  }
  while (lines.next(b, e)) {
    if (skip_blanks(b, e) != e) {
      throw InputError(
          "PCD data goes on after the " + std::to_string(n) + " points of its header (POINTS)",
          name, lines.line());
    }
  }
  return std::move(sink.map);
}

// The range_grid list that PCL's PLYReader applies, when we can apply it as PCL does (its list
// types are among those PCL registers); nullptr otherwise.
const PlyProperty* range_grid_list(const PlyElement& e) {
  for (const PlyProperty& p : e.properties) {
    if (!p.is_list || (p.name != "vertex_indices" && p.name != "vertex_index")) continue;
    const Num count = ply_num(p.count_type), item = ply_num(p.type);
    const bool is_int = item != Num::kF32 && item != Num::kF64;
    if (count == Num::kU8 && (item == Num::kI32 || item == Num::kU32)) return &p;
    if (count == Num::kU32 && is_int) return &p;
    return nullptr;
  }
  return nullptr;
}

// Reads an ascii PLY body. An organised PLY (a range_grid element, as Stanford's scans have)
// gives its points in grid order, each grid cell's first vertex, as PCL's PLYReader does; when
// the grid is one PCL would read differently from us, `use_pcl` is set and the map is only the
// check of the body.
RangeMap read_ascii_ply(const fs::path& path, const PlyHeader& h, const std::string& name,
                        bool& use_pcl) {
  const std::string bytes = read_whole_file(path, name);
  Lines lines(bytes.data() + h.header_bytes, bytes.data() + bytes.size(), h.header_lines + 1);
  PointSink sink;
  use_pcl = false;
  std::uint64_t vertices = 0;
  for (const PlyElement& el : h.elements) {
    if (el.name == "vertex") vertices = el.count;
  }
  std::vector<std::int64_t> grid;  // first vertex of each range_grid row, -1 when empty
  bool have_grid = false;
  const PlyElement* const camera = ply_pose_camera(h);
  PlyCameraValues camera_values{};
  const char* b = nullptr;
  const char* e = nullptr;
  double v[kTargets] = {};
  for (const PlyElement& el : h.elements) {
    const bool vertex = el.name == "vertex";
    const bool is_camera = &el == camera;
    const PlyProperty* grid_list = nullptr;
    if (el.name == "range_grid") {
      grid_list = range_grid_list(el);
      if (grid_list == nullptr) use_pcl = true;
      have_grid = true;
    }
    std::vector<Slot> slots;
    for (const PlyProperty& p : el.properties) {
      const std::string what = "PLY property '" + printable_snippet(p.name) + "' of element '" +
                               printable_snippet(el.name) + "'";
      if (p.is_list) {
        slots.push_back(
            {ply_num(p.count_type), &p == grid_list ? kGrid : kNone, what, true, ply_num(p.type)});
      } else {
        const int t = vertex ? target_of(p.name)
                      : is_camera && ply_camera_slot(p.name) >= 0
                          ? kCamera + ply_camera_slot(p.name)
                          : kNone;
        if (t == kIntensity) sink.intensity = true;
        if (t == kSigma) sink.sigma = true;
        slots.push_back({ply_num(p.type), t, what, false, Num::kF32});
      }
    }
    const bool has_list =
        std::any_of(slots.begin(), slots.end(), [](const Slot& s) { return s.is_list; });
    const std::size_t n = static_cast<std::size_t>(el.count);
    if (vertex) sink.start(n);
    if (grid_list != nullptr) grid.reserve(n);
    const std::string which = "element '" + printable_snippet(el.name) + "'";
    for (std::size_t i = 0; i < n; ++i) {
      if (!lines.next(b, e)) {
        throw InputError("truncated PLY data: " + which + " has " + std::to_string(i) + " of its " +
                             std::to_string(n) + " rows",
                         name, lines.line());
      }
      v[kGrid] = std::numeric_limits<double>::quiet_NaN();
      bool ok = false;
      const std::size_t got = parse_row(b, e, slots, v, ok, name, lines.line());
      if (!ok && lines.unterminated()) {
        throw InputError("truncated PLY data: the file ends inside row " + std::to_string(i + 1) +
                             " of " + std::to_string(n) + " of " + which,
                         name, lines.line());
      }
      if (!ok) {
        throw InputError("PLY row of " + which + " has " + std::to_string(got) + " values, " +
                             (has_list ? std::string("not what its properties and list counts give")
                                       : "its properties need " + std::to_string(slots.size())),
                         name, lines.line());
      }
      if (vertex) sink.put(i, v, name, lines.line());
      if (is_camera) std::copy(v + kCamera, v + kTargets, camera_values.begin());
      if (grid_list != nullptr) {
        const bool empty = std::isnan(v[kGrid]);
        if (!empty && !(v[kGrid] >= 0.0 && v[kGrid] < static_cast<double>(vertices))) {
          throw InputError("PLY range_grid row names vertex " + format_double(v[kGrid]) +
                               ", the file has " + std::to_string(vertices),
                           name, lines.line());
        }
        grid.push_back(empty ? -1 : static_cast<std::int64_t>(v[kGrid]));
      }
    }
  }
  while (lines.next(b, e)) {
    if (skip_blanks(b, e) != e) {
      throw InputError("PLY data goes on after the elements of its header", name, lines.line());
    }
  }
  if (camera != nullptr) sink.map.T_map_sensor = pose_from_ply_camera(*camera, camera_values, name);
  // PCL applies a grid unless it has as many rows as there are vertices.
  if (!have_grid || use_pcl || grid.empty() || grid.size() == vertices) return std::move(sink.map);
  const RangeMap& all = sink.map;
  RangeMap m;
  m.T_map_sensor = all.T_map_sensor;
  std::size_t kept = 0;
  for (const std::int64_t g : grid) kept += g >= 0 ? 1 : 0;
  m.points.resize(3, static_cast<Eigen::Index>(kept));
  if (all.has_intensity()) m.intensity.reserve(kept);
  if (all.has_sigma()) m.sigma.reserve(kept);
  Eigen::Index col = 0;
  for (const std::int64_t g : grid) {
    if (g < 0) continue;  // an empty cell: a NaN point in PCL's organised cloud, dropped
    m.points.col(col++) = all.points.col(static_cast<Eigen::Index>(g));
    if (all.has_intensity()) m.intensity.push_back(all.intensity[static_cast<std::size_t>(g)]);
    if (all.has_sigma()) m.sigma.push_back(all.sigma[static_cast<std::size_t>(g)]);
  }
  return m;
}

RangeMap from_cloud2(const pcl::PCLPointCloud2& c, const std::string& name) {
  const pcl::PCLPointField* fx = find_field(c, "x");
  const pcl::PCLPointField* fy = find_field(c, "y");
  const pcl::PCLPointField* fz = find_field(c, "z");
  if (!fx || !fy || !fz) throw InputError("cloud has no x, y, z fields", name);
  const std::size_t n = static_cast<std::size_t>(c.width) * c.height;
  const std::size_t step = c.point_step;
  if (c.data.size() < n * step) throw InputError("cloud data is shorter than its header says", name);
  for (const auto& f : c.fields) {
    const std::size_t bytes = pcl::getFieldSize(f.datatype) * std::max<std::uint32_t>(1, f.count);
    if (bytes == 0 || f.offset + bytes > step) throw InputError("corrupt field layout", name);
  }
  const pcl::PCLPointField* fi = find_field(c, "intensity");
  const pcl::PCLPointField* fs_ = find_field(c, "sigma");
  RangeMap m;
  m.points.resize(3, static_cast<Eigen::Index>(n));
  if (fi) m.intensity.resize(n);
  if (fs_) m.sigma.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto col = static_cast<Eigen::Index>(i);
    m.points(0, col) = static_cast<float>(field_value(c, *fx, i));
    m.points(1, col) = static_cast<float>(field_value(c, *fy, i));
    m.points(2, col) = static_cast<float>(field_value(c, *fz, i));
    if (fi) m.intensity[i] = static_cast<float>(field_value(c, *fi, i));
    if (fs_) {
      m.sigma[i] = static_cast<float>(field_value(c, *fs_, i));
      if (!(m.sigma[i] >= 0.f && std::isfinite(m.sigma[i])) && m.points.col(col).allFinite()) {
        PointSink::check_sigma(m.sigma[i], " of point " + std::to_string(i) + " (0-based)", name,
                               0);
      }
    }
  }
  return m;
}

// The sensor's pose (RangeMap::T_map_sensor) as PCL's writers take it.
Eigen::Vector4f pcl_origin(const RangeMap& m) {
  const Eigen::Vector3f t = m.T_map_sensor.translation().cast<float>();
  return {t.x(), t.y(), t.z(), 0.0f};
}
Eigen::Quaternionf pcl_orientation(const RangeMap& m) {
  return canonical_quaternion(m.T_map_sensor).cast<float>();
}

// Non-finite points are dropped on reading (decisions.md), with a line at --verbose.
RangeMap finish(RangeMap m, const std::string& name) {
  const std::size_t dropped = m.remove_non_finite();
  if (dropped > 0) log_info(name, ": dropped ", dropped, " non-finite points");
  return m;
}

pcl::PCLPointCloud2 to_cloud2(const RangeMap& m) {
  m.check_consistent();
  pcl::PCLPointCloud2 c;
  std::vector<std::string> names = {"x", "y", "z"};
  if (m.has_intensity()) names.push_back("intensity");
  if (m.has_sigma()) names.push_back("sigma");
  std::uint32_t offset = 0;
  for (const auto& nm : names) {
    pcl::PCLPointField f;
    f.name = nm;
    f.offset = offset;
    f.datatype = pcl::PCLPointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
    offset += 4;
  }
  // Non-finite points are never written (design.md), nor points with a non-finite field.
  std::vector<std::size_t> keep;
  keep.reserve(m.size());
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m.is_finite(i)) keep.push_back(i);
  c.height = 1;
  c.width = static_cast<std::uint32_t>(keep.size());
  c.point_step = offset;
  c.row_step = c.point_step * c.width;
  c.is_dense = true;
  c.is_bigendian = false;
  c.data.resize(static_cast<std::size_t>(c.row_step));
  std::uint8_t* dst = c.data.data();
  for (const std::size_t i : keep) {
    const auto col = static_cast<Eigen::Index>(i);
    float v[5] = {m.points(0, col), m.points(1, col), m.points(2, col), 0.f, 0.f};
    int k = 3;
    if (m.has_intensity()) v[k++] = m.intensity[i];
    if (m.has_sigma()) v[k++] = m.sigma[i];
    std::memcpy(dst, v, static_cast<std::size_t>(k) * 4);
    dst += c.point_step;
  }
  return c;
}

// PCD is written here, not by PCL: a text header (the one PCL's PCDWriter writes) and the
// records, binary (packed) or ascii (each float in its shortest round-trip digits). Going through
// PCL cost ~17 ms per hazcam map (bench_stereo_sim); its binary writer (through a memory-mapped
// file) leaves zero padding after the data, which went to standard output too, and its ascii
// writer keeps VIEWPOINT to 6 digits (stereo2range --dataset then never found its maps up to
// date) and does not check its stream. The caller checks the stream.
void write_pcd(const pcl::PCLPointCloud2& cloud, const Eigen::Isometry3d& T_map_sensor, bool ascii,
               std::ostream& out) {
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& f : cloud.fields) out << ' ' << f.name;
  out << "\nSIZE";
  for (std::size_t i = 0; i < cloud.fields.size(); ++i) out << " 4";
  out << "\nTYPE";
  for (std::size_t i = 0; i < cloud.fields.size(); ++i) out << " F";
  out << "\nCOUNT";
  for (std::size_t i = 0; i < cloud.fields.size(); ++i) out << " 1";
  // VIEWPOINT: the sensor's pose, in the shortest digits that read back to the same doubles.
  const Eigen::Vector3d t = T_map_sensor.translation();
  const Eigen::Quaterniond q = canonical_quaternion(T_map_sensor);
  out << "\nWIDTH " << cloud.width << "\nHEIGHT 1\nVIEWPOINT " << format_double(t.x()) << ' '
      << format_double(t.y()) << ' ' << format_double(t.z()) << ' ' << format_double(q.w()) << ' '
      << format_double(q.x()) << ' ' << format_double(q.y()) << ' ' << format_double(q.z())
      << "\nPOINTS " << cloud.width << (ascii ? "\nDATA ascii\n" : "\nDATA binary\n");
  if (!ascii) {
    out.write(reinterpret_cast<const char*>(cloud.data.data()),
              static_cast<std::streamsize>(cloud.data.size()));
    return;
  }
  const std::size_t fields = cloud.fields.size();
  std::string line;
  for (std::size_t i = 0; i < cloud.width; ++i) {
    line.clear();
    for (std::size_t f = 0; f < fields; ++f) {
      float v = 0.f;
      std::memcpy(&v, cloud.data.data() + i * cloud.point_step + 4 * f, 4);
      if (f > 0) line += ' ';
      line += format_float(v);
    }
    line += '\n';
    out.write(line.data(), static_cast<std::streamsize>(line.size()));
  }
}

bool starts_with_ply(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {0, 0, 0, 0};
  in.read(magic, 4);
  return in.gcount() >= 3 && std::memcmp(magic, "ply", 3) == 0;
}

bool has_ply_extension(const std::string& name) { return lower_extension(name) == ".ply"; }

RangeMap read_ply(const fs::path& path, const std::string& name) {
  // Our own header check first: PCL's PLYReader aborts the process on some malformed files.
  std::ifstream in(path, std::ios::binary);
  const PlyHeader header = parse_ply_header(in, name);
  const std::vector<std::uint64_t> starts = check_ply_size(header, fs::file_size(path), name, &in);
  // The sensor's pose: PCL's reader does not return its camera element (ply_camera.hpp).
  Eigen::Isometry3d T_map_sensor = Eigen::Isometry3d::Identity();
  if (header.format == "ascii") {
    bool use_pcl = false;
    RangeMap m = read_ascii_ply(path, header, name, use_pcl);
    if (!use_pcl) return m;
    T_map_sensor = m.T_map_sensor;
  } else if (const PlyElement* camera = ply_pose_camera(header)) {
    const std::uint64_t start = starts[static_cast<std::size_t>(camera - header.elements.data())];
    // check_ply_size read the list counts from the body, so every start is known.
    if (start != kUnknownOffset) {
      T_map_sensor = pose_from_ply_camera(
          *camera, read_binary_ply_camera(in, header, *camera, start, name), name);
    }
  }
  pcl::PCLPointCloud2 cloud;
  pcl::PLYReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  int rc = -1;
  try {
    rc = reader.read(path.string(), cloud, origin, orientation, version, 0);
  } catch (const std::exception& e) {
    throw InputError("corrupt PLY file (" + printable_snippet(e.what(), 200) + ")", name);
  }
  if (rc < 0) throw InputError("corrupt or unsupported PLY file", name);
  RangeMap m = from_cloud2(cloud, name);
  m.T_map_sensor = T_map_sensor;
  return m;
}

RangeMap read_pcd(const fs::path& path, const std::string& name) {
  // Our own strict header check first: it names the problem, and it keeps PCL away from
  // headers that would make it allocate or read out of bounds.
  std::ifstream in(path, std::ios::binary);
  const PcdHeader header = parse_pcd_header(in, name);
  std::uint32_t sizes[2] = {0, 0};
  if (header.data == "binary_compressed") in.read(reinterpret_cast<char*>(sizes), 8);
  const std::uint64_t file_bytes = fs::file_size(path);
  check_pcd_size(header, file_bytes, name, sizes[0], sizes[1]);
  in.clear();
  in.seekg(static_cast<std::streamoff>(header.header_bytes));
  check_pcd_data_start(in, name);
  if (header.data == "ascii") {
    RangeMap m = read_ascii_pcd(path, header, name);
    m.T_map_sensor = header.viewpoint;
    return m;
  }
  check_pcd_data_end(in, header, file_bytes, name, sizes[0]);
  pcl::PCLPointCloud2 cloud;
  int rc = -1;
  try {
    pcl::PCDReader reader;
    rc = reader.read(path.string(), cloud);
  } catch (const std::exception& e) {
    throw InputError("corrupt PCD file (" + printable_snippet(e.what(), 200) + ")", name);
  }
  if (rc < 0) throw InputError("corrupt PCD file (PCL could not read it)", name);
  RangeMap m = from_cloud2(cloud, name);
  m.T_map_sensor = header.viewpoint;
  return m;
}

// The format is PLY when the file starts with PLY's magic, or when it has none and is named
// .ply (so an empty or garbled .ply gets PLY's messages); PCD otherwise.
RangeMap read_path(const fs::path& path, const std::string& name) {
  quiet_pcl();
  const bool ply = starts_with_ply(path) || has_ply_extension(name);
  if (fs::file_size(path) == 0) {
    throw InputError(std::string("empty file (no ") + (ply ? "PLY" : "PCD") + " header)", name);
  }
  return finish(ply ? read_ply(path, name) : read_pcd(path, name), name);
}

}  // namespace

RangeMap read_range_map(const std::string& path_or_dash) {
  if (is_stdio(path_or_dash)) {
    StdinFile tmp;
    return read_path(tmp.path, "<stdin>");
  }
  open_input(path_or_dash, true);  // missing / unreadable / directory: clear messages
  return read_path(path_or_dash, path_or_dash);
}

void write_range_map(const RangeMap& map, const std::string& path_or_dash, CloudFormat format) {
  quiet_pcl();
  if (map.empty()) throw ComputationError("range map is empty: nothing written", path_or_dash);
  const pcl::PCLPointCloud2 cloud = to_cloud2(map);
  if (cloud.width == 0) throw ComputationError("range map has no finite point: nothing written", path_or_dash);
  if (format != CloudFormat::kPly) {
    // Standard output gets exactly what -o FILE writes: the header and the records, no padding.
    write_binary_output(path_or_dash, [&](std::ostream& out) {
      write_pcd(cloud, map.T_map_sensor, format == CloudFormat::kPcdAscii, out);
    });
    return;
  }
  // PLY through PCL, to a file (also for standard output).
  const auto write_to = [&](const fs::path& p) {
    pcl::PLYWriter w;
    // use_camera: the sensor's pose goes into PCL's camera element (ply_camera.hpp).
    const int rc = w.write(p.string(), cloud, pcl_origin(map), pcl_orientation(map), true, true);
    if (rc < 0) throw OutputError("cannot write the range map", path_or_dash);
    // PCL's PLY writer does not check its stream (a full disk reports success): read the file
    // back and count the points before it may replace anything.
    std::size_t points = 0;
    try {
      points = read_path(p, p.string()).size();
    } catch (const InputError&) {
    }
    if (points != cloud.width) {
      throw OutputError("writing the range map failed (disk full?)", path_or_dash);
    }
  };
  if (is_stdio(path_or_dash)) {
    const ScratchFile tmp;
    write_to(tmp.path);
    {
      std::ifstream in(tmp.path, std::ios::binary);
      std::cout << in.rdbuf() << std::flush;
    }
    if (!std::cout) throw OutputError("writing to standard output failed");
    return;
  }
  write_path_atomically(path_or_dash, write_to);
}

CloudFormat parse_cloud_format(const std::string& name) {
  if (name == "pcd") return CloudFormat::kPcdBinary;
  if (name == "pcd-ascii") return CloudFormat::kPcdAscii;
  if (name == "ply") return CloudFormat::kPly;
  throw UsageError("unknown cloud format '" + name + "' (pcd, pcd-ascii, ply)");
}

}  // namespace roverkit::io
