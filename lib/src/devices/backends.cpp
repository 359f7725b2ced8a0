#include "roverkit/devices/backends.hpp"

#include <cmath>

#include "roverkit/core/error.hpp"
#include "roverkit/devices/sim_arm_servos.hpp"
#include "roverkit/devices/sim_motor_controller.hpp"
#include "roverkit/devices/sim_stereo_source.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::devices {
namespace {
[[noreturn]] void unbuilt(const sim::RoverConfig& rover, const std::string& device,
                          const std::string& backend) {
  throw InputError("devices." + device + ": backend '" + backend +
                       "' is not built into this roverkit (built: sim)",
                   rover.source_file);
}
}  // namespace

void RoverDeviceSet::stop_all() noexcept {
  if (drive) drive->stop();
  if (arm) arm->stop();
  if (cameras) cameras->stop();
}

DriveLimits drive_limits(const sim::RoverConfig& rover) {
  DriveLimits limits;
  if (rover.devices.drive.backend == "sim") {
    limits.counts_per_rev = rover.sim ? rover.sim->encoder_counts_per_rev
                                      : sim::SimRoverParams{}.encoder_counts_per_rev;
    return limits;
  }
  const YAML::Node counts = rover.devices.drive.node["counts_per_wheel_rev"];
  if (counts.IsDefined() && !counts.IsNull()) {
    double v = 0.0;
    try {
      v = counts.as<double>();
    } catch (const YAML::Exception&) {
      v = 0.0;
    }
    const int lo = sim::rover_bounds::kEncoderCountsPerRev[0],
              hi = sim::rover_bounds::kEncoderCountsPerRev[1];
    if (!(v >= lo && v <= hi) || v != std::floor(v)) {
      throw InputError("'devices.drive.counts_per_wheel_rev' must be an integer in [" +
                           std::to_string(lo) + ", " + std::to_string(hi) + "]",
                       rover.source_file, io::yaml_line(counts));
    }
    limits.counts_per_rev = v;
  }
  return limits;
}

bool is_simulated(const sim::RoverConfig& rover) {
  return rover.devices.drive.backend == "sim" && rover.devices.cameras.backend == "sim" &&
         (rover.devices.arm.backend == "sim" || rover.devices.arm.backend == "none");
}

RoverDeviceSet make_devices(const sim::RoverConfig& rover, SimSession* session) {
  const auto need_session = [&](const char* device) {
    if (!session) {
      throw InputError(std::string("devices.") + device + ": the sim backend needs the simulated world",
                       rover.source_file);
    }
  };
  RoverDeviceSet set;
  const std::string& drive = rover.devices.drive.backend;
  if (drive == "sim") {
    need_session("drive");
    set.drive = std::make_unique<SimMotorController>(*session);
  } else {
    unbuilt(rover, "drive", drive);
  }
  const std::string& cameras = rover.devices.cameras.backend;
  if (cameras == "sim") {
    need_session("cameras");
    set.cameras = std::make_unique<SimStereoSource>(*session);
  } else {
    unbuilt(rover, "cameras", cameras);
  }
  const std::string& arm = rover.devices.arm.backend;
  if (arm == "sim") {
    need_session("arm");
    JointLimits limits;
    const YAML::Node model = rover.devices.arm.node["model"];
    if (model && model.IsScalar()) limits = read_joint_limits(rover.resolve(model.Scalar()));
    set.arm = std::make_unique<SimArmServos>(session->clock(), limits);
  } else if (arm != "none") {
    unbuilt(rover, "arm", arm);
  }
  return set;
}

}  // namespace roverkit::devices
