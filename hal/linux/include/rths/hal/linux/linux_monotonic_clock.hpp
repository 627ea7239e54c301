#pragma once
// The HAL clock on Linux: CLOCK_MONOTONIC (not CLOCK_MONOTONIC_RAW, so it is the clock
// clock_nanosleep(TIMER_ABSTIME) sleeps on and deadlines and wake-ups compare exactly).
// now_ns() is a vDSO call (~20-30 ns, no system call, no lock); thread-safe.
// Also: wall-clock time for logs (realtime_ns) and the offset between the two, which converts
// the kernel's CLOCK_REALTIME socket timestamps to monotonic time.

#include <cstdint>

#include "rths/hal/clock.hpp"

namespace rths::hal {

class LinuxMonotonicClock : public Clock {
 public:
  std::uint64_t now_ns() const override;

  // CLOCK_REALTIME [ns since the Unix epoch]; steps when the system time is set.
  static std::uint64_t realtime_ns();
  // monotonic - realtime now [ns], sampled between two realtime reads (error below ~100 ns unless
  // the wall clock is stepped in between). Add it to a CLOCK_REALTIME timestamp to get monotonic.
  static std::int64_t monotonic_minus_realtime_ns();
};

}  // namespace rths::hal
