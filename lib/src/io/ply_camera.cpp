#include "roverkit/io/ply_camera.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <vector>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::io {

namespace {
constexpr const char* kNames[kPlyCameraValues] = {"view_px", "view_py", "view_pz", "x_axisx",
                                                  "x_axisy", "x_axisz", "y_axisx", "y_axisy",
                                                  "y_axisz", "z_axisx", "z_axisy", "z_axisz"};

// One binary scalar of PLY type `type` at p, as a double.
double decode_scalar(const unsigned char* p, const std::string& type, bool big_endian) {
  const int size = ply_type_size(type);
  const bool is_float =
      type == "float" || type == "float32" || type == "double" || type == "float64";
  if (!is_float) {
    return static_cast<double>(decode_ply_integer(p, size, is_signed_ply_type(type), big_endian));
  }
  unsigned char b[8] = {};
  for (int k = 0; k < size; ++k) b[k] = big_endian ? p[size - 1 - k] : p[k];  // to little endian
  if (size == 4) {
    float f = 0.f;
    std::memcpy(&f, b, 4);
    return f;
  }
  double d = 0.0;
  std::memcpy(&d, b, 8);
  return d;
}

// The double nearest the shortest decimal that reads back as f.
double shortest_decimal(float f) {
  const std::string text = format_float(f);
  double d = 0.0;
  std::from_chars(text.data(), text.data() + text.size(), d);
  return d;
}
}  // namespace

int ply_camera_slot(const std::string& property) {
  for (int i = 0; i < kPlyCameraValues; ++i)
    if (property == kNames[i]) return i;
  return -1;
}

const PlyElement* ply_pose_camera(const PlyHeader& header) {
  for (const PlyElement& e : header.elements) {
    if (e.name != "camera") continue;
    if (e.count != 1) return nullptr;
    int found = 0;
    for (const PlyProperty& p : e.properties) {
      if (p.is_list) return nullptr;
      if (ply_camera_slot(p.name) >= 0) ++found;
    }
    return found == kPlyCameraValues ? &e : nullptr;  // parse_ply_header refuses repeated names
  }
  return nullptr;
}

Eigen::Isometry3d pose_from_ply_camera(const PlyElement& camera, PlyCameraValues v,
                                       const std::string& file) {
  // Single-precision values mean their shortest decimal (PCL writes 0.22 as the float 0.22f).
  for (const PlyProperty& p : camera.properties) {
    const int slot = ply_camera_slot(p.name);
    if (slot < 0 || (p.type != "float" && p.type != "float32")) continue;
    double& x = v[static_cast<std::size_t>(slot)];
    if (std::isfinite(x)) x = shortest_decimal(static_cast<float>(x));
  }
  bool all_zero = true;
  for (const double x : v) {
    if (!std::isfinite(x)) throw InputError("PLY camera element has a non-finite value", file);
    all_zero = all_zero && x == 0.0;
  }
  if (all_zero) return Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = v[static_cast<std::size_t>(3 + 3 * r + c)];
  const double off = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off <= 1e-3) || R.determinant() < 0) {
    throw InputError(
        "PLY camera axes (x_axis*, y_axis*, z_axis*) are not a rotation (max |R R^T - I| " +
            format_double(off) + (R.determinant() < 0 ? ", det < 0" : "") + ")",
        file);
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = nearest_rotation(R);
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return T;
}

PlyCameraValues read_binary_ply_camera(std::istream& in, const PlyHeader& header,
                                       const PlyElement& camera, std::uint64_t offset,
                                       const std::string& file) {
  std::size_t bytes = 0;
  for (const PlyProperty& p : camera.properties)
    bytes += static_cast<std::size_t>(ply_type_size(p.type));
  std::vector<unsigned char> buf(bytes);
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(bytes));
  if (static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)) != bytes) {
    throw InputError("truncated PLY file: element 'camera'", file);
  }
  const bool big_endian = header.format == "binary_big_endian";
  PlyCameraValues v{};
  std::size_t at = 0;
  for (const PlyProperty& p : camera.properties) {
    const int slot = ply_camera_slot(p.name);
    if (slot >= 0)
      v[static_cast<std::size_t>(slot)] = decode_scalar(buf.data() + at, p.type, big_endian);
    at += static_cast<std::size_t>(ply_type_size(p.type));
  }
  return v;
}

}  // namespace roverkit::io
