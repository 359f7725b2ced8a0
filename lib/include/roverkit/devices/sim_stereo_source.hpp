#pragma once
/// @file The `sim` camera backend: renders the pair from the rover's true pose at the simulated
/// exposure time. Noise is keyed by the run seed and the exposure time, so a frame is the same
/// whatever ran before it (and after a resume).

#include "roverkit/devices/sim_session.hpp"
#include "roverkit/devices/stereo_source.hpp"

namespace roverkit::devices {

class SimStereoSource : public StereoSource {
 public:
  explicit SimStereoSource(SimSession& session) : session_(session) {}

  void open() override { opened_ = true; }
  DeviceHealth health() override;
  void arm() override {}
  void stop() noexcept override {}
  std::string backend() const override { return "sim"; }

  /// Exposure starts at max(now, not_before); the clock advances by the readout (1/15 s).
  StereoFrame grab(std::int64_t not_before_mono_ns, double timeout_s) override;

 private:
  SimSession& session_;
  bool opened_ = false;
  std::uint64_t sequence_ = 0;
};

}  // namespace roverkit::devices
