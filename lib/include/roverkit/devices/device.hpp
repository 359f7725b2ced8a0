#pragma once
/// @file What every device has (hardware.md §1): open() connects and identifies and never moves;
/// health() reports; arm() allows motion from then on; stop() is the one stop path, noexcept.

#include <string>

namespace roverkit::devices {

struct DeviceHealth {
  bool ok = true;
  std::string detail;         ///< one line: firmware, battery, status bits, or what is wrong
  double battery_v = 0.0;     ///< main battery (V); 0 where the device has none
};

class Device {
 public:
  virtual ~Device() = default;
  /// Connects and identifies; never moves. Throws a typed error (InputError for a wrong device or
  /// configuration, ComputationError for a device that does not answer).
  virtual void open() = 0;
  virtual DeviceHealth health() = 0;
  /// Motion is allowed from here on (hardware refuses start_move before).
  virtual void arm() = 0;
  /// Stops any motion; safe to call at any time, any number of times.
  virtual void stop() noexcept = 0;
  /// The backend's name, for logs ("sim", "roboclaw", ...).
  virtual std::string backend() const = 0;
};

}  // namespace roverkit::devices
