// libFuzzer target: the YAML readers (load_yaml_string / load_yaml_file, YamlMap, the transform
// YAML and dataset.yaml). Bad input must end in a roverkit::Error; anything else escaping (a
// yaml-cpp exception, std::exception, InternalError) or a sanitizer report is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_common.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/transform_yaml.hpp"
#include "roverkit/io/yaml.hpp"

namespace {

namespace io = roverkit::io;

using roverkit::fuzz::guarded;
using roverkit::fuzz::TempFile;
namespace fs = std::filesystem;

// Every accessor on every key, recursing into nested maps.
void exercise(io::YamlMap& m, int depth) {
  for (const std::string& k : m.keys()) {
    guarded([&] { (void)m.has(k); });
    guarded([&] { (void)m.get_double(k); });
    guarded([&] { (void)m.get_double(k, 0.5); });
    guarded([&] { (void)m.get_int(k); });
    guarded([&] { (void)m.get_int(k, 7); });
    guarded([&] { (void)m.get_bool(k); });
    guarded([&] { (void)m.get_bool(k, true); });
    guarded([&] { (void)m.get_string(k); });
    guarded([&] { (void)m.get_string(k, "x"); });
    guarded([&] { (void)m.get_doubles(k); });
    guarded([&] { (void)m.get_doubles(k, 3); });
    guarded([&] { (void)m.get_matrix(k, 2, 2); });
    guarded([&] { (void)io::yaml_line(m.get_node(k)); });
    if (depth < 4) {
      guarded([&] {
        io::YamlMap sub = m.get_map(k);
        exercise(sub, depth + 1);
      });
    }
  }
  guarded([&] { (void)m.get_double("no such key"); });
  guarded([&] { (void)m.get_string("no such key", "fallback"); });
  guarded([&] { m.finish(); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const TempFile file("input.yaml");
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string name = "<fuzz>";

  guarded([&] {
    const YAML::Node node = io::load_yaml_string(text, name);
    (void)io::yaml_line(node);
    // Unknown keys: finish() on a map none of whose keys was read.
    guarded([&] { io::YamlMap(node, name).finish(); });
    io::YamlMap m(node, name, "doc");
    exercise(m, 0);
  });
  guarded([&] { (void)io::read_transform_yaml_string(text, name); });

  // Through a file: read_dataset_info -> load_yaml_file -> read_input_text.
  file.write(text.data(), text.size());
  guarded([&] { (void)io::read_dataset_info(file.path()); });
  return 0;
}
