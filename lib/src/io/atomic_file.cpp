#include "roverkit/io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <iterator>
#include <random>
#include <sstream>
#include <utility>

#include "roverkit/core/error.hpp"

namespace roverkit::io {

namespace fs = std::filesystem;

namespace {
// A unique temporary name in `dir`, after `target`'s name and keeping its extension:
// ".map.pcd.tmp1234-7.pcd".
fs::path make_temp_path(const fs::path& dir, const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  std::ostringstream name;
  name << '.' << target.filename().string() << ".tmp" << ::getpid() << '-' << counter++
       << target.extension().string();
  return dir / name.str();
}

// The directory of a path, "." for a bare name.
fs::path directory_of(const fs::path& p) {
  return p.has_parent_path() ? p.parent_path() : fs::path(".");
}

// A process's descriptor directory, /proc/<pid>/fd (what /dev/fd and /proc/self/fd resolve to).
bool is_descriptor_directory(const fs::path& dir) {
  return dir.filename() == "fd" && dir.string().rfind("/proc/", 0) == 0;
}

struct Resolved {
  fs::path path;            // the path with its symlinks followed (the path itself if none)
  bool descriptor = false;  // a link to an open descriptor (/dev/stdout, /proc/self/fd/1)
};

// Follows the symlinks of a path's last component (also a dangling one: its target is where the
// output goes), stopping at an open descriptor's link, whose target is not a path.
Resolved resolve_output(const fs::path& p) {
  Resolved r{p};
  std::error_code ec;
  for (int hop = 0; hop < 40 && fs::is_symlink(fs::symlink_status(r.path, ec)); ++hop) {
    const fs::path dir = fs::canonical(directory_of(r.path), ec);
    if (!ec && is_descriptor_directory(dir)) {
      r.descriptor = true;
      return r;
    }
    const fs::path next = fs::read_symlink(r.path, ec);
    if (ec) break;
    r.path = next.is_absolute() ? next : r.path.parent_path() / next;
  }
  return r;
}

// An existing output that is not a regular file or a directory (following symlinks), or a
// descriptor's link.
bool is_special_target(const fs::path& p) {
  const Resolved r = resolve_output(p);
  if (r.descriptor) return true;
  std::error_code ec;
  const fs::file_status st = fs::status(r.path, ec);
  return fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st);
}
}  // namespace

bool is_special_output(const std::string& path) {
  return is_stdio(path) || (!path.empty() && is_special_target(path));
}

void check_output_path(const std::string& path) {
  if (path.empty()) throw UsageError("empty output path");
  if (is_special_output(path)) return;
  const fs::path target = resolve_output(path).path;
  std::error_code ec;
  if (fs::is_directory(fs::status(target, ec))) throw UsageError("output is a directory", path);
  const fs::path dir = directory_of(target);
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) {
    if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory) {
      throw UsageError("cannot reach the output directory (" + ec.message() + ")", path);
    }
    throw UsageError("output directory does not exist", path);
  }
  if (!fs::is_directory(st)) throw UsageError("output directory is not a directory", path);
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw UsageError(std::string("output directory is not writable (") + std::strerror(errno) + ")",
                     path);
  }
}

bool is_temporary_name(const std::string& name) {
  const auto ends_with = [&](const std::string& tail) {
    return name.size() >= tail.size() &&
           name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (ends_with(".tmp")) return true;
  if (name.empty() || name[0] != '.') return false;
  for (std::size_t pos = name.find(".tmp", 1); pos != std::string::npos;
       pos = name.find(".tmp", pos + 1)) {
    if (pos + 4 < name.size() && name[pos + 4] >= '0' && name[pos + 4] <= '9') return true;
  }
  return false;
}

bool same_file(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty() || is_special_output(a) || is_special_output(b)) return false;
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec) && !ec;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ec), ec);
  if (ec) return false;
  const fs::path cb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return !ec && ca == cb;
}

void check_not_an_input(const std::string& output, const std::vector<NamedPath>& inputs) {
  for (const NamedPath& in : inputs) {
    if (same_file(output, in.path)) {
      throw UsageError("the output is an input (" + in.name + "): nothing was written", output);
    }
  }
}

AtomicFile::AtomicFile(fs::path target, bool binary) : target_(std::move(target)) {
  if (target_.empty()) throw OutputError("empty output path");
  const auto mode =
      binary ? std::ios::out | std::ios::binary | std::ios::trunc : std::ios::out | std::ios::trunc;
  if (!is_stdio(target_.string()) && is_special_target(target_)) {
    // Written straight into (opened now, so that a failed run closes it empty): the content is
    // staged in the temporary directory, since nothing may be created beside a device.
    special_.open(target_, std::ios::out | std::ios::binary | std::ios::app);
    if (!special_) {
      throw OutputError(std::string("cannot open output (") + std::strerror(errno) + ")",
                        target_.string());
    }
    std::error_code ec;
    fs::path dir = fs::temp_directory_path(ec);
    if (ec) dir = "/tmp";
    temp_ = make_temp_path(dir, target_);
  } else {
    target_ = resolve_output(target_).path;  // a symlink stays a link: its target is replaced
    if (fs::is_directory(target_)) throw OutputError("output is a directory", target_.string());
    temp_ = make_temp_path(directory_of(target_), target_);
  }
  out_.open(temp_, mode);
  if (!out_) {
    throw OutputError(std::string("cannot create output (") + std::strerror(errno) + ")",
                      target_.string());
  }
  out_.imbue(std::locale::classic());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = out_.good();
  out_.close();
  if (!ok || out_.fail()) {
    throw OutputError("writing the output failed (disk full?)", target_.string());
  }
  if (special_.is_open()) {
    std::ifstream in(temp_, std::ios::binary);
    char buffer[1 << 16];
    while (in && special_) {
      in.read(buffer, sizeof buffer);
      special_.write(buffer, in.gcount());
    }
    special_.flush();
    const bool copied = in.eof() && !in.bad() && special_.good();
    special_.close();
    std::error_code ec;
    fs::remove(temp_, ec);
    if (!copied || special_.fail())
      throw OutputError("writing the output failed", target_.string());
    committed_ = true;
    return;
  }
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) throw OutputError("cannot rename into place (" + ec.message() + ")", target_.string());
  committed_ = true;
}

void write_text_atomically(const fs::path& target,
                           const std::function<void(std::ostream&)>& writer) {
  AtomicFile file(target, false);
  writer(file.stream());
  file.commit();
}

void write_binary_atomically(const fs::path& target,
                             const std::function<void(std::ostream&)>& writer) {
  AtomicFile file(target, true);
  writer(file.stream());
  file.commit();
}

void write_path_atomically(const fs::path& target,
                           const std::function<void(const fs::path&)>& writer) {
  AtomicFile file(target, true);
  file.stream().flush();
  writer(file.temp_path());
  // The writer wrote through the path; our stream holds nothing, so commit just renames.
  std::error_code ec;
  if (!fs::exists(file.temp_path(), ec) || fs::file_size(file.temp_path(), ec) == 0) {
    throw OutputError("writer produced no output", target.string());
  }
  file.commit();
}

namespace {
void write_stdout(const std::function<void(std::ostream&)>& writer) {
  std::ostringstream buffer;  // build fully first: a failure writes nothing
  buffer.imbue(std::locale::classic());
  writer(buffer);
  std::cout << buffer.str() << std::flush;
  if (!std::cout) throw OutputError("writing to standard output failed");
}
}  // namespace

void write_text_output(const std::string& path_or_dash,
                       const std::function<void(std::ostream&)>& writer) {
  if (is_stdio(path_or_dash)) return write_stdout(writer);
  write_text_atomically(path_or_dash, writer);
}

void write_binary_output(const std::string& path_or_dash,
                         const std::function<void(std::ostream&)>& writer) {
  if (is_stdio(path_or_dash)) return write_stdout(writer);
  write_binary_atomically(path_or_dash, writer);
}

std::ifstream open_input(const fs::path& path, bool binary) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError("no such file", path.string());
  if (fs::is_directory(path, ec)) throw InputError("is a directory, not a file", path.string());
  std::ifstream in(path, binary ? std::ios::in | std::ios::binary : std::ios::in);
  if (!in) throw InputError(std::string("cannot open (") + std::strerror(errno) + ")", path.string());
  in.imbue(std::locale::classic());
  return in;
}

namespace {
// A UTF-8 byte-order mark that an editor put before a text file's first line.
std::string without_bom(std::string s) {
  if (s.rfind("\xEF\xBB\xBF", 0) == 0) s.erase(0, 3);
  return s;
}
}  // namespace

std::string read_input_text(const std::string& path_or_dash) {
  if (is_stdio(path_or_dash)) {
    return without_bom(
        {std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>()});
  }
  std::ifstream in = open_input(path_or_dash, true);
  std::string s{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputError("read error", path_or_dash);
  return without_bom(std::move(s));
}

std::string display_name(const std::string& path_or_dash) {
  return is_stdio(path_or_dash) ? std::string("<stdin>") : path_or_dash;
}

}  // namespace roverkit::io
