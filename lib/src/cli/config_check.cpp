#include "roverkit/cli/config_check.hpp"

#include <algorithm>
#include <map>
#include <system_error>
#include <vector>

#include "roverkit/cli/drive_rover.hpp"
#include "roverkit/cli/evaluate_trajectory.hpp"
#include "roverkit/cli/fuse_odometry.hpp"
#include "roverkit/cli/options.hpp"
#include "roverkit/cli/register.hpp"
#include "roverkit/cli/stereo2range.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::cli {

namespace fs = std::filesystem;

namespace {

// The tools that write a resolved configuration, by the name its first line gives.
using ConfigCheck = void (*)(const std::string& text, const std::string& file);
const std::map<std::string, ConfigCheck>& config_tools() {
  static const std::map<std::string, ConfigCheck> tools = {
      {"drive-rover", check_drive_rover_config},
      {"evaluate-trajectory", check_evaluate_trajectory_config},
      {"fuse-odometry", check_fuse_odometry_config},
      {"register", check_register_config},
      {"stereo2range", check_stereo2range_config}};
  return tools;
}

}  // namespace

std::string check_resolved_config(const std::string& text, const std::string& file) {
  const std::string first_line = kResolvedConfigLine;
  if (text.rfind(first_line, 0) != 0) {
    throw InputError("a resolved configuration starts with '" + first_line +
                         "<tool> <version>', which names the tool whose options it holds",
                     file, 1);
  }
  const std::string rest = text.substr(first_line.size());
  const std::string tool = rest.substr(0, rest.find_first_of(" \n"));
  const auto it = config_tools().find(tool);
  if (it == config_tools().end()) {
    std::string known;
    for (const auto& entry : config_tools()) known += (known.empty() ? "" : ", ") + entry.first;
    throw InputError("a resolved configuration of '" + io::printable_snippet(tool) +
                         "', not a tool of this build (" + known + ")",
                     file, 1);
  }
  it->second(text, file);
  return tool;
}

io::DatasetCheckReport check_dataset_and_configs(const fs::path& dir) {
  io::DatasetCheckReport report = io::check_dataset(dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return report;  // the check said so
  // Beside dataset.yaml and in its subdirectories: a tool's record goes beside its output, and
  // -o may put that in maps/ (stereo2range -o DIR/maps/000003.pcd writes
  // maps/000003.pcd.config.yaml). Hidden names are temporary files of atomic writes (the check
  // reports those); hidden directories are not the dataset's.
  std::vector<fs::path> configs;
  for (fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec),
       end;
       !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code type_ec;
    if (name[0] == '.') {
      if (it->is_directory(type_ec)) it.disable_recursion_pending();
      continue;
    }
    if (io::ends_with(name, ".config.yaml") && it->is_regular_file(type_ec))
      configs.push_back(it->path());
  }
  if (ec) {
    report.problems.push_back(
        {dir.string(), 0, "cannot list the dataset for its *.config.yaml (" + ec.message() + ")"});
  }
  std::sort(configs.begin(), configs.end());
  for (const fs::path& path : configs) {
    try {
      check_resolved_config(io::read_input_text(path.string()), path.string());
    } catch (const InputError& e) {
      report.problems.push_back(
          {e.file().empty() ? path.string() : e.file(), e.line(), e.message()});
    }
  }
  return report;
}

}  // namespace roverkit::cli
