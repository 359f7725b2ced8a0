#pragma once
/// @file The shared option handling of every tool (design.md, "Tools"; style.md practice 3).
/// Each flag is bound by pointer to a field of the tool's Options struct, whose in-class value is
/// the default: --help shows the true defaults, and `--config FILE.yaml` keys go through the same
/// table (flag name with '-' read as '_'; unknown keys are errors). Command-line flags override
/// the config file. Boost.ProgramOptions parses the command line (kept out of this header).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"

namespace roverkit::cli {

class OptionSet {
 public:
  /// @param tool  the tool's name ("evaluate-trajectory"); @param summary  one line.
  OptionSet(std::string tool, std::string summary);
  ~OptionSet();
  OptionSet(const OptionSet&) = delete;
  OptionSet& operator=(const OptionSet&) = delete;

  /// Binds `--name VALUE` to *value; the current *value is the default shown in --help.
  void add(const std::string& name, std::string* value, const std::string& help);
  void add(const std::string& name, double* value, const std::string& help);
  void add(const std::string& name, int* value, const std::string& help);
  void add(const std::string& name, std::uint64_t* value, const std::string& help);
  /// A switch: `--name` sets true; `--name=false` and `name: false` in a config also work.
  void add(const std::string& name, bool* value, const std::string& help);
  /// A string restricted to `choices` (listed in --help; anything else is a UsageError).
  void add_choice(const std::string& name, std::string* value, std::vector<std::string> choices,
                  const std::string& help);
  /// A comma-separated list of numbers kept as its text ("0,0,0.1"): each item is checked when
  /// parsed, so an empty item (",", "1,,2", a trailing "1,2,") is a bad value; "" means unset.
  void add_number_list(const std::string& name, std::string* value, const std::string& help);
  /// Marks an option as required (a UsageError names it when absent after merging the config).
  void require(const std::string& name);
  /// Marks string options whose values name files the tool reads: check_output refuses an output
  /// that is one of them (io::check_not_an_input), as the run would replace its own input.
  void inputs(const std::vector<std::string>& names);
  /// Shorthand flags, e.g. alias("o", "output") gives `-o FILE`.
  void alias(const std::string& short_name, const std::string& name);
  /// One worked example shown by --help.
  void set_example(const std::string& example);

  /// Parses the command line (and --config). Returns false when --help or --version was
  /// printed, in which case the tool returns 0. Throws UsageError on bad usage.
  bool parse(int argc, char** argv);
  /// Reads a configuration on its own, as `--config` reads one but with no command line (for
  /// inspect-file and the dataset check: a tool's resolved `<output>.config.yaml`), then runs
  /// `check_values`, the tool's checks of its parsed option values. Throws what --config throws
  /// (an InputError with file:line: unknown or repeated key, wrong type, not a choice, a second
  /// YAML document) and what the checks throw; a UsageError of theirs, worded after the flags
  /// ("--pairs-back must be in [1, 16]"), becomes an InputError naming `file`. Required options
  /// are not asked for, and from_command_line() is false: a command line may complete the file.
  void check_config(const std::string& text, const std::string& file,
                    const std::function<void()>& check_values);
  /// True once parse() has read a command line (the options are the run's, in full); false for
  /// check_config(), where the checks that an option is given, or of the output paths, do not
  /// apply.
  bool from_command_line() const;

  /// True when the option was set on the command line or in the config file.
  bool given(const std::string& name) const;
  /// Runs a library options struct's check() on the bound fields. Its InputError names a struct
  /// field ("voxel_m must be >= 0"); the option whose storage the failure is about (the one
  /// whose default, put back, changes the outcome) is named instead as the user gave it:
  /// "--voxel must be >= 0" (UsageError), or "voxel must be >= 0, in f.yaml:3" (InputError) when
  /// a --config file set it. Without such an option the error is rethrown unchanged.
  void validate(const std::function<void()>& check) const;
  /// Throws the error of options that cannot go together (or not with the inputs): `text` is
  /// worded after the flags, naming each of `names` as `--name` (or its alias, `-o`), and is
  /// thrown unchanged as a UsageError when none of them came from a --config file ("--resume and
  /// --force conflict"). Otherwise each one the file set is named as its key, and the error is an
  /// InputError at the line of the last of them; an earlier one's line is said before that:
  /// "resume and --force conflict, in run.yaml:2", "resume and force conflict (resume at line 2),
  /// in run.yaml:3". A name `text` does not spell still counts for the line.
  [[noreturn]] void conflict(const std::string& text, const std::vector<std::string>& names) const;
  /// Re-throws an options struct's check() error (whose message starts with a field name, as
  /// "q_phi must be >= 0") naming the option with that key, or that key and a unit suffix
  /// ("voxel_m": voxel), as validate() does. Prefer validate(), which finds it by storage.
  [[noreturn]] void rethrow_from_config(const InputError& error) const;
  /// The full --help text.
  std::string help_text() const;
  /// Every option after merging defaults, config and flags, as YAML that `--config` accepts.
  std::string resolved_yaml() const;
  /// Writes resolved_yaml() atomically to `<output>.config.yaml` (nothing for output `-` or
  /// another special output, io::is_special_output: no `/dev/null.config.yaml`).
  void write_resolved_config(const std::string& output_path) const;
  /// Checks before any work that `output_path` and the `<output>.config.yaml` that
  /// write_resolved_config() will write can be written (io::check_output_path: a UsageError
  /// naming the path), and that neither is an input (check_not_an_input). Nothing for an empty
  /// path.
  void check_output(const std::string& output_path,
                    const std::vector<io::NamedPath>& extra_inputs = {}) const;
  /// The checks of a second output file beside `main_output` (-o), such as --disparity: `path`
  /// can be written and is not an input (as check_output), and is not `main_output` or its
  /// resolved config (UsageError "--<name> names the same file as -o or its resolved config").
  /// Nothing for an empty path. That both are `-` is the caller's conflict() (it holds for a
  /// config too).
  void check_second_output(const std::string& name, const std::string& path,
                           const std::string& main_output) const;
  /// UsageError when `output_path` names the file of an inputs() option or one of
  /// `extra_inputs` (those a dataset implies): the run would replace what it reads.
  void check_not_an_input(const std::string& output_path,
                          const std::vector<io::NamedPath>& extra_inputs = {}) const;
  const std::string& tool() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The first line of every resolved configuration (resolved_yaml): this, then the tool's name.
inline constexpr const char* kResolvedConfigLine = "# resolved configuration of ";

/// "<output>.config.yaml" beside an output file.
std::filesystem::path resolved_config_path(const std::string& output_path);

}  // namespace roverkit::cli
