#include "roverkit/io/plan.hpp"

#include <cmath>
#include <filesystem>
#include <set>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/sha256.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::io {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The motion settings a plan gives as defaults and a step may override. Each comparison is
// written so that NaN fails it (yaml_to_double already rejects .nan, this is the second line).
struct Motion {
  double speed_mps = 0.05;
  double accel_mps2 = 0.1;
  double settle_s = 0.5;
};

// `context` is the dotted path of the map in messages ("" for the top level, "steps[2]").
Motion read_motion(YamlMap& m, const std::string& context, const Motion& defaults) {
  Motion v;
  v.speed_mps = m.get_double("speed_mps", defaults.speed_mps);
  v.accel_mps2 = m.get_double("accel_mps2", defaults.accel_mps2);
  v.settle_s = m.get_double("settle_s", defaults.settle_s);
  const auto fail = [&](const char* key, const std::string& rule, double got) {
    const YAML::Node n = m.node()[key];
    const std::string where = context.empty() ? key : context + "." + key;
    throw InputError("'" + where + "' must be " + rule + " (got " + format_double(got) + ")",
                     m.file(), n.IsDefined() ? yaml_line(n) : m.line());
  };
  // Plausible bounds (plan.hpp), so that no time computed from them overflows or vanishes.
  const auto within = [](double x, const double(&range)[2]) {
    return x >= range[0] && x <= range[1];
  };
  const auto rule = [](const double(&range)[2], const char* unit) {
    return "in [" + format_double(range[0]) + ", " + format_double(range[1]) + "] " + unit;
  };
  if (!(v.speed_mps > 0)) fail("speed_mps", "> 0", v.speed_mps);
  if (!within(v.speed_mps, kSpeedMps)) fail("speed_mps", rule(kSpeedMps, "m/s"), v.speed_mps);
  if (!(v.accel_mps2 > 0)) fail("accel_mps2", "> 0", v.accel_mps2);
  if (!within(v.accel_mps2, kAccelMps2))
    fail("accel_mps2", rule(kAccelMps2, "m/s^2"), v.accel_mps2);
  if (!(v.settle_s >= 0)) fail("settle_s", ">= 0", v.settle_s);
  if (!within(v.settle_s, kSettleS)) fail("settle_s", rule(kSettleS, "s"), v.settle_s);
  return v;
}

bool is_identifier(const std::string& s) {
  if (s.empty()) return false;
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

PlanStep read_step(const YAML::Node& node, std::size_t index, const std::string& file,
                   const Motion& defaults) {
  const std::string context = "steps[" + std::to_string(index) + "]";
  if (!node.IsMap()) {
    throw InputError("'" + context +
                         "' must be a mapping such as {drive_m: 0.10}, {turn_deg: 10} or {approach: goal}",
                     file, yaml_line(node));
  }
  YamlMap m(node, file, context);
  PlanStep step;
  step.line = yaml_line(node);
  // Unknown keys first: a misspelt kind ("drive: 0.1") is reported as what it is.
  static const std::set<std::string> kKeys = {"drive_m", "turn_deg", "approach", "speed_mps", "accel_mps2",
                                              "settle_s"};
  for (const auto& kv : node) {
    if (kv.first.IsScalar() && kKeys.count(kv.first.Scalar()) == 0) {
      throw InputError("unknown key '" + context + "." + kv.first.Scalar() +
                           "' (a step has one of drive_m, turn_deg, approach, and may set speed_mps, "
                           "accel_mps2, settle_s)",
                       file, yaml_line(kv.first));
    }
  }
  const int kinds = static_cast<int>(m.has("drive_m")) + static_cast<int>(m.has("turn_deg")) +
                    static_cast<int>(m.has("approach"));
  if (kinds != 1) {
    throw InputError("'" + context + "' needs exactly one of drive_m, turn_deg, approach (it has " +
                         std::to_string(kinds) + ")",
                     file, step.line);
  }
  if (m.has("drive_m")) {
    step.kind = PlanStep::Kind::kDrive;
    step.drive_m = m.get_double("drive_m");
    if (!(step.drive_m != 0)) {
      throw InputError("'" + context + ".drive_m' must not be 0", file, yaml_line(node["drive_m"]));
    }
  } else if (m.has("turn_deg")) {
    step.kind = PlanStep::Kind::kTurn;
    const double deg = m.get_double("turn_deg");
    if (!(deg != 0)) {
      throw InputError("'" + context + ".turn_deg' must not be 0", file, yaml_line(node["turn_deg"]));
    }
    step.turn_rad = deg * kPi / 180.0;
  } else {
    step.kind = PlanStep::Kind::kApproach;
    step.approach = m.get_string("approach");
    if (!is_identifier(step.approach)) {
      throw InputError("'" + context + ".approach' must be a name such as goal", file,
                       yaml_line(node["approach"]));
    }
  }
  const Motion motion = read_motion(m, context, defaults);
  step.speed_mps = motion.speed_mps;
  step.accel_mps2 = motion.accel_mps2;
  step.settle_s = motion.settle_s;
  m.finish();
  return step;
}

}  // namespace

double Plan::total_drive_m() const {
  double sum = 0.0;
  for (const PlanStep& s : steps) sum += std::abs(s.drive_m);
  return sum;
}

double Plan::total_turn_rad() const {
  double sum = 0.0;
  for (const PlanStep& s : steps) sum += std::abs(s.turn_rad);
  return sum;
}

Plan parse_plan(const std::string& text, const std::string& name) {
  const YAML::Node root = load_yaml_string(text, name);
  if (!root || root.IsNull()) throw InputError("empty plan (no steps)", name);
  YamlMap m(root, name);
  Plan plan;
  plan.source_file = name;
  plan.sha256 = sha256_hex(text);
  plan.name = m.get_string("name", std::filesystem::path(name).stem().string());
  if (plan.name.empty()) throw InputError("'name' must not be empty", name, yaml_line(root["name"]));
  plan.description = m.get_string("description", "");
  const Motion defaults = read_motion(m, "", Motion{});
  const YAML::Node steps = m.get_node("steps");
  if (!steps.IsDefined() || steps.IsNull()) throw InputError("missing key 'steps'", name, m.line());
  if (!steps.IsSequence()) {
    throw InputError("'steps' must be a list of steps", name, yaml_line(steps));
  }
  if (steps.size() == 0) throw InputError("'steps' is empty: a plan needs at least one step", name, yaml_line(steps));
  plan.steps.reserve(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) plan.steps.push_back(read_step(steps[i], i, name, defaults));
  m.finish();
  return plan;
}

Plan read_plan(const std::string& path_or_dash) {
  return parse_plan(read_input_text(path_or_dash), display_name(path_or_dash));
}

}  // namespace roverkit::io
