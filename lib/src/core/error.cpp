#include "roverkit/core/error.hpp"

namespace roverkit {

namespace {
std::string compose_what(const std::string& what, const std::string& file, int line) {
  if (file.empty()) return what;
  std::string s = what + ", in " + file;
  if (line > 0) s += ":" + std::to_string(line);
  return s;
}
}  // namespace

Error::Error(const std::string& what, std::string file, int line)
    : std::runtime_error(compose_what(what, file, line)),
      message_(what),
      file_(std::move(file)),
      line_(line) {}

std::string Error::describe() const { return std::runtime_error::what(); }

namespace detail {
void assert_fail(const char* expr, const char* file, int line, const std::string& msg) {
  throw InternalError(std::string("internal check failed (") + expr + "): " + msg, file, line);
}
}  // namespace detail

}  // namespace roverkit
