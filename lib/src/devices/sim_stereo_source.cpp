#include "roverkit/devices/sim_stereo_source.hpp"

#include "roverkit/core/error.hpp"

namespace roverkit::devices {

DeviceHealth SimStereoSource::health() {
  DeviceHealth h;
  h.ok = opened_;
  h.detail = opened_ ? "sim cameras: ok" : "sim cameras: not open";
  return h;
}

StereoFrame SimStereoSource::grab(std::int64_t not_before_mono_ns, double /*timeout_s*/) {
  if (!opened_) throw InternalError("sim cameras: grab before open()");
  SimClock& clock = session_.clock();
  clock.sleep_until_ns(not_before_mono_ns);
  const std::int64_t t_exposure = clock.now_mono_ns();
  StereoFrame f;
  const camera::StereoRig& rig = session_.renderer().rig();
  if (session_.skip_rendering) {
    f.left.image = cv::Mat::zeros(rig.left.model->height(), rig.left.model->width(), CV_8UC1);
    f.right.image = cv::Mat::zeros(rig.right.model->height(), rig.right.model->width(), CV_8UC1);
  } else {
    const std::uint64_t key = session_.seed() * 0x9E3779B97F4A7C15ULL ^
                              static_cast<std::uint64_t>(t_exposure);
    sim::RenderedPair pair = session_.renderer().render(session_.motion().T_map_rover(), key);
    f.left.image = pair.left.image;
    f.right.image = pair.right.image;
  }
  f.left.t_mono_ns = f.right.t_mono_ns = t_exposure;
  f.left.sequence = f.right.sequence = sequence_++;
  f.left.t_is_exposure_start = f.right.t_is_exposure_start = true;
  f.skew_ns = 0;
  clock.sleep_until_ns(t_exposure + 66666667);  // readout at 15 fps
  return f;
}

}  // namespace roverkit::devices
