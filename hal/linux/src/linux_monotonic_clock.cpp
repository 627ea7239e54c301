#include "rths/hal/linux/linux_monotonic_clock.hpp"

#include <cerrno>
#include <ctime>

#include "rths/hal/linux/deadline_sleeper.hpp"

namespace rths::hal {

namespace {
std::uint64_t read_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);  // cannot fail for these clock ids and a valid pointer
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000u + static_cast<std::uint64_t>(ts.tv_nsec);
}
}  // namespace

std::uint64_t LinuxMonotonicClock::now_ns() const { return read_ns(CLOCK_MONOTONIC); }

std::uint64_t LinuxMonotonicClock::realtime_ns() { return read_ns(CLOCK_REALTIME); }

std::int64_t LinuxMonotonicClock::monotonic_minus_realtime_ns() {
  // Realtime read on both sides of the monotonic one: their midpoint is the best estimate of the
  // realtime instant the monotonic value belongs to.
  const std::uint64_t r0 = read_ns(CLOCK_REALTIME);
  const std::uint64_t m = read_ns(CLOCK_MONOTONIC);
  const std::uint64_t r1 = read_ns(CLOCK_REALTIME);
  const std::uint64_t r = r0 + (r1 - r0) / 2;
  return static_cast<std::int64_t>(m) - static_cast<std::int64_t>(r);
}

int ClockNanosleepSleeper::sleep_until_ns(std::uint64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1000000000u);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1000000000u);
  for (;;) {
    const int e = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (e == 0) return 0;
    if (e != EINTR) return e;  // clock_nanosleep returns the error; errno is not set
  }
}

}  // namespace rths::hal
