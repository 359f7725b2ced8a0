#pragma once
/// @file A stereo pair source (hardware.md §1, §3). Backends: `sim` (renders the simulated world
/// from the true pose), later `v4l2`, `aravis`, `replay`.

#include <cstdint>
#include <opencv2/core/mat.hpp>

#include "roverkit/devices/device.hpp"

namespace roverkit::devices {

struct Frame {
  cv::Mat image;                    ///< CV_8UC1 or CV_16UC1
  std::int64_t t_mono_ns = 0;       ///< stamp on the monotonic clock
  std::uint64_t sequence = 0;       ///< frame counter of the camera (gaps are dropped frames)
  bool t_is_exposure_start = true;  ///< else the stamp marks the end of the frame
};

struct StereoFrame {
  Frame left;
  Frame right;
  std::int64_t skew_ns = 0;         ///< right stamp minus left stamp
};

class StereoSource : public Device {
 public:
  /// A pair exposed no earlier than `not_before_mono_ns` (stale frames are discarded); throws
  /// ComputationError after `timeout_s` without one.
  virtual StereoFrame grab(std::int64_t not_before_mono_ns, double timeout_s) = 0;
};

}  // namespace roverkit::devices
