// The libFuzzer entry points every target shares (compiled into each): UBSan stops at the first
// error, and roverkit's logs are silenced ("dropped N non-finite points" on every input).
// range_map_io silences PCL's console itself.
#include "roverkit/core/log.hpp"

extern "C" const char* __ubsan_default_options() { return "halt_on_error=1:print_stacktrace=1"; }

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  roverkit::set_log_level(roverkit::LogLevel::kQuiet);
  return 0;
}
