#include "roverkit/core/error.hpp"

namespace roverkit {

namespace {
// Messages quote bytes from corrupt files: keep them printable (a NUL would cut what() short).
std::string printable(std::string s) {
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return s;
}

std::string compose_what(const std::string& what, const std::string& file, int line) {
  if (file.empty()) return what;
  std::string s = what + ", in " + file;
  if (line > 0) s += ":" + std::to_string(line);
  return s;
}
}  // namespace

Error::Error(const std::string& what, std::string file, int line)
    : std::runtime_error(compose_what(printable(what), file, line)),
      message_(printable(what)),
      file_(std::move(file)),
      line_(line) {}

std::string Error::describe() const { return std::runtime_error::what(); }

namespace detail {
void assert_fail(const char* expr, const char* file, int line, const std::string& msg) {
  throw InternalError(std::string("internal check failed (") + expr + "): " + msg, file, line);
}
}  // namespace detail

}  // namespace roverkit
