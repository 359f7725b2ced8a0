// Stall detection of a running move (devices::StallDetector, hardware.md §2.1 step 4): a wheel
// held still is a stall after stall_s at ordinary speeds and after two counts' worth of profile at
// slow ones; the slowest moves a plan and a rover config allow never stall on their own profile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "roverkit/devices/motor_controller.hpp"
#include "roverkit/io/plan.hpp"
#include "roverkit/sim/rover_config.hpp"

namespace roverkit::devices {
namespace {

constexpr double kPollS = 0.05;  // drive-rover polls the encoders at 20 Hz
constexpr double kStallS = 0.5;  // safety.stall_s default

/// An encoder reading of the profile at `t_s`, quantised as the sim drive quantises (floor of the
/// counts from a start `offset_counts` into a count).
WheelRad reading(const WheelMove& m, const DriveLimits& lim, double offset_counts, double t_s) {
  const double k = lim.counts_per_rad();
  const auto side = [&](double delta) {
    const double rad =
        offset_counts / k + trapezoid_position(delta, m.rate_rad_s, m.accel_rad_s2, t_s);
    return std::floor(rad * k) / k;
  };
  return {side(m.delta.left_rad), side(m.delta.right_rad)};
}

struct PollResult {
  bool stalled = false;
  double at_s = 0.0;             // when the stall was reported
  double still_s = 0.0;          // StallDetector::still_s() then
  double longest_still_s = 0.0;  // the longest stillness seen (the old rule's input)
};

/// Polls a move at 20 Hz until `until_s`, the wheels following the profile up to `hold_s` and
/// still after it; stops at the first stall.
PollResult poll(const WheelMove& m, const DriveLimits& lim, double offset_counts, double until_s,
                double hold_s) {
  const WheelRad start = reading(m, lim, offset_counts, 0.0);
  StallDetector stall(m, lim, kStallS, start);
  PollResult r;
  for (long long i = 1; i * kPollS <= until_s; ++i) {
    const double t = static_cast<double>(i) * kPollS;
    const bool stalled = stall.update(t, reading(m, lim, offset_counts, std::min(t, hold_s)));
    r.longest_still_s = std::max(r.longest_still_s, stall.still_s());
    if (stalled) {
      r.stalled = true;
      r.at_s = t;
      r.still_s = stall.still_s();
      return r;
    }
  }
  return r;
}

TEST(StallDetector, AWheelHeldAtCruiseStallsAfterStallS) {
  DriveLimits lim;                             // 4096 counts per revolution
  const WheelMove m{{10.0, 10.0}, 1.0, 10.0};  // 650 counts/s at cruise
  const PollResult r = poll(m, lim, 0.0, 20.0, 2.0);
  ASSERT_TRUE(r.stalled);
  EXPECT_GT(r.still_s, kStallS);
  EXPECT_LE(r.still_s, kStallS + kPollS + 1e-9);  // the same as the plain rule
  // Moving wheels at that speed never stall.
  EXPECT_FALSE(poll(m, lim, 0.0, 20.0, 20.0).stalled);
}

TEST(StallDetector, TheSlowestAllowedMovesDoNotStallOnTheirOwnProfile) {
  // Audit defect: the plan's lowest speed or acceleration (1e-4 m/s, 1e-4 m/s^2) turned the SRR's
  // wheels a count less often than every stall_s, and the first move faulted as a stall. Every
  // corner of the plan and rover bounds: speed and acceleration, wheel radius, encoder counts.
  namespace b = sim::rover_bounds;
  for (const double speed : {io::kSpeedMps[0], 0.05}) {
    for (const double accel : {io::kAccelMps2[0], 0.1}) {
      for (const double radius : {b::kWheelRadiusM[0], 0.0635, b::kWheelRadiusM[1]}) {
        for (const int cpr : {b::kEncoderCountsPerRev[0], 4096}) {
          DriveLimits lim;
          lim.counts_per_rev = cpr;
          // 5 cm, or the shortest move the encoders resolve (DriveLimits::min_counts).
          const double rad = std::max(0.05 / radius, 1.01 * lim.min_counts * lim.rad_per_count());
          for (const double right : {rad, -rad, 0.5 * rad}) {  // a drive, a turn, an arc
            const WheelMove m{{rad, right}, speed / radius, accel / radius};
            const double end_s = trapezoid_duration_s(rad, m.rate_rad_s, m.accel_rad_s2);
            for (const double offset : {0.0, 0.5, 0.999}) {
              const PollResult r = poll(m, lim, offset, end_s + 2.0, end_s + 2.0);
              EXPECT_FALSE(r.stalled) << "speed " << speed << " accel " << accel << " radius "
                                      << radius << " cpr " << cpr << " offset " << offset
                                      << ": stall at " << r.at_s << " s of " << end_s << " s";
            }
          }
        }
      }
    }
  }
  // The case of the audit: the plain rule (still for stall_s) would have faulted.
  DriveLimits lim;
  const WheelMove slow{{0.05 / 0.0635, 0.05 / 0.0635}, 1e-4 / 0.0635, 1e-4 / 0.0635};
  EXPECT_GT(poll(slow, lim, 0.0, 100.0, 100.0).longest_still_s, kStallS);
}

TEST(StallDetector, AWheelHeldAtTheSlowestSpeedStillStalls) {
  // The SRR at 1e-4 m/s: 1.03 counts/s. Held from 100 s on, the stall is reported once the profile
  // has gone two counts past the last change, about 2 s later.
  DriveLimits lim;
  const double r = 0.0635;
  const WheelMove m{{0.05 / r, 0.05 / r}, 1e-4 / r, 1e-4 / r};
  const double counts_per_s = m.rate_rad_s * lim.counts_per_rad();
  const PollResult p = poll(m, lim, 0.3, 400.0, 100.0);
  ASSERT_TRUE(p.stalled);
  EXPECT_GT(p.at_s, 100.0 + kStallS);
  EXPECT_LE(p.at_s, 100.0 + StallDetector::kStallCounts / counts_per_s + 2 * kPollS);
  // On the ramp from rest at 1e-4 m/s^2 (1.03 counts/s^2, towards 0.05 m/s), a wheel that never
  // turns is a stall once the profile is two counts along: after about 2 s.
  const WheelMove ramp{m.delta, 0.05 / r, 1e-4 / r};
  const PollResult start = poll(ramp, lim, 0.0, 400.0, 0.0);
  ASSERT_TRUE(start.stalled);
  EXPECT_NEAR(
      start.at_s,
      std::sqrt(2.0 * StallDetector::kStallCounts / (ramp.accel_rad_s2 * lim.counts_per_rad())),
      kPollS);
}

}  // namespace
}  // namespace roverkit::devices
