#pragma once
/// @file Resolved configurations (`<output>.config.yaml`, design.md "Tools") read as the tool
/// that wrote them reads `--config`, with its checks of the option values: inspect-file on one
/// file, and the dataset check of `drive-rover --check DIR` and `inspect-file DIR` on those in a
/// dataset directory. In cli (not io) because it runs the tools' option tables.

#include <filesystem>
#include <string>

#include "roverkit/io/dataset_check.hpp"

namespace roverkit::cli {

/// Checks a resolved configuration (`text`, named `file` in messages) as the tool its first
/// line names ("# resolved configuration of <tool> <version> ...") reads it: that tool's
/// check_<tool>_config. Returns the tool's name. Throws InputError: no such first line, a tool
/// not of this build, or what the tool refuses (its own message, with file:line where known).
std::string check_resolved_config(const std::string& text, const std::string& file);

/// io::check_dataset, then every resolved configuration in the dataset directory and its
/// subdirectories (`*.config.yaml`: drive-rover.config.yaml, maps.config.yaml of stereo2range
/// --dataset, registration.csv.config.yaml of register --dataset, maps/000003.pcd.config.yaml of
/// stereo2range -o DIR/maps/000003.pcd, ...; hidden names skipped), in path order, by
/// check_resolved_config: one that is refused or unreadable is a problem naming the file (and
/// line), after the others. In maps/ such a file is a record, not a stray map.
io::DatasetCheckReport check_dataset_and_configs(const std::filesystem::path& dir);

}  // namespace roverkit::cli
