#include "roverkit/core/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "roverkit/core/log.hpp"

namespace roverkit {

ProgressBar::ProgressBar(std::string label, std::size_t total)
    : ProgressBar(std::move(label), total, isatty(STDERR_FILENO) == 1) {}

ProgressBar::ProgressBar(std::string label, std::size_t total, bool terminal)
    : label_(std::move(label)),
      total_(total),
      terminal_(terminal),
      start_(std::chrono::steady_clock::now()) {
  if (terminal_) draw();
}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::tick(const std::string& item) {
  ++done_;
  if (log_level() == LogLevel::kQuiet) return;  // only --quiet silences progress (design.md)
  if (terminal_) {
    draw();
  } else {
    // A line per item when stderr is not a terminal (batch logs), at the default level too.
    log_progress_line(label_ + " " + std::to_string(done_) + "/" + std::to_string(total_) +
                      (item.empty() ? "" : " " + item));
  }
}

void ProgressBar::draw() {
  if (log_level() == LogLevel::kQuiet) return;
  const int width = 30;
  const double frac = total_ ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  const int filled = static_cast<int>(frac * width + 0.5);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  char buf[64];
  std::snprintf(buf, sizeof buf, "] %zu/%zu %.1fs", done_, total_, elapsed);
  const std::lock_guard<std::mutex> lock(stderr_mutex());
  std::cerr << '\r' << log_tool_name() << ": " << label_ << " [" << std::string(filled, '#')
            << std::string(width - filled, ' ') << buf << std::flush;
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  if (terminal_ && log_level() != LogLevel::kQuiet) {
    const std::lock_guard<std::mutex> lock(stderr_mutex());
    std::cerr << '\n';
  }
}

}  // namespace roverkit
