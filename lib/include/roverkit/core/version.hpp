#pragma once
#include <string>

namespace roverkit {
/// The roverkit version ("0.1.0"), with the git revision when built from a checkout.
std::string version_string();
}  // namespace roverkit
