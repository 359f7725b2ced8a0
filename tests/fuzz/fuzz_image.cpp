// libFuzzer target: image reading (io/image_io read_image: OpenCV's decoders behind our checks,
// with the decoder's own stderr folded into our error). Bad input must end in a roverkit::Error;
// what is accepted must be a non-empty 8- or 16-bit image. OpenCV is not instrumented: this
// finds its crashes and exceptions that escape, not its silent overruns.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "roverkit/io/image_io.hpp"

namespace {
using roverkit::fuzz::guarded;
using roverkit::fuzz::TempFile;
[[noreturn]] void bug(const std::string& what) { roverkit::fuzz::bug("fuzz_image", what); }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const TempFile file("input.png");
  file.write(data, size);
  guarded([&] {
    const cv::Mat img = roverkit::io::read_image(file.path().string());
    if (img.empty()) bug("accepted an empty image");
    if (img.depth() != CV_8U && img.depth() != CV_16U) bug("unexpected pixel depth");
  });
  return 0;
}
