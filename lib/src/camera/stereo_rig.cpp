#include "roverkit/camera/stereo_rig.hpp"

#include <yaml-cpp/yaml.h>

#include <vector>

#include "roverkit/camera/pinhole_model.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::camera {

double StereoRig::baseline_m() const {
  return (left.T_rover_camera.translation() - right.T_rover_camera.translation()).norm();
}

Eigen::Isometry3d StereoRig::T_left_right() const {
  return left.T_rover_camera.inverse(Eigen::Isometry) * right.T_rover_camera;
}

// ---------------------------------------------------------------------------------- reading

namespace {

[[noreturn]] void fail_at(const io::YamlMap& m, const std::string& key, const std::string& msg) {
  const YAML::Node n = m.node()[key];
  throw InputError(msg, m.file(), n.IsDefined() ? io::yaml_line(n) : m.line());
}

int read_size(io::YamlMap& m, const std::string& key, const std::string& where) {
  const int v = m.get_int(key);
  if (v <= 0) fail_at(m, key, "'" + where + "' must be > 0, got " + std::to_string(v));
  return v;
}

Eigen::Matrix3d read_k(io::YamlMap& m, const std::string& where) {
  const Eigen::Matrix3d K = m.get_matrix("K", 3, 3);
  if (K(0, 1) != 0.0 || K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0) {
    fail_at(m, "K",
            "'" + where + "' must be [fx, 0, cx, 0, fy, cy, 0, 0, 1] (no skew, bottom row 0 0 1)");
  }
  if (!(K(0, 0) > 0.0) || !(K(1, 1) > 0.0)) {
    fail_at(m, "K", "'" + where + "': the focal lengths fx and fy must be > 0");
  }
  return K;
}

std::vector<double> read_distortion(io::YamlMap& m, const std::string& where) {
  std::vector<double> d = m.get_doubles("distortion");
  if (d.size() != 0 && d.size() != 4 && d.size() != 5 && d.size() != 8) {
    fail_at(m, "distortion",
            "'" + where + "' must have 0, 4, 5 or 8 numbers (k1 k2 p1 p2 [k3 [k4 k5 k6]]), got " +
                std::to_string(d.size()));
  }
  return d;
}

Eigen::Isometry3d read_pose(io::YamlMap& m, const std::string& key, const std::string& where) {
  const Eigen::Matrix4d M = m.get_matrix(key, 4, 4);
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double orthonormality =
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(orthonormality <= 1e-6)) {
    fail_at(m, key,
            "'" + where + "' is not a rigid transform (rotation not orthonormal within 1e-6)");
  }
  if (!(R.determinant() > 0.0)) {
    fail_at(m, key, "'" + where + "' is not a rigid transform (its rotation is a reflection)");
  }
  if (!((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <= 1e-9)) {
    fail_at(m, key, "'" + where + "' last row must be 0 0 0 1");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Exact enough: keep the numbers as written (bit-identical round trips); otherwise the
  // nearest rotation, so that inverse() and composition stay rigid.
  T.linear() = orthonormality <= 1e-12 ? R : nearest_rotation(R);
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

RigCamera read_camera(io::YamlMap m, const std::string& side) {
  const std::string model = m.get_string("model");
  if (model != "pinhole") {
    fail_at(m, "model", "'" + side + ".model': unsupported camera model '" + model + "' (pinhole)");
  }
  const int width = read_size(m, "width", side + ".width");
  const int height = read_size(m, "height", side + ".height");
  const Eigen::Matrix3d K = read_k(m, side + ".K");
  std::vector<double> distortion = read_distortion(m, side + ".distortion");
  RigCamera cam;
  cam.T_rover_camera = read_pose(m, "T_rover_camera", side + ".T_rover_camera");
  m.finish();
  try {
    cam.model = std::make_shared<const PinholeModel>(width, height, K, std::move(distortion));
  } catch (const InputError& e) {
    throw InputError("'" + side + "': " + e.message(), m.file(), m.line());
  }
  return cam;
}

}  // namespace

StereoRig parse_stereo_rig(const std::string& yaml_text, const std::string& name) {
  const YAML::Node root = io::load_yaml_string(yaml_text, name);
  if (!root || root.IsNull()) throw InputError("empty YAML document", name);
  io::YamlMap doc(root, name);
  StereoRig rig;
  rig.name = doc.get_string("name");
  if (rig.name.empty()) fail_at(doc, "name", "'name' must not be empty");
  rig.left = read_camera(doc.get_map("left"), "left");
  rig.right = read_camera(doc.get_map("right"), "right");
  doc.finish();
  return rig;
}

StereoRig read_stereo_rig(const std::string& path) {
  return parse_stereo_rig(io::read_input_text(path), io::display_name(path));
}

// ---------------------------------------------------------------------------------- writing

namespace {

// Numbers go out as their shortest round-trip text (plain scalars, so they read back as
// numbers): yaml-cpp's own double output prints a fixed number of digits.
template <typename Derived>
void emit_row_major(YAML::Emitter& out, const Eigen::MatrixBase<Derived>& M) {
  out << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    for (Eigen::Index c = 0; c < M.cols(); ++c) out << io::format_double(M(r, c));
  }
  out << YAML::EndSeq;
}

void emit_camera(YAML::Emitter& out, const RigCamera& cam, const std::string& side) {
  if (!cam.model) throw InternalError("stereo rig: the " + side + " camera has no model");
  const auto* pinhole = dynamic_cast<const PinholeModel*>(cam.model.get());
  if (pinhole == nullptr) {
    throw InternalError("stereo rig: cannot write camera model '" + cam.model->kind() + "' yet");
  }
  out << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << pinhole->kind();
  out << YAML::Key << "width" << YAML::Value << pinhole->width();
  out << YAML::Key << "height" << YAML::Value << pinhole->height();
  out << YAML::Key << "K" << YAML::Value;
  emit_row_major(out, pinhole->K());
  out << YAML::Key << "distortion" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const double k : pinhole->distortion()) out << io::format_double(k);
  out << YAML::EndSeq;
  out << YAML::Key << "T_rover_camera" << YAML::Value;
  emit_row_major(out, cam.T_rover_camera.matrix());
  out << YAML::EndMap;
}

}  // namespace

std::string format_stereo_rig(const StereoRig& rig) {
  if (rig.name.empty()) throw InternalError("stereo rig: the rig has no name");
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << rig.name;
  out << YAML::Key << "left" << YAML::Value;
  emit_camera(out, rig.left, "left");
  out << YAML::Key << "right" << YAML::Value;
  emit_camera(out, rig.right, "right");
  out << YAML::EndMap;
  if (!out.good()) throw InternalError("stereo rig: YAML emitter failed: " + out.GetLastError());
  return "# stereo rig (design.md \"Files\"): per camera the model, the image size [px],\n"
         "# K (row-major 3x3 [px]), distortion (OpenCV order k1 k2 p1 p2 [k3 [k4 k5 k6]]) and\n"
         "# T_rover_camera (row-major 4x4, camera optical frame -> rover frame [m])\n" +
         std::string(out.c_str()) + "\n";
}

void write_stereo_rig(const StereoRig& rig, const std::string& path) {
  const std::string text = format_stereo_rig(rig);  // fails before anything is written
  io::write_text_output(path, [&](std::ostream& os) { os << text; });
}

}  // namespace roverkit::camera
