// HAL time (hal/include/rths/hal/clock.hpp, periodic_tick.hpp, lateness_histogram.hpp; hal/linux
// LinuxMonotonicClock, AbsoluteTimeTick, RealtimeSetup): the tick's lateness, overrun and
// missed-period bookkeeping and its p50 / p99 / max, computed from scripted wake-up times (no
// assertion depends on how fast this machine is); the histogram's error bound; the Linux clock
// and tick behaving structurally; RealtimeSetup's report agreeing with what the kernel says.
#include <pthread.h>
#include <sys/prctl.h>
#include <sched.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "rths/hal/lateness_histogram.hpp"
#include "rths/hal/linux/absolute_time_tick.hpp"
#include "rths/hal/linux/linux_monotonic_clock.hpp"
#include "rths/hal/linux/realtime_setup.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::hal;

namespace {

constexpr std::uint64_t kMs = 1000000;
constexpr std::uint64_t kUs = 1000;
constexpr std::uint64_t kStart = 5000 * kMs;

struct FakeClock : Clock {
  std::uint64_t now = 0;
  std::uint64_t now_ns() const override { return now; }
};

// Wakes each sleep `lateness[k]` after its deadline (the k-th sleep), or exactly on it when the
// script has run out; or fails with `error`.
struct ScriptedSleeper : DeadlineSleeper {
  explicit ScriptedSleeper(FakeClock& c) : clock(c) {}
  FakeClock& clock;
  std::vector<std::uint64_t> lateness;
  std::vector<std::uint64_t> deadlines;
  int error = 0;
  int sleep_until_ns(std::uint64_t deadline_ns) override {
    const std::size_t k = deadlines.size();
    deadlines.push_back(deadline_ns);
    if (error != 0) return error;
    clock.now = deadline_ns + (k < lateness.size() ? lateness[k] : 0);
    return 0;
  }
};

}  // namespace

TEST_GROUP(HalTime){};

TEST(HalTime, TickSleepsToTheAbsoluteGridAndReportsLateness) {
  FakeClock clock;
  clock.now = kStart - 3 * kMs;
  ScriptedSleeper sleeper(clock);
  sleeper.lateness = {10 * kUs, 20 * kUs, 5 * kUs, 0, 999 * kUs};
  AbsoluteTimeTick tick(kMs, clock, sleeper);
  tick.start(kStart);
  for (std::uint64_t k = 0; k < 5; ++k) {
    TickInfo info;
    CHECK_TRUE(tick.wait_next(info) == TickStatus::ok);
    CHECK_EQUAL(k, info.index);
    CHECK_EQUAL(kStart + k * kMs, info.deadline_ns);  // start + k * period: no drift from late wake-ups
    CHECK_EQUAL(sleeper.lateness[k], info.lateness_ns);
    CHECK_EQUAL(info.deadline_ns + info.lateness_ns, info.wake_ns);
    CHECK_EQUAL(0u, info.missed_periods);
  }
  CHECK_EQUAL(5u, sleeper.deadlines.size());
  const TickStatistics s = tick.statistics();
  CHECK_EQUAL(5u, s.ticks);
  CHECK_EQUAL(0u, s.overruns);
  CHECK_EQUAL(0u, s.missed_periods);
  CHECK_EQUAL(999 * kUs, s.max_lateness_ns);
  CHECK_EQUAL(kStart + 5 * kMs, tick.next_deadline_ns());
  CHECK_EQUAL(kMs, tick.period_ns());
}

TEST(HalTime, StatisticsFromInjectedWakeTimes) {
  FakeClock clock;
  ScriptedSleeper sleeper(clock);
  // 1000 ticks: 980 at 10 us, 15 at 100 us, 5 at 500 us, interleaved.
  for (int i = 0; i < 1000; ++i) {
    const int r = (i * 7919) % 1000;  // a permutation of 0..999
    sleeper.lateness.push_back(r < 980 ? 10 * kUs : r < 995 ? 100 * kUs : 500 * kUs);
  }
  AbsoluteTimeTick tick(kMs, clock, sleeper);
  tick.start(kStart);
  TickInfo info;
  sleeper.deadlines.reserve(1000);  // the script's own bookkeeping must not count
  rths::test::start_counting_allocations();
  for (int i = 0; i < 1000; ++i) tick.wait_next(info);
  const std::size_t allocations = rths::test::stop_counting_allocations();
  CHECK_EQUAL(0u, allocations);

  const TickStatistics s = tick.statistics();
  CHECK_EQUAL(1000u, s.ticks);
  CHECK_EQUAL(0u, s.overruns);
  CHECK_EQUAL(0u, s.missed_periods);
  CHECK_EQUAL(500 * kUs, s.max_lateness_ns);  // exact
  CHECK_EQUAL((980 * 10 + 15 * 100 + 5 * 500) * kUs / 1000, s.mean_lateness_ns);
  // p50: rank 500 is a 10 us value; p99: rank 990 is one of the 100 us values. Reported as the
  // upper bound of their bucket, which is within 1/32 above the value.
  using H = LatenessHistogram;
  CHECK_EQUAL(H::bucket_upper(H::bucket_of(10 * kUs)), s.p50_lateness_ns);
  CHECK_EQUAL(H::bucket_upper(H::bucket_of(100 * kUs)), s.p99_lateness_ns);
  CHECK_TRUE(s.p50_lateness_ns >= 10 * kUs && s.p50_lateness_ns <= 10 * kUs + 10 * kUs / 32);
  CHECK_TRUE(s.p99_lateness_ns >= 100 * kUs && s.p99_lateness_ns <= 100 * kUs + 100 * kUs / 32);
  CHECK_EQUAL(1000u, tick.histogram().count());
  CHECK_EQUAL(500 * kUs, tick.histogram().quantile(1.0));
}

TEST(HalTime, LateWakeUpSkipsWholePeriodsAndStaysOnTheGrid) {
  FakeClock clock;
  ScriptedSleeper sleeper(clock);
  sleeper.lateness = {2 * kMs + 500 * kUs, 0, 3 * kMs};  // 2.5 periods late, on time, exactly 3 late
  AbsoluteTimeTick tick(kMs, clock, sleeper);
  tick.start(kStart);
  TickInfo info;
  CHECK_TRUE(tick.wait_next(info) == TickStatus::missed);
  CHECK_EQUAL(0u, info.index);
  CHECK_EQUAL(2u, info.missed_periods);  // deadlines 1 and 2 are never served
  CHECK_EQUAL(2 * kMs + 500 * kUs, info.lateness_ns);
  CHECK_TRUE(tick.wait_next(info) == TickStatus::ok);
  CHECK_EQUAL(3u, info.index);
  CHECK_EQUAL(kStart + 3 * kMs, info.deadline_ns);
  CHECK_TRUE(tick.wait_next(info) == TickStatus::missed);
  CHECK_EQUAL(4u, info.index);
  CHECK_EQUAL(3u, info.missed_periods);  // waking exactly on deadline 7 skips 5, 6, 7
  CHECK_TRUE(tick.wait_next(info) == TickStatus::ok);
  CHECK_EQUAL(8u, info.index);
  const TickStatistics s = tick.statistics();
  CHECK_EQUAL(4u, s.ticks);
  CHECK_EQUAL(5u, s.missed_periods);
  CHECK_EQUAL(2u, s.late_ticks);
  CHECK_EQUAL(0u, s.overruns);
  CHECK_EQUAL(3 * kMs, s.max_lateness_ns);
}

TEST(HalTime, WorkPastTheDeadlineIsAnOverrunWithoutSleeping) {
  FakeClock clock;
  ScriptedSleeper sleeper(clock);
  AbsoluteTimeTick tick(kMs, clock, sleeper);
  tick.start(kStart);
  TickInfo info;
  CHECK_TRUE(tick.wait_next(info) == TickStatus::ok);  // deadline 0, on time
  clock.now = kStart + kMs + 300 * kUs;                 // the work of period 0 ran 300 us into period 1
  CHECK_TRUE(tick.wait_next(info) == TickStatus::overrun);
  CHECK_EQUAL(1u, sleeper.deadlines.size());  // no sleep
  CHECK_EQUAL(1u, info.index);
  CHECK_EQUAL(300 * kUs, info.lateness_ns);
  CHECK_EQUAL(0u, info.missed_periods);
  clock.now = kStart + 3 * kMs + 200 * kUs;  // 1.2 periods past deadline 2: deadline 3 is lost too
  CHECK_TRUE(tick.wait_next(info) == TickStatus::missed);
  CHECK_EQUAL(2u, info.index);
  CHECK_EQUAL(1u, info.missed_periods);
  CHECK_TRUE(tick.wait_next(info) == TickStatus::ok);
  CHECK_EQUAL(4u, info.index);
  const TickStatistics s = tick.statistics();
  CHECK_EQUAL(2u, s.overruns);
  CHECK_EQUAL(1u, s.missed_periods);
  CHECK_EQUAL(1u, s.late_ticks);
  CHECK_EQUAL(4u, s.ticks);
}

TEST(HalTime, SleepFailureIsReported) {
  FakeClock clock;
  ScriptedSleeper sleeper(clock);
  sleeper.error = EINVAL;
  AbsoluteTimeTick tick(kMs, clock, sleeper);
  tick.start(kStart);
  TickInfo info;
  CHECK_TRUE(tick.wait_next(info) == TickStatus::error);
  CHECK_EQUAL(EINVAL, tick.last_sleep_error());
  CHECK_EQUAL(1u, tick.statistics().sleep_errors);
  STRCMP_EQUAL("sleep error", to_string(info.status));
}

TEST(HalTime, HistogramBucketsBoundTheRelativeError) {
  using H = LatenessHistogram;
  std::vector<std::uint64_t> values = {0, 1, 63, 64, 65, 127, 128, 1000, 4095, 4096, 10000, 123456789, 1ull << 39};
  for (std::uint64_t v = 1; v < (1ull << 39); v = v * 3 + 1) values.push_back(v);
  for (std::uint64_t v : values) {
    const std::size_t b = H::bucket_of(v);
    CHECK_TRUE(b < H::kBucketCount);
    CHECK_TRUE(H::bucket_lower(b) <= v && v <= H::bucket_upper(b));
    const std::uint64_t width = H::bucket_upper(b) - H::bucket_lower(b) + 1;
    CHECK_TRUE(width == 1 || width <= H::bucket_lower(b) / 32);
  }
  for (std::size_t b = 0; b + 1 < H::kBucketCount; ++b) CHECK_EQUAL(H::bucket_upper(b) + 1, H::bucket_lower(b + 1));
  CHECK_EQUAL(H::kBucketCount - 1, H::bucket_of(UINT64_MAX));

  H h;
  CHECK_EQUAL(0u, h.quantile(0.5));
  CHECK_EQUAL(0u, h.max());
  h.record(7);
  h.record(3);
  CHECK_EQUAL(3u, h.quantile(0.5));  // exact below 64 ns
  CHECK_EQUAL(7u, h.quantile(0.99));
  CHECK_EQUAL(7u, h.max());
  CHECK_EQUAL(5u, h.mean());
}

TEST(HalTime, LinuxClockAndTickBehave) {
  const LinuxMonotonicClock clock;
  std::uint64_t last = clock.now_ns();
  bool monotonic = true;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t t = clock.now_ns();
    monotonic = monotonic && t >= last;
    last = t;
  }
  CHECK_TRUE(monotonic);
  CHECK_TRUE(LinuxMonotonicClock::realtime_ns() > 1577836800ull * 1000000000ull);  // after 2020
  const std::int64_t offset = LinuxMonotonicClock::monotonic_minus_realtime_ns();
  const std::int64_t direct =
      static_cast<std::int64_t>(clock.now_ns()) - static_cast<std::int64_t>(LinuxMonotonicClock::realtime_ns());
  CHECK_TRUE(offset - direct < 1000000000 && direct - offset < 1000000000);

  // The real tick: structure only (how late a wake-up is depends on the machine).
  AbsoluteTimeTick tick(200 * kUs);
  tick.start();
  const std::uint64_t start = tick.next_deadline_ns();
  TickInfo info;
  std::uint64_t served = 0;
  for (int i = 0; i < 5; ++i) {
    const TickStatus s = tick.wait_next(info);
    CHECK_TRUE(s != TickStatus::error);
    CHECK_EQUAL(start + info.index * 200 * kUs, info.deadline_ns);
    CHECK_TRUE(info.wake_ns >= info.deadline_ns);  // an absolute sleep never returns early
    CHECK_EQUAL(info.wake_ns - info.deadline_ns, info.lateness_ns);
    CHECK_EQUAL(info.lateness_ns / (200 * kUs), info.missed_periods);
    CHECK_TRUE(info.index >= served);
    served = info.index + 1 + info.missed_periods;
  }
  CHECK_EQUAL(5u, tick.statistics().ticks);
}

TEST(HalTime, RealtimeSetupReportsWhatItDid) {
  int policy_before = 0;
  sched_param before{};
  CHECK_EQUAL(0, pthread_getschedparam(pthread_self(), &policy_before, &before));

  RealtimeRequest request;
  request.priority = 1;  // the lowest real-time priority: harmless on a shared machine, reverted below
  const RealtimeReport r = RealtimeSetup::apply(request);
  int policy = 0;
  sched_param now{};
  CHECK_EQUAL(0, pthread_getschedparam(pthread_self(), &policy, &now));
  const std::string warning = r.warning.data();
  CHECK_TRUE(r.fifo_requested);
  CHECK_TRUE(r.lock_requested);
  CHECK_EQUAL(policy_before, r.previous_policy);
  if (r.fifo_applied) {
    CHECK_EQUAL(SCHED_FIFO, policy);
    CHECK_EQUAL(1, now.sched_priority);
    CHECK_EQUAL(1, r.priority);
    CHECK_EQUAL(0, r.fifo_errno);
    CHECK_TRUE(warning.find("SCHED_FIFO") == std::string::npos);
  } else {
    CHECK_EQUAL(policy_before, policy);
    CHECK_TRUE(r.fifo_errno != 0);
    STRCMP_CONTAINS("SCHED_FIFO priority 1 not permitted", warning.c_str());
    STRCMP_CONTAINS(std::strerror(r.fifo_errno), warning.c_str());
  }
  if (r.memory_locked) {
    CHECK_EQUAL(0, r.mlock_errno);
    CHECK_TRUE(warning.find("mlockall") == std::string::npos);
  } else {
    CHECK_TRUE(r.mlock_errno != 0);
    STRCMP_CONTAINS("mlockall", warning.c_str());
  }
  CHECK_TRUE(r.huge_pages_requested_off);
  if (r.huge_pages_disabled) {
    CHECK_EQUAL(1, prctl(PR_GET_THP_DISABLE, 0, 0, 0, 0));  // what the kernel says, not the report
    CHECK_TRUE(warning.find("THP") == std::string::npos);
  } else {
    CHECK_TRUE(r.thp_errno != 0);
    STRCMP_CONTAINS("PR_SET_THP_DISABLE", warning.c_str());
  }
  CHECK_EQUAL(warning.empty(), r.all_applied());
  RealtimeSetup::revert(r);
  CHECK_EQUAL(0, pthread_getschedparam(pthread_self(), &policy, &now));
  CHECK_EQUAL(policy_before, policy);
  CHECK_EQUAL(before.sched_priority, now.sched_priority);
  if (r.huge_pages_disabled) CHECK_EQUAL(0, prctl(PR_GET_THP_DISABLE, 0, 0, 0, 0));

  RealtimeRequest bad;
  bad.priority = 1000;
  bad.lock_memory = false;
  bad.disable_huge_pages = false;
  const RealtimeReport rb = RealtimeSetup::apply(bad);
  CHECK_FALSE(rb.fifo_applied);
  CHECK_EQUAL(EINVAL, rb.fifo_errno);
  STRCMP_CONTAINS("outside", rb.warning.data());
  CHECK_FALSE(rb.all_applied());

  RealtimeRequest none;
  none.fifo = false;
  none.lock_memory = false;
  none.disable_huge_pages = false;
  const RealtimeReport rn = RealtimeSetup::apply(none);
  CHECK_TRUE(rn.all_applied());
  STRCMP_EQUAL("", rn.warning.data());
}
