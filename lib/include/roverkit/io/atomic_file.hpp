#pragma once
/// @file Atomic outputs (design.md: a failed or interrupted run never leaves a half-written file).
/// Each output is written to a temporary file in the target's directory, checked, then renamed
/// over the target. `-` as a path means standard output (no atomicity needed, nothing to clean).
/// A target that exists and is not a regular file (a device, a FIFO, `/dev/stdout`, or a symlink
/// to one: is_special_output) is written straight into, like `-`: nothing is created beside it or
/// renamed over it. A symlink to a regular file stays a link: its resolved target is replaced.

#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace roverkit::io {

/// A temporary file beside `target`; commit() renames it over the target, the destructor removes
/// it when commit() was not reached (an exception unwinding, a failed computation). For a special
/// target (is_special_output) the temporary file is in the system's temporary directory and
/// commit() copies it into the target, which is opened (for appending) at construction, so a
/// failed run writes nothing into it and a FIFO's reader sees the end of the file.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target, bool binary = false);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// The stream to write to (classic locale set).
  std::ostream& stream() { return out_; }
  /// The temporary path, for writers that want a file name (PCL, OpenCV). It keeps the target's
  /// extension, so format-by-extension writers choose the right format.
  const std::filesystem::path& temp_path() const { return temp_; }
  /// Flushes, checks the stream, renames the temporary file over the target. Throws OutputError.
  void commit();

 private:
  std::filesystem::path target_;  // a symlink resolved
  std::filesystem::path temp_;
  std::ofstream out_;
  std::ofstream special_;  // open on a special target
  bool committed_ = false;
};

/// Writes `target` atomically through `writer`. Throws OutputError when it cannot be written.
void write_text_atomically(const std::filesystem::path& target,
                           const std::function<void(std::ostream&)>& writer);
/// Same for binary content.
void write_binary_atomically(const std::filesystem::path& target,
                             const std::function<void(std::ostream&)>& writer);
/// For writers that need a path: `writer(temp_path)` writes the file, then it is renamed.
void write_path_atomically(const std::filesystem::path& target,
                           const std::function<void(const std::filesystem::path&)>& writer);

/// `-` -> standard output (built in full first: a failure writes nothing); anything else ->
/// write_text_atomically.
void write_text_output(const std::string& path_or_dash,
                       const std::function<void(std::ostream&)>& writer);
/// The same for binary content (-> write_binary_atomically).
void write_binary_output(const std::string& path_or_dash,
                         const std::function<void(std::ostream&)>& writer);

/// True for the path `-` (standard input or output).
inline bool is_stdio(const std::string& path) { return path == "-"; }

/// True for `-` and for an output that exists and is not a regular file or a directory, following
/// symlinks (a character device such as /dev/null, a FIFO, a socket), or is an open descriptor's
/// link (/dev/stdout, /dev/fd/N, /proc/self/fd/N): written straight into, with no temporary file,
/// no rename and no sidecar files (`<output>.config.yaml`, `.cov.csv`) next to it.
bool is_special_output(const std::string& path);

/// Checks, before any work, that `path` can be written as an output: throws UsageError naming it
/// when its directory does not exist, is not a directory or is not writable, or when a directory
/// sits at the path itself. `-` and special outputs pass; a symlink is checked at its target.
void check_output_path(const std::string& path);

/// A file name of an interrupted write: "x.png.tmp" (durable image writes, hardware.md 5) or
/// AtomicFile's ".name.tmp<pid>-<n>[.ext]".
bool is_temporary_name(const std::string& name);

/// An input of a tool as check_not_an_input sees it: its path and how the user named it
/// ("--fixed", "the dataset's odometry.csv").
struct NamedPath {
  std::string path;
  std::string name;
};

/// True when `a` and `b` name one file: the same existing file (hard and symbolic links
/// included), or, where one does not exist yet, the same path once made absolute and normal.
/// `-`, special outputs and empty paths are never the same file as anything.
bool same_file(const std::string& a, const std::string& b);

/// Throws UsageError, before any work, when `output` names one of `inputs` (same_file): a run
/// would replace what it reads ("the output is an input (--moving): nothing was written").
void check_not_an_input(const std::string& output, const std::vector<NamedPath>& inputs);

/// Opens an input for reading, with a clear InputError when missing or unreadable. `-` is not
/// handled here (see read_input_text).
std::ifstream open_input(const std::filesystem::path& path, bool binary = false);
/// The whole content of a file, or of standard input for `-`, without a leading UTF-8 byte-order
/// mark (which no binary format the readers take starts with: PNG, PFM, PCD, PLY).
std::string read_input_text(const std::string& path_or_dash);

/// A path's text for messages: `-` is shown as "<stdin>".
std::string display_name(const std::string& path_or_dash);

}  // namespace roverkit::io
