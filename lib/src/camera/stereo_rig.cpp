#include "roverkit/camera/stereo_rig.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

#include "roverkit/camera/cahv_model.hpp"
#include "roverkit/camera/cahvor_model.hpp"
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

Eigen::Isometry3d model_frame(const CameraModel& model) {
  if (const auto* c = dynamic_cast<const CahvModel*>(&model)) return c->T_frame_camera();
  if (const auto* c = dynamic_cast<const CahvorModel*>(&model)) return c->T_frame_camera();
  throw InternalError("stereo rig: a " + model.kind() + " model has no frame of its own");
}

bool frames_agree(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double& dt_m,
                  double& dr_rad) {
  dt_m = (a.translation() - b.translation()).norm();
  dr_rad = rotation_angle(a.linear().transpose() * b.linear());
  return dt_m <= kFrameToleranceM && dr_rad <= deg_to_rad(kFrameToleranceDeg);
}

RigCamera rig_camera_from_model(std::shared_ptr<const CameraModel> model) {
  if (!model) throw InternalError("rig_camera_from_model: no model");
  RigCamera cam;
  cam.T_rover_camera = model_frame(*model);
  cam.model = std::move(model);
  return cam;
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
  if (v > RigLimits::kMaxImageSidePx) {
    fail_at(m, key,
            "'" + where + "' must be at most " + std::to_string(RigLimits::kMaxImageSidePx) +
                " px, got " + std::to_string(v));
  }
  return v;
}

std::string size_text(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// A focal length [px] within RigLimits for the image (`name`: fx, fy, hs, vs).
void check_focal(const io::YamlMap& m, const std::string& key, const std::string& where,
                 const char* name, double f, int width, int height) {
  const double side = static_cast<double>(std::max(width, height));
  const double lo = RigLimits::kMinFocalPerSide * side;
  const double hi = RigLimits::kMaxFocalPerSide * side;
  if (!(f >= lo && f <= hi)) {
    fail_at(m, key,
            "'" + where + "': " + name + " = " + io::format_double(f) +
                " px is not a plausible focal length for a " + size_text(width, height) +
                " image (" + io::format_double(lo) + " to " + io::format_double(hi) + " px)");
  }
}

// A principal point coordinate [px] within RigLimits of the image centre along an axis of
// `size` pixels (`name`: cx, cy, hc, vc).
void check_centre(const io::YamlMap& m, const std::string& key, const std::string& where,
                  const char* name, double c, int size, int width, int height) {
  const double mid = 0.5 * (size - 1);
  const double reach = RigLimits::kMaxPrincipalOffset * size;
  if (!(std::abs(c - mid) <= reach)) {
    fail_at(m, key,
            "'" + where + "': " + name + " = " + io::format_double(c) + " px is not near a " +
                size_text(width, height) + " image (" + io::format_double(mid - reach) + " to " +
                io::format_double(mid + reach) + " px: within one image size of its centre)");
  }
}

// A distortion coefficient within [-limit, limit].
void check_coefficient(const io::YamlMap& m, const std::string& key, const std::string& where,
                       const std::string& name, double k, double limit) {
  if (!(std::abs(k) <= limit)) {
    fail_at(m, key,
            "'" + where + "': " + name + " = " + io::format_double(k) +
                " is outside the plausible range [-" + io::format_double(limit) + ", " +
                io::format_double(limit) + "]");
  }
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

RigCamera read_pinhole(io::YamlMap& m, const std::string& side) {
  const int width = read_size(m, "width", side + ".width");
  const int height = read_size(m, "height", side + ".height");
  const Eigen::Matrix3d K = read_k(m, side + ".K");
  check_focal(m, "K", side + ".K", "fx", K(0, 0), width, height);
  check_focal(m, "K", side + ".K", "fy", K(1, 1), width, height);
  check_centre(m, "K", side + ".K", "cx", K(0, 2), width, width, height);
  check_centre(m, "K", side + ".K", "cy", K(1, 2), height, width, height);
  std::vector<double> distortion = read_distortion(m, side + ".distortion");
  static const char* const kNames[8] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  for (std::size_t i = 0; i < distortion.size() && i < 8; ++i) {
    const bool tangential = i == 2 || i == 3;
    check_coefficient(m, "distortion", side + ".distortion", kNames[i], distortion[i],
                      tangential ? RigLimits::kMaxTangential : RigLimits::kMaxRadial);
  }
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

Eigen::Vector3d read_vector(io::YamlMap& m, const std::string& key) {
  const std::vector<double> v = m.get_doubles(key, 3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

void require_unit(io::YamlMap& m, const std::string& key, const Eigen::Vector3d& v,
                  const std::string& where) {
  if (!(v.norm() > 0.0)) fail_at(m, key, "'" + where + "' has zero length");
  if (!(std::abs(v.norm() - 1.0) <= CahvModel::kUnitTolerance)) {
    fail_at(
        m, key,
        "'" + where + "' must be a unit vector, |" + key + "| = " + io::format_double(v.norm()));
  }
}

// CAHV and CAHVOR: the model in the rover frame; T_rover_camera, when given, must agree with
// the model's own optical frame (methods.md §5.3 "Frames"), which is what the rig keeps.
RigCamera read_cahv(io::YamlMap& m, const std::string& side, bool with_or) {
  const int width = read_size(m, "width", side + ".width");
  const int height = read_size(m, "height", side + ".height");
  const Eigen::Vector3d C = read_vector(m, "C");
  const Eigen::Vector3d A = read_vector(m, "A");
  const Eigen::Vector3d H = read_vector(m, "H");
  const Eigen::Vector3d V = read_vector(m, "V");
  require_unit(m, "A", A, side + ".A");
  Eigen::Vector3d O = Eigen::Vector3d::Zero();
  Eigen::Vector3d R = Eigen::Vector3d::Zero();
  if (with_or) {
    O = read_vector(m, "O");
    R = read_vector(m, "R");
    require_unit(m, "O", O, side + ".O");
  }
  std::optional<Eigen::Isometry3d> given;
  if (m.has("T_rover_camera")) {
    given = read_pose(m, "T_rover_camera", side + ".T_rover_camera");
  }
  m.finish();
  RigCamera cam;
  try {
    if (with_or) {
      cam.model = std::make_shared<const CahvorModel>(width, height, C, A, H, V, O, R);
    } else {
      cam.model = std::make_shared<const CahvModel>(width, height, C, A, H, V);
    }
  } catch (const InputError& e) {
    throw InputError("'" + side + "': " + e.message(), m.file(), m.line());
  }
  // Plausibility of the intrinsics (RigLimits), at the lines of H, V and R.
  const CahvModel& cahv = with_or ? dynamic_cast<const CahvorModel&>(*cam.model).cahv()
                                  : dynamic_cast<const CahvModel&>(*cam.model);
  check_focal(m, "H", side + ".H", "hs", cahv.hs(), width, height);
  check_centre(m, "H", side + ".H", "hc", cahv.hc(), width, width, height);
  check_focal(m, "V", side + ".V", "vs", cahv.vs(), width, height);
  check_centre(m, "V", side + ".V", "vc", cahv.vc(), height, width, height);
  if (with_or) {
    static const char* const kNames[3] = {"r0", "r1", "r2"};
    for (int i = 0; i < 3; ++i) {
      check_coefficient(m, "R", side + ".R", kNames[i], R(i), RigLimits::kMaxRadial);
    }
  }
  cam.T_rover_camera = model_frame(*cam.model);
  if (given) {
    double dt_m = 0.0;
    double dr_rad = 0.0;
    if (!frames_agree(*given, cam.T_rover_camera, dt_m, dr_rad)) {
      std::ostringstream msg;
      msg.imbue(std::locale::classic());
      msg.precision(3);
      msg << "'" << side << ".T_rover_camera' disagrees with the " << cam.model->kind()
          << " model's own frame by " << dt_m * 1e3 << " mm and " << rad_to_deg(dr_rad)
          << " deg (at most " << kFrameToleranceM * 1e3 << " mm and " << kFrameToleranceDeg
          << " deg)";
      fail_at(m, "T_rover_camera", msg.str());
    }
  }
  return cam;
}

RigCamera read_camera(io::YamlMap m, const std::string& side) {
  const std::string model = m.get_string("model");
  if (model == "pinhole") return read_pinhole(m, side);
  if (model == "cahv") return read_cahv(m, side, false);
  if (model == "cahvor") return read_cahv(m, side, true);
  fail_at(m, "model",
          "'" + side + ".model': unsupported camera model '" + model + "' (pinhole, cahv, cahvor)");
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
  const double b = rig.baseline_m();
  if (!(b >= RigLimits::kMinBaselineM && b <= RigLimits::kMaxBaselineM)) {
    const YAML::Node right = root["right"];
    YAML::Node at = right["T_rover_camera"];
    if (!at.IsDefined()) at = right["C"];
    throw InputError("the baseline (the distance between the optical centres) is " +
                         io::format_double(b) + " m: not a plausible stereo rig (" +
                         io::format_double(RigLimits::kMinBaselineM) + " to " +
                         io::format_double(RigLimits::kMaxBaselineM) + " m)",
                     name, at.IsDefined() ? io::yaml_line(at) : io::yaml_line(right));
  }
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

void emit_vector(YAML::Emitter& out, const char* key, const Eigen::Vector3d& v) {
  out << YAML::Key << key << YAML::Value;
  emit_row_major(out, v.transpose());
}

void emit_camera(YAML::Emitter& out, const RigCamera& cam, const std::string& side) {
  if (!cam.model) throw InternalError("stereo rig: the " + side + " camera has no model");
  const CameraModel& model = *cam.model;
  out << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << model.kind();
  out << YAML::Key << "width" << YAML::Value << model.width();
  out << YAML::Key << "height" << YAML::Value << model.height();
  if (const auto* pinhole = dynamic_cast<const PinholeModel*>(&model)) {
    out << YAML::Key << "K" << YAML::Value;
    emit_row_major(out, pinhole->K());
    out << YAML::Key << "distortion" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const double k : pinhole->distortion()) out << io::format_double(k);
    out << YAML::EndSeq;
  } else {
    const CahvModel* cahv = dynamic_cast<const CahvModel*>(&model);
    const CahvorModel* cahvor = dynamic_cast<const CahvorModel*>(&model);
    if (cahvor != nullptr) cahv = &cahvor->cahv();
    if (cahv == nullptr) {
      throw InternalError("stereo rig: cannot write camera model '" + model.kind() + "'");
    }
    double dt_m = 0.0;
    double dr_rad = 0.0;
    if (!frames_agree(cam.T_rover_camera, cahv->T_frame_camera(), dt_m, dr_rad)) {
      throw InternalError("stereo rig: the " + side + " camera's T_rover_camera is " +
                          io::format_double(dt_m) + " m, " + io::format_double(dr_rad) +
                          " rad from its " + model.kind() + " model's own frame");
    }
    emit_vector(out, "C", cahv->C());
    emit_vector(out, "A", cahv->A());
    emit_vector(out, "H", cahv->H());
    emit_vector(out, "V", cahv->V());
    if (cahvor != nullptr) {
      emit_vector(out, "O", cahvor->O());
      emit_vector(out, "R", cahvor->R());
    }
  }
  out << YAML::Key << "T_rover_camera" << YAML::Value;
  emit_row_major(out, cam.T_rover_camera.matrix());
  out << YAML::EndMap;
}

constexpr const char* kCahvHeader =
    "# cahv, cahvor: C [m], A (unit), H, V [px], O (unit), R = (r0, r1, r2), in the rover frame;\n"
    "# their T_rover_camera is the model's own optical frame (origin C, z = A, x along H')\n";

bool has_cahv(const StereoRig& rig) {
  for (const RigCamera* c : {&rig.left, &rig.right}) {
    if (c->model && (c->model->kind() == "cahv" || c->model->kind() == "cahvor")) return true;
  }
  return false;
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
         std::string(has_cahv(rig) ? kCahvHeader : "") + std::string(out.c_str()) + "\n";
}

void write_stereo_rig(const StereoRig& rig, const std::string& path) {
  const std::string text = format_stereo_rig(rig);  // fails before anything is written
  io::write_text_output(path, [&](std::ostream& os) { os << text; });
}

}  // namespace roverkit::camera
