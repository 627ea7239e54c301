#pragma once
// A periodic tick on absolute time: wait_next() sleeps until the next deadline of the grid
// start + k * period (never "period after I woke", so the phase never drifts), then reports how
// late the wake-up was and whether deadlines were missed.
//
// Words used here:
//   lateness  wake time - deadline of the tick served (>= 0). Scheduling latency plus, after an
//             overrun, the time the caller's work ran past the deadline.
//   overrun   wait_next() was called when its deadline had already passed: the work of the previous
//             period took longer than the period. That tick returns at once, without sleeping.
//   missed    whole periods skipped: when the wake-up is `lateness` late, the deadlines
//             floor(lateness / period) after the one served are never served, and the next
//             deadline is the first one still in the future. Skipping (not bursting to catch up)
//             keeps the controller's sampling instants on the grid; the caller sees the gap in
//             TickInfo::missed_periods and decides (the controller trips on deadline overrun).
//
// Backends: AbsoluteTimeTick (hal/linux: clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)).
// wait_next() blocks by design (it is the one blocking call of a control loop); everything else
// is O(1) except statistics(), which is O(histogram buckets). No heap, no exceptions.

#include <cstdint>

namespace rths::hal {

enum class TickStatus : std::uint8_t {
  ok,       // slept until the deadline; woke up `lateness_ns` after it
  overrun,  // the deadline had already passed on entry; no sleep, no period skipped
  missed,   // woke (or entered) a period or more late: TickInfo::missed_periods > 0 were skipped
  error,    // the sleep failed (other than by a signal); the tick returns without the guarantee
};

struct TickInfo {
  std::uint64_t index = 0;        // number of the deadline served: start + index * period
  std::uint64_t deadline_ns = 0;  // monotonic
  std::uint64_t wake_ns = 0;      // monotonic time the tick returned
  std::uint64_t lateness_ns = 0;  // wake_ns - deadline_ns
  std::uint32_t missed_periods = 0;
  TickStatus status = TickStatus::ok;
};

struct TickStatistics {
  std::uint64_t ticks = 0;           // wait_next() calls that returned
  std::uint64_t overruns = 0;        // ticks whose deadline had passed on entry
  std::uint64_t missed_periods = 0;  // total periods skipped
  std::uint64_t late_ticks = 0;      // ticks with at least one period skipped
  std::uint64_t sleep_errors = 0;
  std::uint64_t max_lateness_ns = 0;  // exact
  std::uint64_t p50_lateness_ns = 0;  // upper bounds, within 3.1 % (see LatenessHistogram)
  std::uint64_t p99_lateness_ns = 0;
  std::uint64_t mean_lateness_ns = 0;
};

class PeriodicTick {
 public:
  PeriodicTick() = default;
  PeriodicTick(const PeriodicTick&) = delete;
  PeriodicTick& operator=(const PeriodicTick&) = delete;
  virtual ~PeriodicTick() = default;

  // Blocks until the next deadline, fills `out` and returns out.status.
  virtual TickStatus wait_next(TickInfo& out) = 0;
  virtual TickStatistics statistics() const = 0;
  virtual std::uint64_t period_ns() const = 0;
};

constexpr const char* to_string(TickStatus s) {
  switch (s) {
    case TickStatus::ok: return "ok";
    case TickStatus::overrun: return "overrun";
    case TickStatus::missed: return "missed periods";
    case TickStatus::error: return "sleep error";
  }
  return "unknown";
}

}  // namespace rths::hal
