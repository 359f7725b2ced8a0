#pragma once
/// @file The shared option handling of every tool (design.md, "Tools"; style.md practice 3).
/// Each flag is bound by pointer to a field of the tool's Options struct, whose in-class value is
/// the default: --help shows the true defaults, and `--config FILE.yaml` keys go through the same
/// table (flag name with '-' read as '_'; unknown keys are errors). Command-line flags override
/// the config file. Boost.ProgramOptions parses the command line (kept out of this header).

#include <cstdint>
#include <filesystem>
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
  /// Re-throws an options struct's check() error (whose message starts with the key, as
  /// "q_phi must be >= 0") naming the --config file and line that set that key, if one did.
  [[noreturn]] void rethrow_from_config(const InputError& error) const;
  /// The full --help text.
  std::string help_text() const;
  /// Every option after merging defaults, config and flags, as YAML that `--config` accepts.
  std::string resolved_yaml() const;
  /// Writes resolved_yaml() atomically to `<output>.config.yaml` (nothing for output `-`).
  void write_resolved_config(const std::string& output_path) const;
  const std::string& tool() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// "<output>.config.yaml" beside an output file.
std::filesystem::path resolved_config_path(const std::string& output_path);

}  // namespace roverkit::cli
