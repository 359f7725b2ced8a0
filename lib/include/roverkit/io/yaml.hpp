#pragma once
/// @file YAML helpers: parse errors and unknown keys are reported with the file and line.
/// Reading is through YamlMap, which records which keys were read; finish() rejects the rest.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace roverkit::io {

/// Loads a YAML file (`-` reads standard input). Throws InputError with file:line on a syntax
/// error, and when the file is missing or empty.
YAML::Node load_yaml_file(const std::string& path_or_dash);
/// Loads YAML text; `name` is used in messages.
YAML::Node load_yaml_string(const std::string& text, const std::string& name);
/// load_yaml_string, and an InputError when the text holds no document (what load_yaml_file
/// reads from a file).
YAML::Node load_yaml_document(const std::string& text, const std::string& name);

/// 1-based line of a node (0 when unknown).
int yaml_line(const YAML::Node& node);

/// A YAML mapping read key by key. Every accessor throws InputError naming the file, the line and
/// the key when the value is missing (for get) or of the wrong type or non-finite.
class YamlMap {
 public:
  /// @param context  dotted path of this map in the file, for messages ("devices.drive").
  YamlMap(YAML::Node node, std::string file, std::string context = {});

  bool has(const std::string& key) const;
  double get_double(const std::string& key);
  double get_double(const std::string& key, double fallback);
  int get_int(const std::string& key);
  int get_int(const std::string& key, int fallback);
  bool get_bool(const std::string& key);
  bool get_bool(const std::string& key, bool fallback);
  std::string get_string(const std::string& key);
  std::string get_string(const std::string& key, const std::string& fallback);
  /// A sequence of exactly `n` numbers (any n when n < 0).
  std::vector<double> get_doubles(const std::string& key, int n = -1);
  /// A row-major rows x cols matrix from a flat list of rows*cols numbers.
  Eigen::MatrixXd get_matrix(const std::string& key, int rows, int cols);
  /// A nested mapping (also marks the key read).
  YamlMap get_map(const std::string& key);
  /// The raw node (marks the key read); undefined node when absent.
  YAML::Node get_node(const std::string& key);
  /// Throws InputError for the first key that no accessor read ("unknown key 'x'").
  void finish() const;

  const std::string& file() const { return file_; }
  const YAML::Node& node() const { return node_; }
  int line() const { return yaml_line(node_); }
  /// Every key of the mapping in file order.
  std::vector<std::string> keys() const;

 private:
  YAML::Node require(const std::string& key);
  std::string where(const std::string& key) const;
  [[noreturn]] void fail(const YAML::Node& at, const std::string& msg) const;
  YAML::Node node_;
  std::string file_;
  std::string context_;
  std::set<std::string> read_;
};

/// Parses a YAML scalar strictly as a finite double (throws InputError with file:line).
double yaml_to_double(const YAML::Node& node, const std::string& what, const std::string& file);

/// Emitter set up for roverkit's YAML: block style, doubles with 17 significant digits.
void configure_emitter(YAML::Emitter& out);

}  // namespace roverkit::io
