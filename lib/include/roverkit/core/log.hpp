#pragma once
/// @file Logging to stderr only (stdout is reserved for data, so tools pipe).

#include <mutex>
#include <sstream>
#include <string>

namespace roverkit {

enum class LogLevel { kQuiet = 0, kError = 1, kWarning = 2, kInfo = 3, kDebug = 4 };

/// Process-wide level; tools set it from --quiet / --verbose. Default kWarning... kInfo.
void set_log_level(LogLevel level);
LogLevel log_level();
/// Name of the running tool, used as the log line prefix ("register: warning: ...").
void set_log_tool_name(const std::string& name);
const std::string& log_tool_name();

/// Held by whatever writes to the process's stderr or redirects it (the log, the progress bar,
/// image reading's capture of libpng's messages), so that threads neither interleave lines nor
/// write into another's capture.
std::mutex& stderr_mutex();

/// Writes one line "<tool>: <level>: <message>" to stderr when `level` is enabled.
void log_line(LogLevel level, const std::string& message);
/// Writes one progress line "<tool>: <message>" to stderr unless the level is kQuiet.
void log_progress_line(const std::string& message);

namespace detail {
template <typename... Args>
std::string concat(const Args&... args) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  (s << ... << args);
  return s.str();
}
}  // namespace detail

template <typename... Args>
void log_warning(const Args&... args) {
  if (log_level() >= LogLevel::kWarning) log_line(LogLevel::kWarning, detail::concat(args...));
}
template <typename... Args>
void log_info(const Args&... args) {
  if (log_level() >= LogLevel::kInfo) log_line(LogLevel::kInfo, detail::concat(args...));
}
template <typename... Args>
void log_debug(const Args&... args) {
  if (log_level() >= LogLevel::kDebug) log_line(LogLevel::kDebug, detail::concat(args...));
}

}  // namespace roverkit
