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

#include "roverkit/core/error.hpp"

namespace roverkit::io {

namespace fs = std::filesystem;

namespace {
// A unique temporary name beside the target, keeping its extension: ".map.pcd.tmp1234-7.pcd".
fs::path make_temp_path(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::ostringstream name;
  name << '.' << target.filename().string() << ".tmp" << ::getpid() << '-' << counter++
       << target.extension().string();
  return dir / name.str();
}
}  // namespace

AtomicFile::AtomicFile(fs::path target, bool binary)
    : target_(std::move(target)), temp_(make_temp_path(target_)) {
  if (target_.empty()) throw OutputError("empty output path");
  if (fs::is_directory(target_)) throw OutputError("output is a directory", target_.string());
  out_.open(temp_, binary ? std::ios::out | std::ios::binary | std::ios::trunc
                          : std::ios::out | std::ios::trunc);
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

void write_text_output(const std::string& path_or_dash,
                       const std::function<void(std::ostream&)>& writer) {
  if (is_stdio(path_or_dash)) {
    std::ostringstream buffer;  // build fully first: a failure writes nothing
    buffer.imbue(std::locale::classic());
    writer(buffer);
    std::cout << buffer.str() << std::flush;
    if (!std::cout) throw OutputError("writing to standard output failed");
    return;
  }
  write_text_atomically(path_or_dash, writer);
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

std::string read_input_text(const std::string& path_or_dash) {
  if (is_stdio(path_or_dash)) {
    std::string s{std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>()};
    return s;
  }
  std::ifstream in = open_input(path_or_dash, true);
  std::string s{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputError("read error", path_or_dash);
  return s;
}

std::string display_name(const std::string& path_or_dash) {
  return is_stdio(path_or_dash) ? std::string("<stdin>") : path_or_dash;
}

}  // namespace roverkit::io
