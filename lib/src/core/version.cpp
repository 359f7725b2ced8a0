#include "roverkit/core/version.hpp"

#ifndef ROVERKIT_VERSION
#define ROVERKIT_VERSION "0.0.0"
#endif
#ifndef ROVERKIT_GIT_REVISION
#define ROVERKIT_GIT_REVISION ""
#endif

namespace roverkit {
std::string version_string() {
  std::string v = ROVERKIT_VERSION;
  const std::string rev = ROVERKIT_GIT_REVISION;
  if (!rev.empty()) v += " (" + rev + ")";
  return v;
}
}  // namespace roverkit
