#pragma once
// Sleeping until an absolute monotonic deadline: the one blocking primitive of a periodic loop.
// An interface so that AbsoluteTimeTick can be driven by a scripted sleeper in tests (the wake-up
// times are then exact and the statistics checkable); ClockNanosleepSleeper is the real one.

#include <cstdint>

namespace rths::hal {

class DeadlineSleeper {
 public:
  DeadlineSleeper() = default;
  DeadlineSleeper(const DeadlineSleeper&) = delete;
  DeadlineSleeper& operator=(const DeadlineSleeper&) = delete;
  virtual ~DeadlineSleeper() = default;

  // Blocks until the monotonic clock reads at least deadline_ns (returns at once if it already
  // does). Returns 0, or an errno value when the sleep failed; a signal is not a failure (the
  // sleep resumes).
  virtual int sleep_until_ns(std::uint64_t deadline_ns) = 0;
};

// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, ...), restarted on EINTR. Absolute sleeps do not
// accumulate the latency of earlier wake-ups. No heap; thread-safe.
class ClockNanosleepSleeper : public DeadlineSleeper {
 public:
  int sleep_until_ns(std::uint64_t deadline_ns) override;
};

}  // namespace rths::hal
