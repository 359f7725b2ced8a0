#pragma once
/// @file The error boundary of every tool (style.md practice 6): the body runs inside it; typed
/// errors become one line `<tool>: error: <what>, in <file>[:<line>]` on stderr and exit codes
/// 0 success, 1 failed computation, 2 bad usage or bad input (design.md).

#include <functional>

namespace roverkit::cli {

/// Exit codes of design.md.
enum ExitCode : int { kExitOk = 0, kExitFailed = 1, kExitBadInput = 2 };

/// Runs `body` (which returns 0 or 1) and maps exceptions to exit codes. Also sets the log prefix.
int run_guarded(const char* tool, const std::function<int()>& body);

}  // namespace roverkit::cli
