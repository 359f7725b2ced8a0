// Unit tests of the shared option handling and the error boundary (lib/cli).

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/cli/drive_rover.hpp"
#include "roverkit/cli/evaluate_trajectory.hpp"
#include "roverkit/cli/fuse_odometry.hpp"
#include "roverkit/cli/inspect_file.hpp"
#include "roverkit/cli/options.hpp"
#include "roverkit/cli/register.hpp"
#include "roverkit/cli/stereo2range.hpp"
#include "roverkit/cli/tool.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "temp_dir.hpp"

namespace roverkit::cli {
namespace {

struct Args {
  explicit Args(std::vector<std::string> a) : strings(std::move(a)) {
    strings.insert(strings.begin(), "tool");
    for (auto& s : strings) ptrs.push_back(s.data());
  }
  int argc() { return static_cast<int>(ptrs.size()); }
  char** argv() { return ptrs.data(); }
  std::vector<std::string> strings;
  std::vector<char*> ptrs;
};

struct Demo {
  double gate_m = 0.25;
  int iterations = 50;
  bool fast = false;
  std::string mode = "paper";
  std::string input;
};

void declare(OptionSet& o, Demo& d) {
  o.add("gate-m", &d.gate_m, "pair gate [m]");
  o.add("iterations", &d.iterations, "iterations");
  o.add("fast", &d.fast, "go fast");
  o.add_choice("mode", &d.mode, {"paper", "default"}, "mode");
  o.add("input", &d.input, "input file");
  o.alias("i", "input");
}

TEST(OptionSet, DefaultsStayWhenNothingIsGiven) {
  Demo d;
  OptionSet o("tool", "summary");
  declare(o, d);
  Args a({});
  ASSERT_TRUE(o.parse(a.argc(), a.argv()));
  EXPECT_DOUBLE_EQ(d.gate_m, 0.25);
  EXPECT_EQ(d.iterations, 50);
  EXPECT_FALSE(d.fast);
  EXPECT_FALSE(o.given("gate-m"));
}

TEST(OptionSet, FlagsSwitchesChoicesAndAliases) {
  Demo d;
  OptionSet o("tool", "summary");
  declare(o, d);
  Args a({"--gate-m", "0.5", "--iterations=7", "--fast", "--mode", "default", "-i", "x.pcd"});
  ASSERT_TRUE(o.parse(a.argc(), a.argv()));
  EXPECT_DOUBLE_EQ(d.gate_m, 0.5);
  EXPECT_EQ(d.iterations, 7);
  EXPECT_TRUE(d.fast);
  EXPECT_EQ(d.mode, "default");
  EXPECT_EQ(d.input, "x.pcd");
  EXPECT_TRUE(o.given("input"));
}

TEST(OptionSet, ConfigFileThenFlagsOverride) {
  roverkit::testing::TempDir dir;
  const auto cfg = dir.write("c.yaml", "gate_m: 0.1\niterations: 9\nfast: true\n");
  Demo d;
  OptionSet o("tool", "summary");
  declare(o, d);
  Args a({"--config", cfg.string(), "--iterations", "3"});
  ASSERT_TRUE(o.parse(a.argc(), a.argv()));
  EXPECT_DOUBLE_EQ(d.gate_m, 0.1);
  EXPECT_EQ(d.iterations, 3);  // the flag wins over the file
  EXPECT_TRUE(d.fast);
}

TEST(OptionSet, ResolvedConfigReplays) {
  roverkit::testing::TempDir dir;
  Demo d1;
  OptionSet o1("tool", "summary");
  declare(o1, d1);
  Args a1({"--gate-m", "0.125", "--fast", "--mode", "default", "--input", "with space.pcd"});
  ASSERT_TRUE(o1.parse(a1.argc(), a1.argv()));
  const auto cfg = dir.write("r.yaml", o1.resolved_yaml());
  Demo d2;
  OptionSet o2("tool", "summary");
  declare(o2, d2);
  Args a2({"--config", cfg.string()});
  ASSERT_TRUE(o2.parse(a2.argc(), a2.argv()));
  EXPECT_DOUBLE_EQ(d2.gate_m, 0.125);
  EXPECT_TRUE(d2.fast);
  EXPECT_EQ(d2.mode, "default");
  EXPECT_EQ(d2.input, "with space.pcd");
  EXPECT_EQ(o2.resolved_yaml(), o1.resolved_yaml());
}

TEST(OptionSet, BadUsageIsAUsageError) {
  const std::vector<std::vector<std::string>> bad = {
      {"--nope"}, {"--gate-m", "abc"}, {"--gate-m", "nan"}, {"--gate-m", "inf"},
      {"--iterations", "1.5"}, {"--mode", "other"}, {"--fast=maybe"}, {"extra"}, {"--quiet", "--verbose"}};
  for (const auto& args : bad) {
    Demo d;
    OptionSet o("tool", "summary");
    declare(o, d);
    Args a(args);
    EXPECT_THROW(o.parse(a.argc(), a.argv()), UsageError) << args[0];
  }
}

TEST(OptionSet, RequiredOptionMissing) {
  Demo d;
  OptionSet o("tool", "summary");
  declare(o, d);
  o.require("input");
  Args a({"--fast"});
  try {
    o.parse(a.argc(), a.argv());
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--input"), std::string::npos);
  }
}

TEST(OptionSet, BadConfigIsAnInputErrorWithTheLine) {
  roverkit::testing::TempDir dir;
  const struct {
    std::string text;
    int line;
  } cases[] = {{"gate_m: 0.1\ngate_mm: 3\n", 2}, {"iterations: [1, 2]\n", 1},
               {"gate_m: 0.1\niterations: 3\ngate_m: 0.2\n", 3},
               {"gate_m: .nan\n", 1},          {"gate-m: 0.1\n", 1},
               {"mode: other\n", 1}};
  for (const auto& c : cases) {
    const auto cfg = dir.write("bad.yaml", c.text);
    Demo d;
    OptionSet o("tool", "summary");
    declare(o, d);
    Args a({"--config", cfg.string()});
    try {
      o.parse(a.argc(), a.argv());
      ADD_FAILURE() << "no error for " << c.text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), c.line) << c.text << ": " << e.what();
      EXPECT_NE(e.file().find("bad.yaml"), std::string::npos);
    }
  }
}

TEST(OptionSet, HelpShowsDefaultsChoicesAndExample) {
  Demo d;
  OptionSet o("tool", "One line summary.");
  declare(o, d);
  o.set_example("tool --gate-m 0.3");
  const std::string h = o.help_text();
  EXPECT_NE(h.find("usage: tool"), std::string::npos);
  EXPECT_NE(h.find("--gate-m NUM"), std::string::npos);
  EXPECT_NE(h.find("(default: 0.25)"), std::string::npos);
  EXPECT_NE(h.find("{paper|default}"), std::string::npos);
  EXPECT_NE(h.find("-i, --input"), std::string::npos);
  EXPECT_NE(h.find("Example:\n  tool --gate-m 0.3"), std::string::npos);
}

TEST(OptionSet, NumberListsRejectEmptyItems) {
  roverkit::testing::TempDir dir;
  for (const std::string bad : {"1,2,", "1,,2", ",1", ",", "1,x"}) {
    std::string list;
    OptionSet o("tool", "summary");
    o.add_number_list("lengths", &list, "lengths");
    Args a({"--lengths", bad});
    try {
      o.parse(a.argc(), a.argv());
      ADD_FAILURE() << "no error for " << bad;
    } catch (const UsageError& e) {
      EXPECT_NE(e.message().find("--lengths"), std::string::npos) << e.what();
    }
  }
  {
    std::string list;
    OptionSet o("tool", "summary");
    o.add_number_list("lengths", &list, "lengths");
    Args a({"--config", dir.write("c.yaml", "# lists\nlengths: 0.5,1,\n").string()});
    try {
      o.parse(a.argc(), a.argv());
      ADD_FAILURE() << "no error for a trailing comma in a config";
    } catch (const InputError& e) {
      EXPECT_NE(e.message().find("empty value"), std::string::npos) << e.what();
      EXPECT_EQ(e.line(), 2);
    }
  }
  for (const std::string good : {"0.5,1", "7", " 1, 2 ", ""}) {
    std::string list = "100,200";
    OptionSet o("tool", "summary");
    o.add_number_list("lengths", &list, "lengths");
    Args a({"--lengths", good});
    ASSERT_TRUE(o.parse(a.argc(), a.argv())) << good;
    EXPECT_EQ(list, good);
    EXPECT_NE(o.help_text().find("--lengths NUM,..."), std::string::npos);
  }
}

// A library options struct whose check() names its fields, bound under other option names.
struct Lib {
  double voxel_m = 0.1;
  double sigma_xy_m = 1.0;
  int n = 5;
  void check() const {
    if (!(voxel_m >= 0.0)) throw InputError("voxel_m must be >= 0");
    if (!(sigma_xy_m > 0.0)) throw InputError("sigma_xy_m must be finite and > 0");
    if (n < 1) throw InputError("count must be >= 1");
  }
};
struct LibTool {
  Lib lib;
  int count = 3;  // another field, whose option is named like the message's word
};
void declare(OptionSet& o, LibTool& t) {
  o.add("voxel", &t.lib.voxel_m, "voxel [m]");
  o.add("sigma-xy", &t.lib.sigma_xy_m, "sigma [m]");
  o.add("n", &t.lib.n, "n");
  o.add("count", &t.count, "count");
}

// The error validate() gives for these arguments (nullptr when none).
template <typename E>
std::unique_ptr<E> validate_error(const std::vector<std::string>& args, LibTool& t) {
  OptionSet o("tool", "summary");
  declare(o, t);
  Args a(args);
  EXPECT_TRUE(o.parse(a.argc(), a.argv()));
  try {
    o.validate([&] { t.lib.check(); });
  } catch (const E& e) {
    return std::make_unique<E>(e);
  }
  return nullptr;
}

TEST(OptionSet, ValidateNamesTheOptionAsTheUserGaveIt) {
  roverkit::testing::TempDir dir;
  {
    LibTool t;
    const auto e = validate_error<UsageError>({"--voxel", "-1"}, t);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->message(), "--voxel must be >= 0");
    EXPECT_EQ(e->file(), "");
    EXPECT_DOUBLE_EQ(t.lib.voxel_m, -1.0);  // the value is left as given
  }
  {
    LibTool t;
    const auto cfg = dir.write("f.yaml", "voxel: 0.2\n\nsigma_xy: 0\n");
    const auto e = validate_error<InputError>({"--config", cfg.string()}, t);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->message(), "sigma_xy must be finite and > 0");
    EXPECT_EQ(e->file(), cfg.string());
    EXPECT_EQ(e->line(), 3);
    EXPECT_EQ(e->describe(), "sigma_xy must be finite and > 0, in " + cfg.string() + ":3");
  }
  {
    LibTool t;  // a flag overrides the config line: the flag is named
    const auto cfg = dir.write("g.yaml", "voxel: -1\n");
    const auto e = validate_error<UsageError>({"--config", cfg.string(), "--voxel", "-2"}, t);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->message(), "--voxel must be >= 0");
  }
  {
    LibTool t;  // found by storage, not by the message's word: --n, not --count
    const auto e = validate_error<UsageError>({"--n", "0", "--count", "0"}, t);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->message(), "--n: count must be >= 1");
  }
  {
    LibTool t;  // two bad values: the one the check reports
    const auto e = validate_error<UsageError>({"--sigma-xy", "0", "--voxel", "-1"}, t);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->message(), "--voxel must be >= 0");
  }
  {
    LibTool t;
    EXPECT_FALSE(validate_error<Error>({"--voxel", "0.5", "--n", "2"}, t));
  }
  {
    LibTool t;  // a bad default is no option's doing: unchanged
    t.lib.voxel_m = -1.0;
    const auto e = validate_error<InputError>({"--n", "2"}, t);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->message(), "voxel_m must be >= 0");
  }
}

// Two options that cannot go together: the flag text as it is when both are flags; a key the
// --config file set is named as the key, at its line (the later key's when the file set both).
TEST(OptionSet, ConflictNamesEachOptionWhereItCameFrom) {
  roverkit::testing::TempDir dir;
  struct Pair {
    std::string init, init_xyzrpy;
    bool fast = false;
  };
  const auto conflict_error = [&](std::vector<std::string> args) -> std::unique_ptr<Error> {
    Pair p;
    Demo d;
    OptionSet o("tool", "summary");
    declare(o, d);
    o.add("init", &p.init, "initial guess file");
    o.add("init-xyzrpy", &p.init_xyzrpy, "initial guess");
    Args a(std::move(args));
    EXPECT_TRUE(o.parse(a.argc(), a.argv()));
    try {
      if (!p.init.empty() && !p.init_xyzrpy.empty())
        o.conflict("give --init or --init-xyzrpy, not both", {"init", "init-xyzrpy"});
      if (!d.input.empty() && d.fast) o.conflict("-i and --fast conflict", {"input", "fast"});
    } catch (const InputError& e) {
      return std::make_unique<InputError>(e);
    } catch (const UsageError& e) {
      return std::make_unique<UsageError>(e);
    }
    return nullptr;
  };
  {  // both flags: the text, unchanged
    const auto e = conflict_error({"--init", "T.yaml", "--init-xyzrpy", "0,0,0,0,0,0"});
    ASSERT_TRUE(e && dynamic_cast<const UsageError*>(e.get()));
    EXPECT_EQ(e->describe(), "give --init or --init-xyzrpy, not both");
  }
  const auto one = dir.write("one.yaml", "gate_m: 0.5\ninit_xyzrpy: \"0,0,0,0,0,0\"\n");
  {  // a key and a flag: the key at its line; "--init" is not renamed inside "--init-xyzrpy"
    const auto e = conflict_error({"--config", one.string(), "--init", "T.yaml"});
    ASSERT_TRUE(e && dynamic_cast<const InputError*>(e.get()));
    EXPECT_EQ(e->describe(), "give --init or init_xyzrpy, not both, in " + one.string() + ":2");
  }
  {  // a flag overrides the key: named as the flag again
    const auto e = conflict_error(
        {"--config", one.string(), "--init", "T.yaml", "--init-xyzrpy", "1,0,0,0,0,0"});
    ASSERT_TRUE(e && dynamic_cast<const UsageError*>(e.get()));
    EXPECT_EQ(e->describe(), "give --init or --init-xyzrpy, not both");
  }
  const auto both = dir.write("both.yaml", "init_xyzrpy: \"0,0,0,0,0,0\"\n\ninit: \"T.yaml\"\n");
  {  // both keys: at the later one's line, the earlier one's said
    const auto e = conflict_error({"--config", both.string()});
    ASSERT_TRUE(e && dynamic_cast<const InputError*>(e.get()));
    EXPECT_EQ(e->describe(), "give init or init_xyzrpy, not both (init_xyzrpy at line 1), in " +
                                 both.string() + ":3");
  }
  const auto alias = dir.write("alias.yaml", "fast: true\ninput: \"x.pcd\"\n");
  {  // an option the text names by its alias
    const auto e = conflict_error({"--config", alias.string()});
    ASSERT_TRUE(e);
    EXPECT_EQ(e->describe(),
              "input and fast conflict (fast at line 1), in " + alias.string() + ":2");
    const auto f = conflict_error({"--config", alias.string(), "-i", "y.pcd"});
    ASSERT_TRUE(f);
    EXPECT_EQ(f->describe(), "-i and fast conflict, in " + alias.string() + ":1");
  }
  EXPECT_FALSE(conflict_error({"--init", "T.yaml", "--fast"}));
}

TEST(OptionSet, RethrowFromConfigMapsTheFieldByName) {
  LibTool t;
  OptionSet o("tool", "summary");
  declare(o, t);
  Args a({"--sigma-xy", "0"});
  ASSERT_TRUE(o.parse(a.argc(), a.argv()));
  const UsageError e = roverkit::testing::expect_error<UsageError>(
      [&] { o.rethrow_from_config(InputError("sigma_xy_m must be finite and > 0")); });
  EXPECT_EQ(e.message(), "--sigma-xy must be finite and > 0");
}

TEST(OptionSet, OutputChecksAndNoSidecarBesideASpecialOutput) {
  namespace fs = std::filesystem;
  roverkit::testing::TempDir dir;
  Demo d;
  OptionSet o("tool", "summary");
  declare(o, d);
  const UsageError m = roverkit::testing::expect_error<UsageError>(
      [&] { o.check_output((dir / "nodir" / "r.csv").string()); });
  EXPECT_NE(m.message().find("output directory does not exist"), std::string::npos);
  fs::create_directory(dir / "out.yaml.config.yaml");
  const UsageError s = roverkit::testing::expect_error<UsageError>(
      [&] { o.check_output((dir / "out.yaml").string()); });
  EXPECT_EQ(s.file(), (dir / "out.yaml.config.yaml").string());
  EXPECT_NO_THROW(o.check_output("-"));
  EXPECT_NO_THROW(o.check_output((dir / "fresh.yaml").string()));
  // A symlink to /dev/null: the output check passes and no <output>.config.yaml is written.
  const fs::path link = dir / "null.yaml";
  fs::create_symlink("/dev/null", link);
  EXPECT_NO_THROW(o.check_output(link.string()));
  o.write_resolved_config(link.string());
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"null.yaml", "out.yaml.config.yaml"}));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_TRUE(fs::is_character_file(fs::symlink_status("/dev/null")));
  o.write_resolved_config((dir / "fresh.yaml").string());
  EXPECT_TRUE(fs::is_regular_file(dir / "fresh.yaml.config.yaml"));
}

// The error OptionSet::check_config throws for `text` read as Demo's options, whose value
// checks are `check_values` (nullptr when none).
std::unique_ptr<Error> config_check_error(
    const std::string& text,
    const std::function<void(const Demo&, const OptionSet&)>& check_values = nullptr) {
  Demo d;
  OptionSet o("demo", "summary");
  declare(o, d);
  o.require("input");
  try {
    o.check_config(text, "c.config.yaml", [&] {
      EXPECT_FALSE(o.from_command_line());
      if (check_values) check_values(d, o);
    });
  } catch (const InputError& e) {
    return std::make_unique<InputError>(e);
  } catch (const Error& e) {
    return std::make_unique<Error>(e);
  }
  return nullptr;
}

TEST(CheckConfig, ReadsAConfigAloneThroughTheOptionTable) {
  // Valid: nothing thrown, and the required --input is not asked for (a command line adds it).
  EXPECT_FALSE(config_check_error("# resolved\ngate_m: 0.5\nmode: \"default\"\nfast: true\n"));
  // What --config refuses, as it words it, with the line.
  const struct {
    std::string text;
    std::string message;
    int line;
  } cases[] = {
      {"gate_m: 0.1\ngate_mm: 3\n", "unknown key 'gate_mm'", 2},
      {"iterations: [1, 2]\n", "key 'iterations' needs a single value", 1},
      {"iterations: 1.5\n", "", 1},
      {"gate_m: abc\n", "key 'gate_m': 'abc' is not a number", 1},
      {"mode: other\n", "key 'mode': 'other' is not one of paper, default", 1},
      {"fast: maybe\n", "key 'fast': expected true or false, got 'maybe'", 1},
      {"gate_m: 0.1\ngate_m: 0.2\n", "key 'gate_m' given twice", 2},
      {"gate_m: 0.1\n---\ngate_m: 0.2\n",
       "more than one YAML document (a second one starts at '---')", 2},
      {"- gate_m\n", "config must be a mapping of option names to values", 0},
      {"# nothing\n", "empty YAML document", 0},
  };
  for (const auto& c : cases) {
    const auto e = config_check_error(c.text);
    ASSERT_TRUE(e) << c.text;
    const auto* input = dynamic_cast<const InputError*>(e.get());
    ASSERT_TRUE(input) << c.text << ": " << e->what();
    if (!c.message.empty()) {
      EXPECT_EQ(e->message(), c.message) << c.text;
    }
    EXPECT_EQ(e->file(), "c.config.yaml") << c.text;
    EXPECT_EQ(e->line(), c.line) << c.text;
  }
}

// The tool's checks of the values run on the merged fields: validate() names the key with its
// line; a check worded after the flag (a UsageError) names the file.
TEST(CheckConfig, RunsTheValueChecksOnTheMergedValues) {
  const auto gate_check = [](const Demo& d, const OptionSet& o) {
    o.validate([&] {
      if (!(d.gate_m > 0)) throw InputError("gate_m must be > 0");
    });
    if (d.iterations < 1) throw UsageError("--iterations must be >= 1");
  };
  EXPECT_FALSE(config_check_error("# fine\ngate_m: 0.5\niterations: 3\n", gate_check));
  const auto by_key = config_check_error("# bad\niterations: 3\ngate_m: -1\n", gate_check);
  ASSERT_TRUE(by_key);
  ASSERT_TRUE(dynamic_cast<const InputError*>(by_key.get()));
  EXPECT_EQ(by_key->describe(), "gate_m must be > 0, in c.config.yaml:3");
  const auto by_flag = config_check_error("# bad\niterations: 0\n", gate_check);
  ASSERT_TRUE(by_flag);
  ASSERT_TRUE(dynamic_cast<const InputError*>(by_flag.get()));
  EXPECT_EQ(by_flag->describe(), "--iterations must be >= 1, in c.config.yaml");
  // After parse() the options are a command line's.
  Demo d;
  OptionSet o("demo", "summary");
  declare(o, d);
  Args a({"--gate-m", "1"});
  ASSERT_TRUE(o.parse(a.argc(), a.argv()));
  EXPECT_TRUE(o.from_command_line());
}

// inspect-file refuses a resolved configuration exactly when, and as, the tool's --config does
// (audit: it had read any mapping), the checks the tool makes of the values after parsing
// included (voxel: -1 had passed).
TEST(CheckConfig, InspectFileGivesTheToolsOwnMessage) {
  roverkit::testing::TempDir dir;
  const std::string header = "# resolved configuration of register 0.1.0 (replay with --config)\n";
  const struct {
    std::string body;
    int exit;
  } cases[] = {{"mode: \"paper\"\nvoxel: 0.01\n", 0},
               {"voxel: 0.01\nvoxle: 2\n", 2},
               {"voxel: abc\n", 2},
               {"mode: fast\n", 2},
               {"voxel: [1, 2]\n", 2},
               {"voxel: 0.01\n---\nvoxel: 2\n", 2},
               {"pairs_back: 1.5\n", 2},
               {"reject_boundary: maybe\n", 2},
               {"voxel: -1\n", 2},
               {"turn_guesses_above_deg: 400\n", 2},
               {"gate_factor: 0\n", 2},
               {"pairs_back: 0\n", 2},
               {"jobs: 300\n", 2},
               // (init: the tool's command line below gives --fixed, which would name the flag)
               {"dataset: \"ds\"\ninit: \"T.yaml\"\n", 2},
               {"init: \"T.yaml\"\ninit_xyzrpy: \"0,0,0,0,0,0\"\n", 2},
               {"init_xyzrpy: \"0,0,0\"\n", 2},
               {"dataset: \"ds\"\npairs_back: 2\n", 0}};
  for (const auto& c : cases) {
    const auto cfg = dir.write("T.yaml.config.yaml", header + c.body);
    ::testing::internal::CaptureStderr();
    Args inspect({"-i", cfg.string(), "-o", (dir / "summary.yaml").string()});
    const int inspect_rc = run_inspect_file(inspect.argc(), inspect.argv());
    const std::string inspect_err = ::testing::internal::GetCapturedStderr();
    // The tool itself, with the file as --config and the inputs a command line adds (it fails
    // reading them when the file is fine).
    ::testing::internal::CaptureStderr();
    Args tool({"--config", cfg.string(), "--fixed", (dir / "f.pcd").string(), "--moving",
               (dir / "m.pcd").string(), "-o", (dir / "T.yaml").string()});
    const int tool_rc = run_register(tool.argc(), tool.argv());
    const std::string tool_err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(inspect_rc, c.exit) << c.body << inspect_err;
    if (c.exit == 0) {
      EXPECT_EQ(inspect_err, "");
      EXPECT_NE(roverkit::testing::read_file(dir / "summary.yaml").find("tool: \"register\""),
                std::string::npos);
      continue;
    }
    EXPECT_EQ(tool_rc, 2) << c.body;
    const std::string prefix = "register: error: ";
    ASSERT_EQ(tool_err.rfind(prefix, 0), 0u) << tool_err;
    std::string message = tool_err.substr(prefix.size());
    // A check worded after the flag (a UsageError): the file instead of "see --help".
    const std::string see_help = " (see --help)\n";
    if (message.size() > see_help.size() &&
        message.compare(message.size() - see_help.size(), see_help.size(), see_help) == 0) {
      message = message.substr(0, message.size() - see_help.size()) + ", in " +
                io::display_name(cfg.string()) + "\n";
    }
    EXPECT_EQ(inspect_err, "inspect-file: error: " + message) << c.body;
  }
  set_log_tool_name("");
}

// Each tool's config check: the value checks it makes after parsing, not the ones that need an
// option given (a resolved config of one pair need not name a rig: --rig may come with it).
TEST(CheckConfig, EachToolChecksValuesNotPresence) {
  const struct {
    void (*check)(const std::string&, const std::string&);
    std::string text;
    std::string error;  // describe(); empty: accepted
  } cases[] = {
      {check_stereo2range_config, "left: \"l.png\"\nright: \"r.png\"\n", ""},
      {check_stereo2range_config, "rectified: true\n", ""},
      {check_stereo2range_config, "# x\nvoxel: -1\n", "voxel must be >= 0, in c:2"},
      {check_stereo2range_config, "# x\njobs: 300\n", "jobs must be in [0, 256], in c:2"},
      {check_stereo2range_config, "# x\np1: 100\np2: 50\n",
       "p1 must be less than the penalty for larger disparity changes, 50, in c:2"},
      {check_stereo2range_config, "rectified: true\nbaseline: -0.1\n",
       "baseline must be > 0 m, in c:2"},
      // Conflicts of two keys: named as keys, at the later one's line.
      {check_stereo2range_config, "rectified: true\nrig: \"rig.yaml\"\n",
       "rectified replaces rig: give one of them (rectified at line 1), in c:2"},
      {check_stereo2range_config, "rectified: true\nframe: \"rover\"\n",
       "rectified has no rover frame: use frame camera (rectified at line 1), in c:2"},
      {check_stereo2range_config, "dataset: \"ds\"\nleft: \"l.png\"\n",
       "dataset writes maps/ itself: no left, --right, -o, --disparity or --rectified (dataset "
       "at line 1), in c:2"},
      {check_stereo2range_config, "output: \"m.pcd\"\ndataset: \"ds\"\n",
       "dataset writes maps/ itself: no --left, --right, output, --disparity or --rectified "
       "(output at line 1), in c:2"},
      {check_stereo2range_config, "output: \"-\"\ndisparity: \"-\"\n",
       "output - and disparity - would both go to standard output: give one a file (output at "
       "line 1), in c:2"},
      {check_fuse_odometry_config, "mode: \"ekf\"\n", ""},
      {check_fuse_odometry_config, "# x\nq_phi: -1\n", "q_phi must be finite and >= 0, in c:2"},
      {check_fuse_odometry_config, "mode: \"dead-reckoning\"\nq_phi: -1\n", ""},
      {check_fuse_odometry_config, "dataset: \"ds\"\nodometry: \"o.csv\"\n",
       "give dataset DIR or odometry FILE (dataset at line 1), in c:2"},
      {check_fuse_odometry_config, "mode: \"dead-reckoning\"\nregistration: \"r.csv\"\n",
       "registration is read only by mode registration and ekf (mode at line 1), in c:2"},
      {check_register_config, "init: \"T.yaml\"\ninit_xyzrpy: \"0,0,0,0,0,0\"\n",
       "give init or init_xyzrpy, not both (init at line 1), in c:2"},
      {check_register_config, "dataset: \"ds\"\ninit_xyzrpy: \"0,0,0,0,0,0\"\n",
       "dataset registers its own maps: no --fixed, --moving, --init or --aligned (dataset at line 1), in "
       "c:2"},
      {check_evaluate_trajectory_config, "align: \"sim3\"\n", ""},
      {check_evaluate_trajectory_config, "delta: 0\n", "delta must be > 0, in c:1"},
      {check_evaluate_trajectory_config, "kitti_lengths: \"100,-1\"\n",
       "--kitti-lengths: lengths must be > 0, in c"},
      {check_evaluate_trajectory_config, "estimate_times: \"t.txt\"\n",
       "estimate_times/--reference-times need --format kitti, in c:1"},
      {check_evaluate_trajectory_config, "estimate: \"-\"\nreference: \"-\"\n",
       "only one of estimate and reference can be standard input (estimate at line 1), in c:2"},
      {check_drive_rover_config, "seed: 3\n", ""},
      {check_drive_rover_config, "max_steps: -2\n", "max_steps must be -1 (all) or >= 0, in c:1"},
      {check_drive_rover_config, "resume: true\nforce: true\n",
       "resume and force conflict (resume at line 1), in c:2"},
      {check_drive_rover_config, "check: \"ds\"\nmax_steps: -2\n", ""},  // --check takes no other
  };
  for (const auto& c : cases) {
    std::string error;
    try {
      c.check(c.text, "c");
    } catch (const InputError& e) {
      error = e.describe();
    }
    EXPECT_EQ(error, c.error) << c.text;
  }
}

TEST(RunGuarded, MapsErrorsToExitCodes) {
  const LogLevel saved = log_level();
  set_log_level(LogLevel::kQuiet);
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(run_guarded("t", [] { return 0; }), 0);
  EXPECT_EQ(run_guarded("t", [] { return 1; }), 1);
  EXPECT_EQ(run_guarded("t", []() -> int { throw UsageError("u"); }), 2);
  EXPECT_EQ(run_guarded("t", []() -> int { throw InputError("bad", "f.csv", 3); }), 2);
  EXPECT_EQ(run_guarded("t", []() -> int { throw ComputationError("no convergence"); }), 1);
  EXPECT_EQ(run_guarded("t", []() -> int { throw OutputError("disk full", "o.yaml"); }), 1);
  EXPECT_EQ(run_guarded("t", []() -> int { throw std::runtime_error("x"); }), 1);
  EXPECT_EQ(run_guarded("t", []() -> int { throw 42; }), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("t: error: bad, in f.csv:3\n"), std::string::npos);
  EXPECT_NE(err.find("t: error: no convergence\n"), std::string::npos);
  set_log_level(saved);
}

}  // namespace
}  // namespace roverkit::cli
