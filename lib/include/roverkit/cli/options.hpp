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
  /// Shorthand flags, e.g. alias("o", "output") gives `-o FILE`.
  void alias(const std::string& short_name, const std::string& name);
  /// One worked example shown by --help.
  void set_example(const std::string& example);

  /// Parses the command line (and --config). Returns false when --help or --version was
  /// printed, in which case the tool returns 0. Throws UsageError on bad usage.
  bool parse(int argc, char** argv);

  /// True when the option was set on the command line or in the config file.
  bool given(const std::string& name) const;
  /// Runs a library options struct's check() on the bound fields. Its InputError names a struct
  /// field ("voxel_m must be >= 0"); the option whose storage the failure is about (the one
  /// whose default, put back, changes the outcome) is named instead as the user gave it:
  /// "--voxel must be >= 0" (UsageError), or "voxel must be >= 0, in f.yaml:3" (InputError) when
  /// a --config file set it. Without such an option the error is rethrown unchanged.
  void validate(const std::function<void()>& check) const;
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
  /// naming the path). Nothing for an empty path.
  void check_output(const std::string& output_path) const;
  const std::string& tool() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a configuration as the tool whose entry point is `tool_main` (its run_<tool>) reads
/// `--config`, and does nothing else: the tool's OptionSet::parse() merges `text` (named `file`
/// in messages) into its own option table, then returns false, so the tool returns at once.
/// Throws what that merge throws: an InputError with file:line for an unknown or repeated key, a
/// value of the wrong type or not one of the choices, a second YAML document. The tool's later
/// checks (required options, ranges checked after parsing) are not run. For inspect-file.
void check_config_as(const std::string& tool, const std::function<int(int, char**)>& tool_main,
                     const std::string& text, const std::string& file);

/// "<output>.config.yaml" beside an output file.
std::filesystem::path resolved_config_path(const std::string& output_path);

}  // namespace roverkit::cli
