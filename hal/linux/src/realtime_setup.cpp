#include "rths/hal/linux/realtime_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace rths::hal {

namespace {
void append(std::array<char, 512>& buf, const char* text) {
  std::size_t n = std::strlen(buf.data());
  if (n > 0 && n + 2 < buf.size()) {
    buf[n++] = ';';
    buf[n++] = ' ';
    buf[n] = '\0';
  }
  std::snprintf(buf.data() + n, buf.size() - n, "%s", text);
}
}  // namespace

RealtimeReport RealtimeSetup::apply(const RealtimeRequest& request) {
  RealtimeReport r;
  r.fifo_requested = request.fifo;
  r.lock_requested = request.lock_memory;
  int policy = 0;
  sched_param prev{};
  if (pthread_getschedparam(pthread_self(), &policy, &prev) == 0) {
    r.previous_policy = policy;
    r.previous_priority = prev.sched_priority;
  }
  char text[256];
  if (request.fifo) {
    const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
    if (request.priority < lo || request.priority > hi) {
      r.fifo_errno = EINVAL;
      std::snprintf(text, sizeof text, "SCHED_FIFO priority %d is outside %d..%d: not applied, normal scheduling",
                    request.priority, lo, hi);
      append(r.warning, text);
    } else {
      sched_param p{};
      p.sched_priority = request.priority;
      const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
      if (e == 0) {
        r.fifo_applied = true;
        r.priority = request.priority;
      } else {
        r.fifo_errno = e;
        std::snprintf(text, sizeof text,
                      "SCHED_FIFO priority %d not permitted (%s): run as root, grant CAP_SYS_NICE or raise "
                      "rtprio in /etc/security/limits.conf; running with normal scheduling, timing is best effort",
                      request.priority, std::strerror(e));
        append(r.warning, text);
      }
    }
  }
  // A step that returned rc: applied, or its errno kept and the warning "WHAT failed (reason): HOW".
  const auto step = [&](int rc, bool& applied, int& err, const char* what, const char* how) {
    if (rc == 0) {
      applied = true;
      return;
    }
    err = errno;
    std::snprintf(text, sizeof text, "%s failed (%s): %s", what, std::strerror(err), how);
    append(r.warning, text);
  };
  // Before mlockall: the mappings it locks and populates are then made of small pages.
  if (request.disable_huge_pages) {
    r.huge_pages_requested_off = true;
    step(prctl(PR_SET_THP_DISABLE, 1, 0, 0, 0), r.huge_pages_disabled, r.thp_errno, "prctl(PR_SET_THP_DISABLE)",
         "khugepaged may stall the loop while it collapses pages (set /sys/kernel/mm/transparent_hugepage/enabled to "
         "madvise or never)");
  }
  if (request.lock_memory)
    step(mlockall(MCL_CURRENT | MCL_FUTURE), r.memory_locked, r.mlock_errno, "mlockall(MCL_CURRENT|MCL_FUTURE)",
         "grant CAP_IPC_LOCK or raise memlock (ulimit -l, /etc/security/limits.conf); pages may be faulted in during the test");
  return r;
}

void RealtimeSetup::revert(const RealtimeReport& report) {
  if (report.fifo_applied) {
    sched_param p{};
    p.sched_priority = report.previous_priority;
    pthread_setschedparam(pthread_self(), report.previous_policy, &p);
  }
  if (report.memory_locked) munlockall();
  if (report.huge_pages_disabled) prctl(PR_SET_THP_DISABLE, 0, 0, 0, 0);
}

}  // namespace rths::hal
