// PCD and PLY through PCL's io. PCL headers stay in this file (compile time, design.md).
#include "roverkit/io/range_map_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/pcd_header.hpp"
#include "roverkit/io/ply_header.hpp"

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
    if (fs_) m.sigma[i] = static_cast<float>(field_value(c, *fs_, i));
  }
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

bool looks_like_ply(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {0, 0, 0, 0};
  in.read(magic, 4);
  return in.gcount() >= 3 && std::memcmp(magic, "ply", 3) == 0;
}

RangeMap read_path(const fs::path& path, const std::string& name) {
  quiet_pcl();
  pcl::PCLPointCloud2 cloud;
  if (looks_like_ply(path)) {
    // Our own header check first: PCL's PLYReader aborts the process on some malformed files.
    std::ifstream in(path, std::ios::binary);
    const PlyHeader header = parse_ply_header(in, name);
    check_ply_size(header, fs::file_size(path), name);
    pcl::PLYReader reader;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0;
    int rc = -1;
    try {
      rc = reader.read(path.string(), cloud, origin, orientation, version, 0);
    } catch (const std::exception& e) {
      throw InputError(std::string("corrupt PLY file (") + e.what() + ")", name);
    }
    if (rc < 0) throw InputError("corrupt or unsupported PLY file", name);
  } else {
    // Our own strict header check first: it names the problem, and it keeps PCL away from
    // headers that would make it allocate or read out of bounds.
    std::ifstream in(path, std::ios::binary);
    const PcdHeader header = parse_pcd_header(in, name);
    std::uint32_t sizes[2] = {0, 0};
    if (header.data == "binary_compressed") in.read(reinterpret_cast<char*>(sizes), 8);
    check_pcd_size(header, fs::file_size(path), name, sizes[0], sizes[1]);
    in.clear();
    in.seekg(static_cast<std::streamoff>(header.header_bytes));
    check_pcd_data_start(in, name);
    int rc = -1;
    try {
      pcl::PCDReader reader;
      rc = reader.read(path.string(), cloud);
    } catch (const std::exception& e) {
      throw InputError(std::string("corrupt PCD file (") + e.what() + ")", name);
    }
    if (rc < 0) throw InputError("corrupt PCD file (PCL could not read it)", name);
  }
  return from_cloud2(cloud, name);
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
  if (format == CloudFormat::kPcdBinary && !is_stdio(path_or_dash)) {
    // Binary PCD is a text header (the one PCL's PCDWriter::writeBinary writes) and the packed
    // records: written directly, as going through PCL cost ~17 ms per hazcam map
    // (bench_stereo_sim), and checked through the stream like every atomic output.
    write_binary_atomically(path_or_dash, [&](std::ostream& out) {
      out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
      for (const auto& f : cloud.fields) out << ' ' << f.name;
      out << "\nSIZE";
      for (std::size_t i = 0; i < cloud.fields.size(); ++i) out << " 4";
      out << "\nTYPE";
      for (std::size_t i = 0; i < cloud.fields.size(); ++i) out << " F";
      out << "\nCOUNT";
      for (std::size_t i = 0; i < cloud.fields.size(); ++i) out << " 1";
      out << "\nWIDTH " << cloud.width << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << cloud.width
          << "\nDATA binary\n";
      out.write(reinterpret_cast<const char*>(cloud.data.data()), static_cast<std::streamsize>(cloud.data.size()));
    });
    return;
  }
  const auto write_to = [&](const fs::path& p) {
    int rc = -1;
    if (format == CloudFormat::kPly) {
      pcl::PLYWriter w;
      rc = w.write(p.string(), cloud, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), true,
                   false);
    } else {
      pcl::PCDWriter w;
      rc = format == CloudFormat::kPcdAscii
               ? w.writeASCII(p.string(), cloud, Eigen::Vector4f::Zero(),
                              Eigen::Quaternionf::Identity(), 9)
               : w.writeBinary(p.string(), cloud);
    }
    if (rc < 0) throw OutputError("cannot write the range map", path_or_dash);
    // PCL's ascii PCD and PLY writers do not check their stream (a full disk reports success):
    // read the file back and count the points before it may replace anything.
    if (format != CloudFormat::kPcdBinary) {
      std::size_t points = 0;
      try {
        points = read_path(p, p.string()).size();
      } catch (const InputError&) {
      }
      if (points != cloud.width) {
        throw OutputError("writing the range map failed (disk full?)", path_or_dash);
      }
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
