#pragma once
/// @file The time base of a run. Hardware runs on CLOCK_MONOTONIC and the UTC wall clock; a
/// simulation runs on a simulated clock that only advances when a device waits, so a dataset is
/// byte-identical for a seed and is written as fast as the renderer allows.

#include <cstdint>
#include <string>

namespace roverkit::devices {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Monotonic time (ns).
  virtual std::int64_t now_mono_ns() const = 0;
  /// Waits (really, or by advancing simulated time) until now_mono_ns() >= t_ns.
  virtual void sleep_until_ns(std::int64_t t_ns) = 0;
  /// UTC wall-clock time of mono time t_ns, ISO 8601 with milliseconds.
  virtual std::string wall_utc(std::int64_t t_ns) const = 0;
  /// Waits `seconds` (nothing for <= 0 or NaN); beyond kMaxWaitS is an InternalError.
  void sleep_for_s(double seconds);
  static constexpr double kMaxWaitS = 1e9;
};

/// Simulated time: starts at 0 ns, which is `epoch_utc` on the wall clock (default J2000.0, a
/// fixed instant, so simulated datasets do not depend on when they were made).
class SimClock : public Clock {
 public:
  explicit SimClock(std::int64_t epoch_unix_s = 946728000 /* 2000-01-01T12:00:00Z */);
  std::int64_t now_mono_ns() const override { return now_ns_; }
  void sleep_until_ns(std::int64_t t_ns) override;
  std::string wall_utc(std::int64_t t_ns) const override;

 private:
  std::int64_t epoch_unix_s_;
  std::int64_t now_ns_ = 0;
};

/// The machine's clocks: CLOCK_MONOTONIC, and the UTC time now offset by the mono difference.
class SystemClock : public Clock {
 public:
  std::int64_t now_mono_ns() const override;
  void sleep_until_ns(std::int64_t t_ns) override;
  std::string wall_utc(std::int64_t t_ns) const override;
};

}  // namespace roverkit::devices
