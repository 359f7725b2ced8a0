#pragma once
// Shared by the libFuzzer targets: what counts as an expected rejection, how a target reports a
// broken property, and the per-process scratch file for readers that take a path.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "roverkit/core/error.hpp"

namespace roverkit::fuzz {

// Runs `f`; an expected rejection (a roverkit::Error) is swallowed. InternalError is a failed
// invariant, i.e. a bug, so it escapes like any other exception and libFuzzer reports it.
template <typename F>
void guarded(F&& f) {
  try {
    f();
  } catch (const roverkit::InternalError&) {
    throw;
  } catch (const roverkit::Error&) {
  }
}

// A property of the code under test failed: say which, then abort (libFuzzer reports it).
[[noreturn]] inline void bug(const char* target, const std::string& what) {
  std::fprintf(stderr, "%s: BUG: %s\n", target, what.c_str());
  std::abort();
}

// A per-process file for the readers that take a path, in $TMPDIR (scripts/fuzz points it at its
// scratch directory); removed at exit.
class TempFile {
 public:
  explicit TempFile(const std::string& stem_and_extension)
      : path_(std::filesystem::temp_directory_path() /
              ("roverkit-fuzz-" + std::to_string(::getpid()) + "-" + stem_and_extension)) {}
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::filesystem::path& path() const { return path_; }
  void write(const void* data, std::size_t size) const {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) bug("fuzz", "cannot write " + path_.string());  // the harness failed, not the code
  }

 private:
  std::filesystem::path path_;
};

}  // namespace roverkit::fuzz
