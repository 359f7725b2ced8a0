#pragma once
/// @file A temporary directory per test, removed at the end (test output never goes into the
/// source tree).

#include <filesystem>
#include <string>
#include <vector>

namespace roverkit::testing {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  /// Writes `content` to a file in the directory and returns its path.
  std::filesystem::path write(const std::string& name, const std::string& content) const;
  /// Names of the entries in the directory (sorted), to check nothing stray was left.
  std::vector<std::string> entries() const;

 private:
  std::filesystem::path path_;
};

/// Whole content of a file.
std::string read_file(const std::filesystem::path& path);

}  // namespace roverkit::testing
