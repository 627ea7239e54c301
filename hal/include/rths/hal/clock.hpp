#pragma once
// A monotonic clock: nanoseconds since an arbitrary, fixed origin (boot on Linux), never stepped
// backwards and never adjusted by wall-clock changes. The time base of deadlines, tick lateness and
// CanPort receive timestamps.
//
// Backends: LinuxMonotonicClock (hal/linux: CLOCK_MONOTONIC); tests inject their own.
// Implementations must be cheap (a vDSO call on Linux, a timer register read on a microcontroller),
// must not block, allocate or throw, and may be called from any thread.

#include <cstdint>

namespace rths::hal {

class Clock {
 public:
  Clock() = default;
  Clock(const Clock&) = delete;
  Clock& operator=(const Clock&) = delete;
  virtual ~Clock() = default;

  // Current monotonic time [ns]. Successive calls never return a smaller value.
  virtual std::uint64_t now_ns() const = 0;
};

}  // namespace rths::hal
