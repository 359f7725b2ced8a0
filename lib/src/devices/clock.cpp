#include "roverkit/devices/clock.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>

namespace roverkit::devices {

void Clock::sleep_for_s(double seconds) {
  if (!(seconds > 0.0)) return;
  sleep_until_ns(now_mono_ns() + static_cast<std::int64_t>(std::llround(seconds * 1e9)));
}

std::string format_utc_ns(std::int64_t unix_ns) {
  std::int64_t s = unix_ns / 1000000000;
  std::int64_t ms = (unix_ns % 1000000000) / 1000000;
  if (ms < 0) {
    ms += 1000;
    s -= 1;
  }
  const std::time_t t = static_cast<std::time_t>(s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

SimClock::SimClock(std::int64_t epoch_unix_s) : epoch_unix_s_(epoch_unix_s) {}

void SimClock::sleep_until_ns(std::int64_t t_ns) {
  if (t_ns > now_ns_) now_ns_ = t_ns;
}

std::string SimClock::wall_utc(std::int64_t t_ns) const {
  return format_utc_ns(epoch_unix_s_ * 1000000000 + t_ns);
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
  return format_utc_ns(real_ns + (t_ns - now_mono_ns()));
}

}  // namespace roverkit::devices
