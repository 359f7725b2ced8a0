#pragma once
/// @file Typed errors. Library code throws these; only a tool's error boundary (cli/tool.hpp)
/// catches them and maps them to the exit codes of design.md: bad usage or bad input -> 2,
/// a computation that failed -> 1.

#include <stdexcept>
#include <string>

namespace roverkit {

/// Base of every roverkit error: a message, and optionally the file and line it concerns.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what, std::string file = {}, int line = 0);
  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }   ///< 1-based; 0 when unknown.
  const std::string& message() const noexcept { return message_; }
  /// "<what>, in <file>[:<line>]" as design.md's error line wants it (no tool prefix).
  std::string describe() const;

 private:
  std::string message_;
  std::string file_;
  int line_ = 0;
};

/// Bad command-line usage: unknown flag or config key, bad option value (exit 2).
class UsageError : public Error {
 public:
  using Error::Error;
};

/// Bad input: missing, unreadable or corrupt file, wrong sizes, NaN values (exit 2).
class InputError : public Error {
 public:
  using Error::Error;
};

/// The computation failed (e.g. no convergence, nothing left after filtering) (exit 1).
class ComputationError : public Error {
 public:
  using Error::Error;
};

/// An output could not be written (exit 1: the input was fine, the run failed).
class OutputError : public Error {
 public:
  using Error::Error;
};

/// Internal invariant violated: a bug in roverkit, not in the input (exit 1).
class InternalError : public Error {
 public:
  using Error::Error;
};

namespace detail {
[[noreturn]] void assert_fail(const char* expr, const char* file, int line, const std::string& msg);
}  // namespace detail

}  // namespace roverkit

/// Invariant check that stays on in Release builds (unlike assert).
#define ROVERKIT_ASSERT(expr, msg)                                              \
  do {                                                                          \
    if (!(expr)) ::roverkit::detail::assert_fail(#expr, __FILE__, __LINE__, msg); \
  } while (false)
