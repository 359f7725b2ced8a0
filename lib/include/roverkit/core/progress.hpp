#pragma once
/// @file Progress of batch work on stderr: a redrawn bar when stderr is a terminal, otherwise one
/// line per item (so logs of batch jobs stay readable). Silent under --quiet.

#include <chrono>
#include <cstddef>
#include <string>

namespace roverkit {

class ProgressBar {
 public:
  /// @param label  what is being processed ("maps"); @param total  number of items (> 0).
  ProgressBar(std::string label, std::size_t total);
  /// Forces terminal (true) or line (false) mode; by default it follows isatty(stderr).
  ProgressBar(std::string label, std::size_t total, bool terminal);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Marks one more item done; `item` names it in line mode ("000012").
  void tick(const std::string& item = {});
  /// Ends the bar (newline in terminal mode). Called by the destructor if needed.
  void finish();
  std::size_t done() const { return done_; }

 private:
  void draw();
  std::string label_;
  std::size_t total_;
  std::size_t done_ = 0;
  bool terminal_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace roverkit
