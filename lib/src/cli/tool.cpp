#include "roverkit/cli/tool.hpp"

#include <iostream>
#include <new>

#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"

namespace roverkit::cli {

namespace {
void print_error(const char* tool, const std::string& what) {
  std::string line = what;
  for (char& c : line) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';  // one line, always
    else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';  // bytes from corrupt files
  }
  std::cerr << tool << ": error: " << line << std::endl;
}
}  // namespace

int run_guarded(const char* tool, const std::function<int()>& body) {
  set_log_tool_name(tool);
  try {
    return body();
  } catch (const UsageError& e) {
    print_error(tool, e.describe() + " (see --help)");
    return kExitBadInput;
  } catch (const InputError& e) {
    print_error(tool, e.describe());
    return kExitBadInput;
  } catch (const Error& e) {
    print_error(tool, e.describe());
    return kExitFailed;
  } catch (const std::bad_alloc&) {
    print_error(tool, "out of memory");
    return kExitFailed;
  } catch (const std::exception& e) {
    print_error(tool, std::string("unexpected failure: ") + e.what());
    return kExitFailed;
  } catch (...) {
    print_error(tool, "unknown exception");
    return kExitFailed;
  }
}

}  // namespace roverkit::cli
