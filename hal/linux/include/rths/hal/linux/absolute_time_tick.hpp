#pragma once
// PeriodicTick on Linux: deadlines on the grid start + k * period of CLOCK_MONOTONIC, slept to with
// clock_nanosleep(TIMER_ABSTIME) (see periodic_tick.hpp for lateness, overrun and missed periods).
//
// Lateness of every tick goes into a LatenessHistogram (p50 / p99 to 3.1 %, exact max); the
// counters and the histogram are read with statistics() from the same thread (not synchronised).
// The clock and the sleeper are injectable: tests script the wake-up times exactly.
// For a real-time loop also call RealtimeSetup::apply() on the thread that ticks.
//
// No heap, no exceptions; wait_next() costs one clock read before and one after the sleep plus
// O(1) bookkeeping. Non-copyable.

#include <cstdint>

#include "rths/hal/clock.hpp"
#include "rths/hal/lateness_histogram.hpp"
#include "rths/hal/linux/deadline_sleeper.hpp"
#include "rths/hal/linux/linux_monotonic_clock.hpp"
#include "rths/hal/periodic_tick.hpp"

namespace rths::hal {

class AbsoluteTimeTick : public PeriodicTick {
 public:
  // Precondition: period_ns > 0. The real clock and clock_nanosleep.
  explicit AbsoluteTimeTick(std::uint64_t period_ns);
  // Precondition: period_ns > 0; clock and sleeper outlive the tick and agree on the time base.
  AbsoluteTimeTick(std::uint64_t period_ns, const Clock& clock, DeadlineSleeper& sleeper);

  // Puts deadline 0 at start_ns (default: now + one period). Optional: the first wait_next()
  // starts the grid itself if start() was not called. Resets the statistics.
  void start();
  void start(std::uint64_t start_ns);

  TickStatus wait_next(TickInfo& out) override;
  TickStatistics statistics() const override;
  std::uint64_t period_ns() const override { return period_ns_; }

  const LatenessHistogram& histogram() const { return histogram_; }
  // Monotonic time of the next deadline wait_next() will serve.
  std::uint64_t next_deadline_ns() const { return next_deadline_ns_; }
  // Errno of the last failed sleep (0 if none).
  int last_sleep_error() const { return last_sleep_error_; }

 private:
  LinuxMonotonicClock own_clock_;
  ClockNanosleepSleeper own_sleeper_;
  const Clock* clock_;
  DeadlineSleeper* sleeper_;
  std::uint64_t period_ns_;
  std::uint64_t start_ns_ = 0;
  std::uint64_t next_index_ = 0;
  std::uint64_t next_deadline_ns_ = 0;
  bool started_ = false;
  int last_sleep_error_ = 0;
  LatenessHistogram histogram_{};
  TickStatistics counts_{};
};

}  // namespace rths::hal
