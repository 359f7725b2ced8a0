#include "roverkit/io/yaml.hpp"

#include <algorithm>
#include <string_view>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::io {

namespace {

// The 1-based line where a second YAML document starts, 0 when there is one document. A line
// that begins with "---" and then a blank or its end is a document marker wherever it stands
// (YAML 1.2 forbids it inside scalars); the first document may open with one. A text scan:
// YAML::LoadAll would build every document of a hostile stream of markers.
int second_document_line(const std::string& text) {
  bool content = false;  // something other than blanks, comments and directives so far
  int markers = 0, line = 1;
  for (std::size_t i = 0; i < text.size(); ++line) {
    const std::size_t end = std::min(text.find('\n', i), text.size());
    const std::string_view l(text.data() + i, end - i);
    const bool marker = l.size() >= 3 && l.compare(0, 3, "---") == 0 &&
                        (l.size() == 3 || l[3] == ' ' || l[3] == '\t' || l[3] == '\r');
    if (marker) {
      if (content || markers > 0) return line;
      ++markers;
    } else {
      const std::size_t first = l.find_first_not_of(" \t\r");
      if (first != std::string_view::npos && l[first] != '#' && l[first] != '%') content = true;
    }
    i = end + 1;
  }
  return 0;
}

}  // namespace

YAML::Node load_yaml_string(const std::string& text, const std::string& name) {
  // One document: a second one after `---` would be ignored by YAML::Load (and with it
  // whatever its author meant to set).
  if (const int line = second_document_line(text)) {
    throw InputError("more than one YAML document (a second one starts at '---')", name, line);
  }
  try {
    YAML::Node node = YAML::Load(text);
    return node;
  } catch (const YAML::Exception& e) {
    // e.msg is the bare message; the mark is 0-based.
    throw InputError("invalid YAML (" + e.msg + ")", name, e.mark.line >= 0 ? e.mark.line + 1 : 0);
  }
}

YAML::Node load_yaml_document(const std::string& text, const std::string& name) {
  YAML::Node node = load_yaml_string(text, name);
  if (!node || node.IsNull()) throw InputError("empty YAML document", name);
  return node;
}

YAML::Node load_yaml_file(const std::string& path_or_dash) {
  return load_yaml_document(read_input_text(path_or_dash), display_name(path_or_dash));
}

int yaml_line(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

double yaml_to_double(const YAML::Node& node, const std::string& what, const std::string& file) {
  if (!node.IsScalar()) throw InputError(what + ": expected a number", file, yaml_line(node));
  const std::string& s = node.Scalar();
  // YAML spells infinities and NaN .inf/.nan; they are never valid roverkit values.
  return parse_double(s, what, file, yaml_line(node), false);
}

YamlMap::YamlMap(YAML::Node node, std::string file, std::string context)
    : node_(std::move(node)), file_(std::move(file)), context_(std::move(context)) {
  if (!node_.IsMap()) {
    throw InputError((context_.empty() ? std::string("document") : "'" + context_ + "'") +
                         " must be a mapping of keys to values",
                     file_, yaml_line(node_));
  }
  // yaml-cpp accepts repeated keys and lookups see only the first: reject them.
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    if (kv.first.IsScalar() && !seen.insert(kv.first.Scalar()).second) {
      fail(kv.first, "duplicate key '" + where(kv.first.Scalar()) + "'");
    }
  }
}

std::string YamlMap::where(const std::string& key) const {
  return context_.empty() ? key : context_ + "." + key;
}

void YamlMap::fail(const YAML::Node& at, const std::string& msg) const {
  throw InputError(msg, file_, at.IsDefined() ? yaml_line(at) : yaml_line(node_));
}

bool YamlMap::has(const std::string& key) const {
  const YAML::Node n = node_[key];
  return n.IsDefined() && !n.IsNull();
}

YAML::Node YamlMap::require(const std::string& key) {
  read_.insert(key);
  YAML::Node n = node_[key];
  if (!n.IsDefined() || n.IsNull()) fail(node_, "missing key '" + where(key) + "'");
  return n;
}

double YamlMap::get_double(const std::string& key) {
  return yaml_to_double(require(key), "'" + where(key) + "'", file_);
}
double YamlMap::get_double(const std::string& key, double fallback) {
  read_.insert(key);
  return has(key) ? get_double(key) : fallback;
}

int YamlMap::get_int(const std::string& key) {
  const YAML::Node n = require(key);
  if (!n.IsScalar()) fail(n, "'" + where(key) + "': expected an integer");
  const auto v = parse_int(n.Scalar(), "'" + where(key) + "'", file_, yaml_line(n));
  if (v < INT32_MIN || v > INT32_MAX) fail(n, "'" + where(key) + "': integer out of range");
  return static_cast<int>(v);
}
int YamlMap::get_int(const std::string& key, int fallback) {
  read_.insert(key);
  return has(key) ? get_int(key) : fallback;
}

bool YamlMap::get_bool(const std::string& key) {
  const YAML::Node n = require(key);
  if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "yes" || s == "on" || s == "1") return true;
    if (s == "false" || s == "False" || s == "no" || s == "off" || s == "0") return false;
  }
  fail(n, "'" + where(key) + "': expected true or false");
}
bool YamlMap::get_bool(const std::string& key, bool fallback) {
  read_.insert(key);
  return has(key) ? get_bool(key) : fallback;
}

std::string YamlMap::get_string(const std::string& key) {
  const YAML::Node n = require(key);
  if (!n.IsScalar()) fail(n, "'" + where(key) + "': expected a string");
  return n.Scalar();
}
std::string YamlMap::get_string(const std::string& key, const std::string& fallback) {
  read_.insert(key);
  return has(key) ? get_string(key) : fallback;
}

std::vector<double> YamlMap::get_doubles(const std::string& key, int n) {
  const YAML::Node node = require(key);
  if (!node.IsSequence()) fail(node, "'" + where(key) + "': expected a list of numbers");
  if (n >= 0 && node.size() != static_cast<std::size_t>(n)) {
    fail(node, "'" + where(key) + "': expected " + std::to_string(n) + " numbers, got " +
                   std::to_string(node.size()));
  }
  std::vector<double> v;
  v.reserve(node.size());
  for (std::size_t i = 0; i < node.size(); ++i) {
    v.push_back(yaml_to_double(node[i], "'" + where(key) + "'[" + std::to_string(i) + "]", file_));
  }
  return v;
}

Eigen::MatrixXd YamlMap::get_matrix(const std::string& key, int rows, int cols) {
  const std::vector<double> v = get_doubles(key, rows * cols);
  Eigen::MatrixXd M(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) M(r, c) = v[static_cast<std::size_t>(r * cols + c)];
  return M;
}

YamlMap YamlMap::get_map(const std::string& key) { return YamlMap(require(key), file_, where(key)); }

YAML::Node YamlMap::get_node(const std::string& key) {
  read_.insert(key);
  return node_[key];
}

std::vector<std::string> YamlMap::keys() const {
  std::vector<std::string> k;
  for (const auto& kv : node_) {
    k.push_back(kv.first.IsScalar() ? kv.first.Scalar() : std::string("?"));
  }
  return k;
}

void YamlMap::finish() const {
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) fail(kv.first, "keys must be plain names");
    const std::string& k = kv.first.Scalar();
    if (read_.count(k) == 0) fail(kv.first, "unknown key '" + where(k) + "'");
  }
}

void configure_emitter(YAML::Emitter& out) {
  out.SetDoublePrecision(17);
  out.SetFloatPrecision(9);
}

}  // namespace roverkit::io
