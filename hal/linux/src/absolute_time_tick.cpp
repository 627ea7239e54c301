#include "rths/hal/linux/absolute_time_tick.hpp"

namespace rths::hal {

AbsoluteTimeTick::AbsoluteTimeTick(std::uint64_t period_ns)
    : clock_(&own_clock_), sleeper_(&own_sleeper_), period_ns_(period_ns) {}

AbsoluteTimeTick::AbsoluteTimeTick(std::uint64_t period_ns, const Clock& clock, DeadlineSleeper& sleeper)
    : clock_(&clock), sleeper_(&sleeper), period_ns_(period_ns) {}

void AbsoluteTimeTick::start() { start(clock_->now_ns() + period_ns_); }

void AbsoluteTimeTick::start(std::uint64_t start_ns) {
  start_ns_ = start_ns;
  next_index_ = 0;
  next_deadline_ns_ = start_ns;
  started_ = true;
  last_sleep_error_ = 0;
  histogram_.reset();
  counts_ = TickStatistics{};
}

TickStatus AbsoluteTimeTick::wait_next(TickInfo& out) {
  if (!started_) start();
  const std::uint64_t deadline = next_deadline_ns_;
  out = TickInfo{};
  out.index = next_index_;
  out.deadline_ns = deadline;

  bool overrun = false, sleep_failed = false;
  std::uint64_t now = clock_->now_ns();
  if (now < deadline) {
    const int e = sleeper_->sleep_until_ns(deadline);
    if (e != 0) {
      sleep_failed = true;
      last_sleep_error_ = e;
      ++counts_.sleep_errors;
    }
    now = clock_->now_ns();
  } else {
    overrun = true;
  }

  const std::uint64_t lateness = now > deadline ? now - deadline : 0;
  const std::uint64_t missed = lateness / period_ns_;
  next_index_ += missed + 1;
  next_deadline_ns_ = start_ns_ + next_index_ * period_ns_;

  histogram_.record(lateness);
  ++counts_.ticks;
  if (overrun) ++counts_.overruns;
  counts_.missed_periods += missed;
  if (missed > 0) ++counts_.late_ticks;

  out.wake_ns = now;
  out.lateness_ns = lateness;
  out.missed_periods = missed > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(missed);
  out.status = sleep_failed ? TickStatus::error
               : missed > 0 ? TickStatus::missed
               : overrun    ? TickStatus::overrun
                            : TickStatus::ok;
  return out.status;
}

TickStatistics AbsoluteTimeTick::statistics() const {
  TickStatistics s = counts_;
  s.max_lateness_ns = histogram_.max();
  s.p50_lateness_ns = histogram_.quantile(0.50);
  s.p99_lateness_ns = histogram_.quantile(0.99);
  s.mean_lateness_ns = histogram_.mean();
  return s;
}

}  // namespace rths::hal
