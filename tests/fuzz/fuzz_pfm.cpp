// libFuzzer target: the PFM disparity reader (io/image_io read_pfm, our own parser). Bad input
// must end in a roverkit::Error. What it accepts must have the size its header gives, and a grey
// image must survive write_pfm and a re-read bit for bit.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

#include "fuzz_common.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/io/image_io.hpp"

namespace {

namespace io = roverkit::io;
using roverkit::fuzz::guarded;
[[noreturn]] void bug(const std::string& what) { roverkit::fuzz::bug("fuzz_pfm", what); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  guarded([&] {
    std::istringstream in(bytes);
    const cv::Mat img = io::read_pfm(in, "input.pfm");
    if (img.empty()) bug("accepted an empty image");
    const std::size_t stored = img.total() * img.elemSize();
    if (stored > size) bug("more pixel bytes than the input has");
    if (img.type() != CV_32FC1) return;
    std::ostringstream out;
    io::write_pfm(img, out);
    std::istringstream again(out.str());
    const cv::Mat back = io::read_pfm(again, "rewritten.pfm");
    if (back.size() != img.size() || back.type() != img.type()) bug("re-read changed the size");
    for (int r = 0; r < img.rows; ++r) {
      if (std::memcmp(back.ptr(r), img.ptr(r), static_cast<std::size_t>(img.cols) * 4) != 0) {
        bug("re-read changed row " + std::to_string(r));
      }
    }
  });
  return 0;
}
