#include "roverkit/devices/clock.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>

#include "roverkit/core/error.hpp"
#include "roverkit/io/dataset.hpp"

namespace roverkit::devices {

void Clock::sleep_for_s(double seconds) {
  if (!(seconds > 0.0)) return;
  // Nanoseconds in an int64_t end after 292 years; a wait beyond 30 years is a caller's bug (plans
  // and rover configs bound every time), never a silent overflow to no wait at all.
  if (!(seconds <= kMaxWaitS)) {
    throw InternalError("clock: a wait of " + std::to_string(seconds) + " s is beyond " +
                        std::to_string(kMaxWaitS) + " s");
  }
  sleep_until_ns(now_mono_ns() + static_cast<std::int64_t>(std::llround(seconds * 1e9)));
}

SimClock::SimClock(std::int64_t epoch_unix_s) : epoch_unix_s_(epoch_unix_s) {}

void SimClock::sleep_until_ns(std::int64_t t_ns) {
  if (t_ns > now_ns_) now_ns_ = t_ns;
}

std::string SimClock::wall_utc(std::int64_t t_ns) const {
  return io::format_utc_ns(epoch_unix_s_ * 1000000000 + t_ns);
}

std::int64_t SystemClock::now_mono_ns() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void SystemClock::sleep_until_ns(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = t_ns / 1000000000;
  ts.tv_nsec = t_ns % 1000000000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

std::string SystemClock::wall_utc(std::int64_t t_ns) const {
  timespec real{};
  clock_gettime(CLOCK_REALTIME, &real);
  const std::int64_t real_ns = static_cast<std::int64_t>(real.tv_sec) * 1000000000 + real.tv_nsec;
  return io::format_utc_ns(real_ns + (t_ns - now_mono_ns()));
}

}  // namespace roverkit::devices
