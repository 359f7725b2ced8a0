// libFuzzer target: PLY range maps through read_range_map (PCL's PLYReader behind our checks).
// Bad input must end in a roverkit::Error; a crash or sanitizer report in our code, or points
// that are not finite, are findings. PCL is not instrumented: this finds its crashes, not its
// silent overruns.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/io/range_map_io.hpp"

namespace {
using roverkit::fuzz::guarded;
using roverkit::fuzz::TempFile;
[[noreturn]] void bug(const std::string& what) { roverkit::fuzz::bug("fuzz_ply", what); }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const TempFile file("input.ply");
  file.write(data, size);
  guarded([&] {
    const roverkit::RangeMap m = roverkit::io::read_range_map(file.path().string());
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (!m.is_finite(i)) bug("a non-finite point survived reading");
    }
  });
  return 0;
}
