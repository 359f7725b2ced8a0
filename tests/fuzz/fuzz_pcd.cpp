// libFuzzer target: PCD range maps. Each input goes through our strict header checks
// (parse_pcd_header on a stream, check_pcd_size, check_pcd_data_start) and through the full
// read_range_map(path), which repeats them and hands the file to PCL's PCDReader. Bad input must
// end in a roverkit::Error; anything else escaping (std::exception, InternalError) or a sanitizer
// report is a bug.
//
// PCL is not instrumented, so ASan cannot see it overrun its buffers. Our checks exist so that
// PCL only gets headers it reads exactly as we do; when they accept a file, PCL's own header
// reader must agree with ours (fields, sizes, offsets, point count, data offset and type), or
// PCL could lay out and index the data differently from what we checked: that disagreement is
// reported as a bug. For binary data it also decodes x, y, z itself (LZF included) and compares
// them with what read_range_map returns. PLY input (a "ply" magic) is not fuzzed: it would only
// exercise PCL's PLY parser.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include "fuzz_common.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/core/range_map.hpp"
#include "roverkit/io/pcd_header.hpp"
#include "roverkit/io/range_map_io.hpp"

namespace {

namespace io = roverkit::io;

using roverkit::fuzz::guarded;
using roverkit::fuzz::TempFile;
[[noreturn]] void bug(const std::string& what) { roverkit::fuzz::bug("fuzz_pcd", what); }
namespace fs = std::filesystem;

// PCL's reading of the header must be ours (see the top of the file).
void check_pcl_agrees(const io::PcdHeader& h, const std::string& path) {
  pcl::PCLPointCloud2 c;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, type = -1;
  unsigned int data_idx = 0;
  if (pcl::PCDReader().readHeader(path, c, origin, orientation, version, type, data_idx) < 0) {
    return;  // PCL rejects it: read_range_map turns that into an InputError
  }
  const auto expect = [](bool ok, const std::string& what) {
    if (!ok) bug("PCL reads the header differently: " + what);
  };
  const int our_type = h.data == "ascii" ? 0 : h.data == "binary" ? 1 : 2;
  expect(type == our_type, "DATA type " + std::to_string(type) + " vs " + h.data);
  expect(data_idx == h.header_bytes, "data offset " + std::to_string(data_idx) + " vs " +
                                         std::to_string(h.header_bytes));
  expect(c.width == h.width && c.height == h.height, "WIDTH or HEIGHT");
  expect(c.point_step == h.point_step(), "point step " + std::to_string(c.point_step) + " vs " +
                                             std::to_string(h.point_step()));
  expect(c.data.size() == h.points * h.point_step(), "data size");
  expect(c.fields.size() == h.fields.size(), "number of fields");
  std::uint64_t offset = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    const pcl::PCLPointField& f = c.fields[i];
    const io::PcdField& g = h.fields[i];
    expect(f.name == g.name && f.count == static_cast<std::uint32_t>(g.count) &&
               f.offset == offset && pcl::getFieldSize(f.datatype) == g.size &&
               pcl::getFieldType(f.datatype) == g.type,
           "field " + std::to_string(i));
    offset += static_cast<std::uint64_t>(g.size) * static_cast<std::uint64_t>(g.count);
  }
}

// LZF (liblzf's format, as PCL writes it): the uncompressed bytes, or false when corrupt.
bool lzf_decompress(const std::uint8_t* in, std::size_t in_len, std::vector<std::uint8_t>& out,
                    std::size_t out_len) {
  out.clear();
  std::size_t i = 0;
  while (i < in_len) {
    const unsigned ctrl = in[i++];
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (i + len > in_len || out.size() + len > out_len) return false;
      out.insert(out.end(), in + i, in + i + len);
      i += len;
    } else {  // a back reference
      std::size_t len = ctrl >> 5;
      std::size_t back = (ctrl & 0x1f) << 8;
      if (len == 7) {
        if (i >= in_len) return false;
        len += in[i++];
      }
      if (i >= in_len) return false;
      back += in[i++] + 1;
      len += 2;
      if (back > out.size() || out.size() + len > out_len) return false;
      for (std::size_t k = 0; k < len; ++k) out.push_back(out[out.size() - back]);
    }
  }
  return out.size() == out_len;
}

// For binary and binary_compressed data, decodes x, y, z from the file ourselves and checks
// read_range_map returned exactly the finite ones (RangeMap::is_finite), in order.
void check_points(const io::PcdHeader& h, const std::uint8_t* data, const roverkit::RangeMap& m) {
  const std::size_t n = static_cast<std::size_t>(h.points);
  if (n == 0) {
    if (!m.empty()) bug("points read from a file with POINTS 0");
    return;
  }
  std::vector<std::uint8_t> soa;
  const std::uint8_t* body = data + h.header_bytes;
  if (h.data == "binary_compressed") {
    std::uint32_t sizes[2];
    std::memcpy(sizes, body, 8);
    if (!lzf_decompress(body + 8, sizes[0], soa, sizes[1])) {
      bug("PCL accepted compressed data our decoder finds corrupt");
    }
    body = soa.data();
  }
  // Where element 0 of field f of point i is.
  std::vector<std::size_t> field_offset, field_start;
  std::size_t offset = 0, start = 0;
  for (const io::PcdField& f : h.fields) {
    field_offset.push_back(offset);
    field_start.push_back(start);
    offset += static_cast<std::size_t>(f.size * f.count);
    start += static_cast<std::size_t>(f.size * f.count) * n;
  }
  const auto value = [&](std::size_t f, std::size_t i) {
    const std::size_t bytes = static_cast<std::size_t>(h.fields[f].size * h.fields[f].count);
    const std::uint8_t* p = h.data == "binary" ? body + i * h.point_step() + field_offset[f]
                                               : body + field_start[f] + i * bytes;
    if (h.fields[f].size == 8) {
      double d;
      std::memcpy(&d, p, 8);
      return static_cast<float>(d);
    }
    float v;
    std::memcpy(&v, p, 4);
    return v;
  };
  std::size_t axis[3];
  for (int a = 0; a < 3; ++a) {
    const char* name = a == 0 ? "x" : a == 1 ? "y" : "z";
    for (std::size_t f = 0; f < h.fields.size(); ++f) {
      if (h.fields[f].name == name) {
        axis[a] = f;
        break;
      }
    }
  }
  // Float intensity and sigma fields also decide whether a point is kept (RangeMap::is_finite);
  // integer ones are always finite.
  std::vector<std::size_t> float_extras;
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    if ((h.fields[f].name == "intensity" || h.fields[f].name == "sigma") && h.fields[f].type == 'F') {
      float_extras.push_back(f);
    }
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float p[3] = {value(axis[0], i), value(axis[1], i), value(axis[2], i)};
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    bool extras_finite = true;
    for (const std::size_t f : float_extras) extras_finite = extras_finite && std::isfinite(value(f, i));
    if (!extras_finite) continue;
    if (kept >= m.size()) bug("read_range_map dropped a finite point");
    const auto col = static_cast<Eigen::Index>(kept++);
    for (int a = 0; a < 3; ++a) {
      if (!(m.points(a, col) == p[a])) {
        bug("point " + std::to_string(i) + " reads differently from the file's bytes");
      }
    }
  }
  if (kept != m.size()) bug("read_range_map returned points the file does not have");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool pcl_quiet = [] {  // PCL is called directly here, before range_map_io does it
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)pcl_quiet;
  static const TempFile file("input.pcd");
  const std::string bytes(reinterpret_cast<const char*>(data), size);

  // 1. The header checks, on a stream.
  io::PcdHeader header;
  bool header_ok = false;
  guarded([&] {
    std::istringstream in(bytes, std::ios::in | std::ios::binary);
    const io::PcdHeader h = io::parse_pcd_header(in, "<fuzz>");
    if (h.header_bytes == 0 || h.header_bytes > size) bug("header_bytes outside the input");
    if (h.fields.empty() || h.point_step() == 0) bug("accepted a header without fields");
    if (h.width * h.height != h.points) bug("accepted WIDTH x HEIGHT != POINTS");
    std::uint32_t sizes[2] = {0, 0};
    if (h.data == "binary_compressed" && size - h.header_bytes >= 8) {
      std::memcpy(sizes, data + h.header_bytes, 8);
    }
    io::check_pcd_size(h, size, "<fuzz>", sizes[0], sizes[1]);
    in.clear();
    in.seekg(static_cast<std::streamoff>(h.header_bytes));
    io::check_pcd_data_start(in, "<fuzz>");
    header = h;
    header_ok = true;
  });

  // 2. The whole reader, from a file.
  if (size >= 3 && std::memcmp(data, "ply", 3) == 0) return 0;
  file.write(data, size);
  if (header_ok) check_pcl_agrees(header, file.path().string());
  guarded([&] {
    const roverkit::RangeMap m = io::read_range_map(file.path().string());
    if (!header_ok) bug("read_range_map accepted a file whose header check fails");
    if (m.size() > header.points) bug("more points read than the header promises");
    m.check_consistent();
    if (!m.points.allFinite()) bug("a non-finite point survived reading");
    if (header.data != "ascii") check_points(header, data, m);
  });
  return 0;
}
