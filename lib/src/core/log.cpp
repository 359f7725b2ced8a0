#include "roverkit/core/log.hpp"

#include <iostream>
#include <mutex>

namespace roverkit {

namespace {
LogLevel g_level = LogLevel::kWarning;
std::string& tool_name() {
  static std::string name = "roverkit";
  return name;
}
const char* level_name(LogLevel level) {
  switch (level) {
    case LogLevel::kError: return "error";
    case LogLevel::kWarning: return "warning";
    case LogLevel::kInfo: return "info";
    case LogLevel::kDebug: return "debug";
    case LogLevel::kQuiet: break;
  }
  return "log";
}
}  // namespace

std::mutex& stderr_mutex() {
  static std::mutex m;
  return m;
}

void set_log_level(LogLevel level) { g_level = level; }
LogLevel log_level() { return g_level; }
void set_log_tool_name(const std::string& name) { tool_name() = name; }
const std::string& log_tool_name() { return tool_name(); }

void log_line(LogLevel level, const std::string& message) {
  if (g_level < level) return;
  std::lock_guard<std::mutex> lock(stderr_mutex());
  std::cerr << tool_name() << ": " << level_name(level) << ": " << message << '\n';
}

void log_progress_line(const std::string& message) {
  if (g_level == LogLevel::kQuiet) return;
  std::lock_guard<std::mutex> lock(stderr_mutex());
  std::cerr << tool_name() << ": " << message << '\n';
}

}  // namespace roverkit
