// libFuzzer target: the trajectory text readers (TUM and KITTI, from a stream). Bad input must
// end in a roverkit::Error; anything else escaping (std::exception, InternalError) or a sanitizer
// report is a bug. What was read must also survive a write and re-read (same pose count).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "fuzz_common.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/io/trajectory_io.hpp"

namespace {

namespace io = roverkit::io;

using roverkit::fuzz::guarded;
[[noreturn]] void bug(const std::string& what) { roverkit::fuzz::bug("fuzz_tum", what); }

// Reads `text` back with `read`; the pose count must be `expected`.
template <typename Read>
void check_reread(const std::string& format, const std::string& text, std::size_t expected,
                  Read read) {
  std::istringstream in(text);
  try {
    const std::size_t n = read(in).size();
    if (n != expected) bug(format + " re-read gave " + std::to_string(n) + " poses, not " +
                           std::to_string(expected));
  } catch (const roverkit::Error& e) {
    bug(format + " written by us is rejected: " + std::string(e.what()));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string name = "<fuzz>";

  guarded([&] {
    std::istringstream in(text);
    const roverkit::Trajectory t = io::read_tum(in, name);
    if (t.stamps.size() != t.poses.size()) bug("TUM: stamps and poses differ in number");
    // Whatever was accepted must be written back in a form the reader accepts.
    std::ostringstream out;
    io::write_tum(t, out);
    check_reread("TUM", out.str(), t.size(),
                 [](std::istream& s) { return io::read_tum(s, "<rewritten>"); });
  });
  guarded([&] {
    std::istringstream in(text);
    const roverkit::Trajectory t = io::read_kitti(in, name);
    if (t.stamps.size() != t.poses.size()) bug("KITTI: stamps and poses differ in number");
    std::ostringstream out;
    io::write_kitti(t, out);
    check_reread("KITTI", out.str(), t.size(),
                 [](std::istream& s) { return io::read_kitti(s, "<rewritten>"); });
  });
  return 0;
}
