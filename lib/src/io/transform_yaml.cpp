#include "roverkit/io/transform_yaml.hpp"

#include <charconv>
#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::io {

namespace {
// "T_fixed_moving" -> ("fixed", "moving"). Frame names may not contain '_' except as separator.
bool split_transform_key(const std::string& key, std::string& to, std::string& from) {
  if (key.size() < 5 || key.compare(0, 2, "T_") != 0) return false;
  const std::size_t sep = key.find('_', 2);
  if (sep == std::string::npos || sep == 2 || sep + 1 >= key.size()) return false;
  if (key.find('_', sep + 1) != std::string::npos) return false;
  to = key.substr(2, sep - 2);
  from = key.substr(sep + 1);
  return true;
}
}  // namespace

TransformRecord read_transform_yaml_string(const std::string& text, const std::string& name) {
  YamlMap doc(load_yaml_string(text, name), name);
  TransformRecord rec;
  std::string key;
  for (const std::string& k : doc.keys()) {
    std::string to, from;
    if (!split_transform_key(k, to, from)) continue;
    if (!key.empty()) {
      throw InputError("more than one transform key ('" + key + "', '" + k + "')", name,
                       yaml_line(doc.node()[k]));
    }
    key = k;
    rec.to_frame = to;
    rec.from_frame = from;
  }
  if (key.empty()) throw InputError("no T_<to>_<from> key (e.g. T_fixed_moving)", name);
  const YAML::Node tnode = doc.node()[key];
  const Eigen::MatrixXd M = doc.get_matrix(key, 4, 4);
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-6) ||
      !(R.determinant() > 0)) {
    throw InputError("'" + key + "' is not a rigid transform (rotation not orthonormal)", name,
                     yaml_line(tnode));
  }
  if (!((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <= 1e-9)) {
    throw InputError("'" + key + "' last row must be 0 0 0 1", name, yaml_line(tnode));
  }
  rec.T.linear() = nearest_rotation(R);
  rec.T.translation() = M.topRightCorner<3, 1>();
  if (doc.has("covariance")) {
    const Matrix6d C = doc.get_matrix("covariance", 6, 6);
    const YAML::Node cnode = doc.node()["covariance"];
    if (!((C - C.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * std::max(1.0, C.cwiseAbs().maxCoeff())))
      throw InputError("'covariance' is not symmetric", name, yaml_line(cnode));
    if (!(C.diagonal().minCoeff() >= 0))
      throw InputError("'covariance' has a negative variance", name, yaml_line(cnode));
    rec.covariance = C;
  } else {
    doc.get_node("covariance");
  }
  const YAML::Node diag = doc.get_node("diagnostics");
  if (diag.IsDefined() && !diag.IsNull()) {
    if (!diag.IsMap()) throw InputError("'diagnostics' must be a mapping", name, yaml_line(diag));
    for (const auto& kv : diag) {
      if (kv.second.IsScalar()) rec.diagnostics.emplace_back(kv.first.Scalar(), kv.second.Scalar());
    }
  }
  // Other top-level keys are allowed only as the tool's extras: keep this strict (unknown keys
  // are errors), except for "tool" and "version" that writers add.
  doc.get_node("tool");
  doc.get_node("version");
  doc.finish();
  return rec;
}

TransformRecord read_transform_yaml(const std::string& path_or_dash) {
  return read_transform_yaml_string(read_input_text(path_or_dash), display_name(path_or_dash));
}

namespace {
// A diagnostics value as a YAML scalar: numbers, booleans and plain words as they are,
// anything else double-quoted so that the file always reads back.
std::string yaml_scalar(const std::string& v) {
  const bool plain = !v.empty() && v.find_first_of(":#{}[],&*!|>'\"%@`\\\n\t") == std::string::npos &&
                     v.front() != ' ' && v.back() != ' ' && v.front() != '-';
  double ignored = 0;
  if (plain || (!v.empty() && std::from_chars(v.data(), v.data() + v.size(), ignored).ptr == v.data() + v.size())) {
    return v;
  }
  std::string q = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') q += '\\';
    if (c == '\n') { q += "\\n"; continue; }
    q += c;
  }
  return q + "\"";
}
}  // namespace

std::string transform_yaml_string(const TransformRecord& rec) {
  for (const std::string* f : {&rec.to_frame, &rec.from_frame}) {
    if (f->empty() || f->find('_') != std::string::npos) {
      throw InternalError("frame name '" + *f + "' must be non-empty and without '_'");
    }
  }
  std::ostringstream out;
  out.imbue(std::locale::classic());
  const std::string key = "T_" + rec.to_frame + "_" + rec.from_frame;
  out << "# " << key << ": row-major 4x4, maps a point in frame '" << rec.from_frame
      << "' into frame '" << rec.to_frame << "'\n";
  out << key << ": [";
  const Eigen::Matrix4d M = rec.T.matrix();
  for (int i = 0; i < 16; ++i) {
    out << (i ? ", " : "") << format_double(M(i / 4, i % 4));
  }
  out << "]\n";
  if (rec.covariance) {
    out << "# covariance: 6x6 row-major, order x y z roll pitch yaw [m^2, m rad, rad^2]\n";
    out << "covariance: [";
    for (int i = 0; i < 36; ++i) out << (i ? ", " : "") << format_double((*rec.covariance)(i / 6, i % 6));
    out << "]\n";
  }
  if (!rec.diagnostics.empty()) {
    out << "diagnostics:\n";
    for (const auto& [k, v] : rec.diagnostics) out << "  " << k << ": " << yaml_scalar(v) << '\n';
  }
  return out.str();
}

void write_transform_yaml(const TransformRecord& rec, const std::string& path_or_dash) {
  const std::string text = transform_yaml_string(rec);
  write_text_output(path_or_dash, [&](std::ostream& out) { out << text; });
}

}  // namespace roverkit::io
