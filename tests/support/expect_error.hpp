#pragma once
/// @file Test helpers for error paths: run a callable, expect a typed roverkit error, and return
/// it so the test can check its message, file and line; and a file-size limit that stands in
/// for a full disk.

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <exception>
#include <utility>

#include "roverkit/core/error.hpp"

namespace roverkit::testing {

/// Runs `f`, expects an error of type E, and returns it (a stand-in error after a test failure).
template <typename E, typename F>
E expect_error(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected another error type, got: " << e.what();
    return E("<wrong exception>");
  }
  ADD_FAILURE() << "expected an error, nothing was thrown";
  return E("<nothing thrown>");
}

template <typename F>
InputError expect_input_error(F&& f) {
  return expect_error<InputError>(std::forward<F>(f));
}

/// Limits the size of files this process may write, for the duration of its scope (a full disk
/// for the atomicity tests); writes beyond it fail with EFBIG instead of raising SIGXFSZ.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    getrlimit(RLIMIT_FSIZE, &saved_);
    rlimit r = saved_;
    r.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &r);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, old_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit saved_{};
  void (*old_handler_)(int) = nullptr;
};

}  // namespace roverkit::testing
