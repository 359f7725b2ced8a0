#include "roverkit/sim/world_config.hpp"

#include <cmath>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::sim {
namespace {

// Comparisons are written so that NaN fails them (NaN compares false).
void require(bool ok, const char* key, const std::string& what) {
  if (!ok) throw InputError(std::string("'") + key + "' " + what);
}

void read_terrain(io::YamlMap m, TerrainNoiseConfig& c) {
  c.size_m = m.get_double("size_m", c.size_m);
  c.resolution_m = m.get_double("resolution_m", c.resolution_m);
  c.octaves = m.get_int("octaves", c.octaves);
  c.base_wavelength_m = m.get_double("base_wavelength_m", c.base_wavelength_m);
  c.rms_height_m = m.get_double("rms_height_m", c.rms_height_m);
  c.persistence = m.get_double("persistence", c.persistence);
  c.slope_dzdx = m.get_double("slope_dzdx", c.slope_dzdx);
  c.slope_dzdy = m.get_double("slope_dzdy", c.slope_dzdy);
  m.finish();
}

void read_rocks(io::YamlMap m, RockConfig& c) {
  c.density_per_m2 = m.get_double("density_per_m2", c.density_per_m2);
  c.sfd_exponent = m.get_double("sfd_exponent", c.sfd_exponent);
  c.min_diameter_m = m.get_double("min_diameter_m", c.min_diameter_m);
  c.max_diameter_m = m.get_double("max_diameter_m", c.max_diameter_m);
  c.height_ratio = m.get_double("height_ratio", c.height_ratio);
  c.clear_radius_m = m.get_double("clear_radius_m", c.clear_radius_m);
  c.albedo_delta = m.get_double("albedo_delta", c.albedo_delta);
  m.finish();
}

void read_soil(io::YamlMap m, SoilConfig& c) {
  c.patches = m.get_int("patches", c.patches);
  c.radius_min_m = m.get_double("radius_min_m", c.radius_min_m);
  c.radius_max_m = m.get_double("radius_max_m", c.radius_max_m);
  c.slip = m.get_double("slip", c.slip);
  c.edge_m = m.get_double("edge_m", c.edge_m);
  c.background_slip = m.get_double("background_slip", c.background_slip);
  m.finish();
}

void read_texture(io::YamlMap m, TextureConfig& c) {
  c.base_albedo = m.get_double("base_albedo", c.base_albedo);
  c.contrast = m.get_double("contrast", c.contrast);
  c.coarse_scale_m = m.get_double("coarse_scale_m", c.coarse_scale_m);
  c.finest_scale_m = m.get_double("finest_scale_m", c.finest_scale_m);
  c.persistence = m.get_double("persistence", c.persistence);
  m.finish();
}

void read_sun(io::YamlMap m, SunConfig& c) {
  c.enabled = m.get_bool("enabled", c.enabled);
  c.azimuth_deg = m.get_double("azimuth_deg", c.azimuth_deg);
  c.elevation_deg = m.get_double("elevation_deg", c.elevation_deg);
  m.finish();
}

void read_objects(const YAML::Node& list, const std::string& name, WorldConfig& c) {
  if (!list.IsSequence()) throw InputError("'objects' must be a list", name, io::yaml_line(list));
  for (const YAML::Node& item : list) {
    io::YamlMap m(item, name, "objects[]");
    ObjectPlacement o;
    o.line = io::yaml_line(item);
    o.model = m.get_string("model");
    if (o.model != "science_rover" && o.model != "lander") {
      throw InputError("'objects[].model' must be science_rover or lander, not '" + o.model + "'",
                       name, o.line);
    }
    o.x_m = m.get_double("x_m");
    o.y_m = m.get_double("y_m");
    o.yaw_deg = m.get_double("yaw_deg", o.yaw_deg);
    o.sink_m = m.get_double("sink_m", o.sink_m);
    m.finish();
    c.objects.push_back(o);
  }
}

void read_starts(io::YamlMap starts, WorldConfig& c) {
  for (const std::string& key : starts.keys()) {
    io::YamlMap m = starts.get_map(key);
    StartPose s;
    s.name = key;
    s.x_m = m.get_double("x_m");
    s.y_m = m.get_double("y_m");
    s.yaw_deg = m.get_double("yaw_deg", 0.0);
    m.finish();
    c.starts.push_back(s);
  }
  starts.finish();
}

WorldConfig from_node(const YAML::Node& node, const std::string& name) {
  WorldConfig c;
  io::YamlMap m(node, name);
  if (m.has("seed")) {
    const YAML::Node s = m.get_node("seed");
    if (!s.IsScalar()) throw InputError("'seed': expected an integer", name, io::yaml_line(s));
    const std::int64_t v = io::parse_int(s.Scalar(), "'seed'", name, io::yaml_line(s));
    if (v < 0) throw InputError("'seed': must be >= 0", name, io::yaml_line(s));
    c.seed = static_cast<std::uint64_t>(v);
  } else {
    m.get_node("seed");
  }
  if (m.has("terrain")) read_terrain(m.get_map("terrain"), c.terrain);
  if (m.has("rocks")) read_rocks(m.get_map("rocks"), c.rocks);
  if (m.has("soil")) read_soil(m.get_map("soil"), c.soil);
  if (m.has("texture")) read_texture(m.get_map("texture"), c.texture);
  if (m.has("sun")) read_sun(m.get_map("sun"), c.sun);
  if (m.has("objects")) read_objects(m.get_node("objects"), name, c);
  if (m.has("starts")) read_starts(m.get_map("starts"), c);
  m.finish();
  try {
    c.check();
  } catch (const InputError& e) {
    throw InputError(e.message(), name);
  }
  return c;
}

}  // namespace

void WorldConfig::check() const {
  const TerrainNoiseConfig& t = terrain;
  require(t.size_m > 0.0 && t.size_m <= 1000.0, "terrain.size_m", "must be in (0, 1000] m");
  require(t.resolution_m > 0.0 && t.resolution_m <= t.size_m / 2.0, "terrain.resolution_m",
          "must be in (0, size_m / 2] m");
  require(t.size_m / t.resolution_m <= 20000.0, "terrain.resolution_m",
          "gives more than 20000 cells per side");
  require(t.octaves >= 1 && t.octaves <= 16, "terrain.octaves", "must be in 1..16");
  require(t.base_wavelength_m > 0.0 && std::isfinite(t.base_wavelength_m),
          "terrain.base_wavelength_m", "must be > 0 m");
  require(t.rms_height_m >= 0.0 && t.rms_height_m <= 100.0, "terrain.rms_height_m",
          "must be in [0, 100] m");
  require(t.persistence > 0.0 && t.persistence <= 1.0, "terrain.persistence", "must be in (0, 1]");
  require(std::abs(t.slope_dzdx) <= 10.0, "terrain.slope_dzdx", "must be in [-10, 10]");
  require(std::abs(t.slope_dzdy) <= 10.0, "terrain.slope_dzdy", "must be in [-10, 10]");

  const RockConfig& r = rocks;
  require(r.density_per_m2 >= 0.0 && r.density_per_m2 * t.size_m * t.size_m <= 1e6,
          "rocks.density_per_m2", "must be >= 0 and give at most 1e6 rocks");
  require(r.sfd_exponent > 0.0 && r.sfd_exponent <= 10.0, "rocks.sfd_exponent",
          "must be in (0, 10]");
  require(r.min_diameter_m > 0.0, "rocks.min_diameter_m", "must be > 0 m");
  require(r.max_diameter_m >= r.min_diameter_m && r.max_diameter_m <= t.size_m / 2.0,
          "rocks.max_diameter_m", "must be in [min_diameter_m, size_m / 2] m");
  require(r.height_ratio >= 0.0 && r.height_ratio <= 2.0, "rocks.height_ratio", "must be in [0, 2]");
  require(r.clear_radius_m >= 0.0 && r.clear_radius_m < t.size_m / 2.0, "rocks.clear_radius_m",
          "must be in [0, size_m / 2) m");
  require(std::abs(r.albedo_delta) <= 1.0, "rocks.albedo_delta", "must be in [-1, 1]");

  const SoilConfig& s = soil;
  require(s.patches >= 0 && s.patches <= 1000, "soil.patches", "must be in 0..1000");
  require(s.radius_min_m > 0.0, "soil.radius_min_m", "must be > 0 m");
  require(s.radius_max_m >= s.radius_min_m && s.radius_max_m <= t.size_m / 2.0,
          "soil.radius_max_m", "must be in [radius_min_m, size_m / 2] m");
  require(s.slip >= 0.0 && s.slip <= 1.0, "soil.slip", "must be in [0, 1]");
  require(s.background_slip >= 0.0 && s.background_slip <= 1.0, "soil.background_slip",
          "must be in [0, 1]");
  require(s.edge_m >= 0.0 && s.edge_m <= s.radius_min_m, "soil.edge_m",
          "must be in [0, radius_min_m] m");

  const TextureConfig& x = texture;
  require(x.base_albedo >= 0.0 && x.base_albedo <= 1.0, "texture.base_albedo", "must be in [0, 1]");
  require(x.contrast >= 0.0 && x.contrast <= 1.0, "texture.contrast", "must be in [0, 1]");
  require(x.finest_scale_m > 0.0, "texture.finest_scale_m", "must be > 0 m");
  require(x.coarse_scale_m >= x.finest_scale_m && x.coarse_scale_m <= 1e4 * x.finest_scale_m,
          "texture.coarse_scale_m", "must be in [finest_scale_m, 1e4 finest_scale_m] m");
  require(x.persistence > 0.0 && x.persistence <= 1.0, "texture.persistence", "must be in (0, 1]");

  require(std::isfinite(sun.azimuth_deg), "sun.azimuth_deg", "must be finite");
  const double half = 0.5 * t.size_m;
  for (const ObjectPlacement& o : objects) {
    require(std::abs(o.x_m) < half && std::abs(o.y_m) < half, "objects[].x_m/y_m",
            "must lie inside the map");
    require(std::isfinite(o.yaw_deg), "objects[].yaw_deg", "must be finite");
    require(o.sink_m >= 0.0 && o.sink_m <= 0.1, "objects[].sink_m", "must be in [0, 0.1] m");
  }
  for (const StartPose& p : starts) {
    require(std::abs(p.yaw_deg) <= kMaxYawDeg, "starts.yaw_deg",
            "must be a finite heading in [-360, 360] deg");
    require(inside_start_area(p), "starts.x_m/y_m", "must lie inside the map, 1 m from its edge");
  }
  require(sun.elevation_deg > 0.0 && sun.elevation_deg <= 90.0, "sun.elevation_deg",
          "must be in (0, 90] deg");
}

bool WorldConfig::inside_safe_area(double x_m, double y_m) const {
  const double limit = safe_half_extent_m();
  return std::abs(x_m) < limit && std::abs(y_m) < limit;
}

bool WorldConfig::inside_start_area(const StartPose& p) const {
  return inside_safe_area(p.x_m, p.y_m) && std::abs(p.yaw_deg) <= kMaxYawDeg;
}

void WorldConfig::check_start(const StartPose& p) const {
  if (inside_start_area(p)) return;
  const double limit = safe_half_extent_m();
  // NaN fails the comparison: a heading that is not finite, or beyond a full turn either way.
  if (!(std::abs(p.yaw_deg) <= kMaxYawDeg)) {
    throw InputError("start '" + p.name + "': the heading " + io::format_double(p.yaw_deg) +
                     " deg must be finite and in [-360, 360] deg");
  }
  throw InputError("start '" + p.name + "' at (" + io::format_double(p.x_m) + ", " +
                   io::format_double(p.y_m) + ") m lies outside the world's extent: its map is " +
                   io::format_double(terrain.size_m) +
                   " m square about the origin, and a start must have |x| and |y| below " +
                   io::format_double(limit) + " m (1 m from the edge)");
}

StartPose WorldConfig::start(const std::string& name) const {
  for (const StartPose& p : starts) {
    if (p.name == name) return p;
  }
  if (name == "origin") return StartPose{"origin", 0.0, 0.0, 0.0};
  std::string known = "origin";
  for (const StartPose& p : starts) known += ", " + p.name;
  throw InputError("no start pose '" + name + "' in the world (known: " + known + ")");
}

WorldConfig read_world_config(const std::string& path) {
  const YAML::Node node = io::load_yaml_file(path);
  return from_node(node, io::display_name(path));
}

WorldConfig parse_world_config(const std::string& yaml_text, const std::string& name) {
  const YAML::Node node = io::load_yaml_string(yaml_text, name);
  if (!node || node.IsNull()) return WorldConfig{};
  return from_node(node, name);
}

}  // namespace roverkit::sim
