// libFuzzer target: PLY range maps through read_range_map (PCL's PLYReader behind our checks).
// Bad input must end in a roverkit::Error; a crash or sanitizer report in our code, or points
// that are not finite, or a sensor pose that is not rigid, are findings. PCL is not instrumented:
// this finds its crashes, not its silent overruns.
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
    // The camera element's pose (io/ply_camera) is a finite rigid transform.
    const Eigen::Matrix3d R = m.T_map_sensor.linear();
    if (!m.T_map_sensor.matrix().allFinite() ||
        (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
        !(R.determinant() > 0.0)) {
      bug("the sensor pose read is not a finite rotation and translation");
    }
  });
  return 0;
}
