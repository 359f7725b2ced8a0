#include "roverkit/sim/rover_config.hpp"

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <limits>

#include "roverkit/core/error.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::sim {

using io::format_double;

namespace {

bool one_of(const std::string& s, std::initializer_list<const char*> allowed) {
  for (const char* a : allowed) {
    if (s == a) return true;
  }
  return false;
}

std::string list(std::initializer_list<const char*> allowed) {
  std::string out;
  for (const char* a : allowed) out += (out.empty() ? "" : " | ") + std::string(a);
  return out;
}

DeviceConfig read_device(io::YamlMap& devices, const std::string& key,
                         std::initializer_list<const char*> allowed) {
  io::YamlMap dev = devices.get_map(key);
  DeviceConfig d;
  d.backend = dev.get_string("backend");
  d.node = dev.node();
  if (!one_of(d.backend, allowed)) {
    throw InputError("'devices." + key + ".backend': unknown backend '" + d.backend + "' (" +
                         list(allowed) + ")",
                     dev.file(), io::yaml_line(dev.node()["backend"]));
  }
  // The other keys belong to the backend; the device layer reads and checks them.
  return d;
}

const std::initializer_list<const char*> kDriveBackends = {"roboclaw", "sim"};
const std::initializer_list<const char*> kArmBackends = {"dynamixel", "sim", "none"};
const std::initializer_list<const char*> kCameraBackends = {"v4l2", "aravis", "replay", "sim"};

SimRoverParams read_sim(io::YamlMap m) {
  SimRoverParams p;
  p.world = m.get_string("world", p.world);
  if (m.has("true_wheel_radius")) p.true_wheel_radius_m = m.get_double("true_wheel_radius");
  m.get_node("true_wheel_radius");  // read (may be null)
  if (m.has("true_track_factor")) p.true_track_factor = m.get_double("true_track_factor");
  m.get_node("true_track_factor");
  p.firm_slip = m.get_double("firm_slip", p.firm_slip);
  p.soil_slip_gain = m.get_double("soil_slip_gain", p.soil_slip_gain);
  p.track_factor_soil_gain = m.get_double("track_factor_soil_gain", p.track_factor_soil_gain);
  p.dig_in_std = m.get_double("dig_in_std", p.dig_in_std);
  p.encoder_counts_per_rev = m.get_int("encoder_counts_per_rev", p.encoder_counts_per_rev);
  const int offset = m.get_int("seed_offset", 0);
  if (offset < 0) {
    throw InputError("'sim.seed_offset' must be >= 0", m.file(),
                     io::yaml_line(m.node()["seed_offset"]));
  }
  p.seed_offset = static_cast<std::uint64_t>(offset);
  p.substep_wheel_rad = m.get_double("substep_wheel_rad", p.substep_wheel_rad);
  if (m.has("cameras")) {
    io::YamlMap c = m.get_map("cameras");
    RenderOptions& r = p.cameras;
    r.max_range_m = c.get_double("max_range_m", r.max_range_m);
    r.ambient = c.get_double("ambient", r.ambient);
    r.sun_strength = c.get_double("sun_strength", r.sun_strength);
    r.shadows = c.get_bool("shadows", r.shadows);
    r.exposure = c.get_double("exposure", r.exposure);
    r.sky_level = c.get_double("sky_level", r.sky_level);
    r.noise_std_dn = c.get_double("noise_std_dn", r.noise_std_dn);
    r.left_gain = c.get_double("left_gain", r.left_gain);
    r.right_gain = c.get_double("right_gain", r.right_gain);
    r.right_offset_dn = c.get_double("right_offset_dn", r.right_offset_dn);
    c.finish();
  }
  m.finish();
  return p;
}

SafetyLimits read_safety(io::YamlMap m) {
  SafetyLimits s;
  s.max_speed_mps = m.get_double("max_speed_mps", s.max_speed_mps);
  s.max_step_m = m.get_double("max_step_m", s.max_step_m);
  s.max_turn_deg = m.get_double("max_turn_deg", s.max_turn_deg);
  s.max_travel_m = m.get_double("max_travel_m", s.max_travel_m);
  s.min_battery_v = m.get_double("min_battery_v", s.min_battery_v);
  s.deadline_factor = m.get_double("deadline_factor", s.deadline_factor);
  s.stall_s = m.get_double("stall_s", s.stall_s);
  s.preflight_nudge = m.get_bool("preflight_nudge", s.preflight_nudge);
  m.finish();
  return s;
}

// The line of a dotted key ("sim.true_wheel_radius") in the file, or 0 when it is not there (a
// default, or a key of a sub-structure such as sim.cameras).
int key_line(const YAML::Node& root, const std::string& dotted) {
  YAML::Node node = root;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t dot = dotted.find('.', pos);
    const std::string key =
        dotted.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
    if (!node.IsMap()) return 0;
    const YAML::Node next = node[key];
    if (!next.IsDefined()) return 0;
    if (dot == std::string::npos) return io::yaml_line(next);
    node.reset(next);  // (operator= would assign into the node, not rebind it)
    pos = dot + 1;
  }
}

RoverConfig from_node(const YAML::Node& root, const std::string& file) {
  io::YamlMap m(root, file);
  RoverConfig c;
  c.source_file = file;
  c.name = m.get_string("name");
  c.wheels = m.get_int("wheels");
  c.wheel_radius = m.get_double("wheel_radius");
  c.track_width = m.get_double("track_width");
  c.wheelbase = m.get_double("wheelbase");
  c.effective_track_factor = m.get_double("effective_track_factor", c.effective_track_factor);
  c.rig = m.get_string("rig");
  {
    io::YamlMap devices = m.get_map("devices");
    c.devices.drive = read_device(devices, "drive", kDriveBackends);
    c.devices.cameras = read_device(devices, "cameras", kCameraBackends);
    if (devices.has("arm")) c.devices.arm = read_device(devices, "arm", kArmBackends);
    devices.get_node("arm");
    devices.finish();  // an unknown device is an error
  }
  if (m.has("safety")) c.safety = read_safety(m.get_map("safety"));
  m.get_node("safety");
  if (m.has("sim")) c.sim = read_sim(m.get_map("sim"));
  m.get_node("sim");
  m.finish();
  try {
    c.check();
  } catch (const InputError& e) {
    // check() names the key ('safety.max_speed_mps' ...); point at its line in the file.
    if (e.line() != 0) throw;
    const std::string& msg = e.message();
    const std::size_t open = msg.find('\''), close = msg.find('\'', open + 1);
    if (open != 0 || close == std::string::npos) throw;
    throw InputError(msg, e.file(), key_line(root, msg.substr(1, close - 1)));
  }
  return c;
}

}  // namespace

void RoverConfig::check() const {
  namespace b = rover_bounds;
  const auto fail = [this](const std::string& key, const std::string& what) {
    throw InputError("'" + key + "' " + what, source_file);
  };
  // A finite value in [lo, hi] (rover_bounds): a plausible rover, with the unit in the message.
  const auto within = [&](const std::string& key, double v, const double(&range)[2],
                          const char* unit) {
    if (!(std::isfinite(v) && v >= range[0] && v <= range[1])) {
      std::string u = *unit ? std::string(" ") + unit : std::string();
      fail(key, "must be a finite number in [" + format_double(range[0]) + ", " +
                    format_double(range[1]) + "]" + u + " (got " + format_double(v) + ")");
    }
  };
  if (name.empty()) fail("name", "must not be empty");
  if (wheels != 4 && wheels != 6) fail("wheels", "must be 4 or 6, got " + std::to_string(wheels));
  within("wheel_radius", wheel_radius, b::kWheelRadiusM, "m");
  within("track_width", track_width, b::kTrackWidthM, "m");
  within("wheelbase", wheelbase, b::kWheelbaseM, "m");
  within("effective_track_factor", effective_track_factor, b::kTrackFactor, "");
  if (rig.empty()) fail("rig", "must not be empty");
  if (!one_of(devices.drive.backend, kDriveBackends)) fail("devices.drive.backend", "is unknown");
  if (!one_of(devices.arm.backend, kArmBackends)) fail("devices.arm.backend", "is unknown");
  if (!one_of(devices.cameras.backend, kCameraBackends))
    fail("devices.cameras.backend", "is unknown");
  within("safety.max_speed_mps", safety.max_speed_mps, b::kMaxSpeedMps, "m/s");
  within("safety.max_step_m", safety.max_step_m, b::kMaxStepM, "m");
  within("safety.max_turn_deg", safety.max_turn_deg, b::kMaxTurnDeg, "deg");
  within("safety.max_travel_m", safety.max_travel_m, b::kMaxTravelM, "m");
  within("safety.min_battery_v", safety.min_battery_v, b::kMinBatteryV, "V");
  within("safety.deadline_factor", safety.deadline_factor, b::kDeadlineFactor, "");
  within("safety.stall_s", safety.stall_s, b::kStallS, "s");
  if (!sim) return;
  const SimRoverParams& s = *sim;
  if (s.true_wheel_radius_m)
    within("sim.true_wheel_radius", *s.true_wheel_radius_m, b::kWheelRadiusM, "m");
  if (s.true_track_factor)
    within("sim.true_track_factor", *s.true_track_factor, b::kTrackFactor, "");
  const auto fraction = [&](const std::string& key, double v, double hi) {
    if (!std::isfinite(v) || v < 0.0 || v > hi) {
      fail(key, "must be a finite number in [0, " + std::to_string(hi).substr(0, 4) + "]");
    }
  };
  fraction("sim.firm_slip", s.firm_slip, 0.25);
  fraction("sim.soil_slip_gain", s.soil_slip_gain, 0.25);
  if (s.firm_slip + s.soil_slip_gain > 0.25) {
    fail("sim.soil_slip_gain", "with sim.firm_slip must total at most 0.25 (25 % slip)");
  }
  within("sim.track_factor_soil_gain", s.track_factor_soil_gain, b::kTrackFactorSoilGain, "");
  fraction("sim.dig_in_std", s.dig_in_std, 0.2);
  if (s.encoder_counts_per_rev < b::kEncoderCountsPerRev[0] ||
      s.encoder_counts_per_rev > b::kEncoderCountsPerRev[1]) {
    fail("sim.encoder_counts_per_rev", "must be an integer in [" +
                                           std::to_string(b::kEncoderCountsPerRev[0]) + ", " +
                                           std::to_string(b::kEncoderCountsPerRev[1]) + "] (got " +
                                           std::to_string(s.encoder_counts_per_rev) + ")");
  }
  within("sim.substep_wheel_rad", s.substep_wheel_rad, b::kSubstepWheelRad, "rad");
  try {
    s.cameras.check();
  } catch (const InputError& e) {
    throw InputError(e.message(), source_file);
  }
}

std::string RoverConfig::resolve(const std::string& rel) const {
  const std::filesystem::path p(rel);
  if (p.is_absolute() || source_file.empty() || source_file == "-") return rel;
  return (std::filesystem::path(source_file).parent_path() / p).lexically_normal().string();
}

double RoverConfig::true_wheel_radius() const {
  return sim && sim->true_wheel_radius_m ? *sim->true_wheel_radius_m : wheel_radius;
}

double RoverConfig::true_track_factor() const {
  return sim && sim->true_track_factor ? *sim->true_track_factor : effective_track_factor;
}

RoverConfig read_rover_config(const std::string& path) {
  return from_node(io::load_yaml_file(path), path);
}

RoverConfig parse_rover_config(const std::string& yaml_text, const std::string& name) {
  return from_node(io::load_yaml_string(yaml_text, name), name);
}

}  // namespace roverkit::sim
