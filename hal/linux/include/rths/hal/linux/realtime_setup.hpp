#pragma once
// Real-time setup of a control process on Linux, attempted and reported, never assumed:
//   - SCHED_FIFO at a chosen priority for the calling thread (pthread_setschedparam): needs root,
//     CAP_SYS_NICE, or an RLIMIT_RTPRIO of at least that priority (limits.conf "rtprio");
//   - mlockall(MCL_CURRENT | MCL_FUTURE), so no page of the process is ever swapped out or faulted
//     in lazily during the test: needs CAP_IPC_LOCK or a large enough RLIMIT_MEMLOCK;
//   - no transparent huge pages for the process (prctl PR_SET_THP_DISABLE, no privilege needed).
//     Where THP is "always" (Debian's default), khugepaged collapses the small pages of the locked
//     buffers into huge ones while the loop runs, copying 2 MiB with the process's page tables
//     held: the tick waits for it. Measured in the soak (docs/validation.md): 11 collapses during
//     a 600 s run gave 12 deadline misses of up to 3.1 ms; none with THP off.
// Each step that is not permitted is reported in `warning` (what failed, why, and how to allow it)
// and the process carries on without it: the caller decides whether best-effort timing is
// acceptable (a development machine) or not (a test on a rig).
//
// Threads created after apply() inherit SCHED_FIFO; CandumpLogWriter's thread puts itself back to
// SCHED_OTHER. Costs a few system calls; call it once at start-up, before the loop. No heap.

#include <array>
#include <cstddef>

namespace rths::hal {

struct RealtimeRequest {
  bool fifo = true;
  int priority = 80;  // 1..99 (sched_get_priority_min/max(SCHED_FIFO))
  bool lock_memory = true;
  bool disable_huge_pages = true;
};

struct RealtimeReport {
  bool fifo_requested = false;
  bool fifo_applied = false;
  int priority = 0;       // the priority in effect after apply() (0 unless fifo_applied)
  int fifo_errno = 0;     // why SCHED_FIFO was not applied (EPERM: not permitted, EINVAL: bad priority)
  bool lock_requested = false;
  bool memory_locked = false;
  int mlock_errno = 0;    // why mlockall failed (EPERM / ENOMEM: not permitted or RLIMIT_MEMLOCK too small)
  bool huge_pages_requested_off = false;
  bool huge_pages_disabled = false;
  int thp_errno = 0;      // why PR_SET_THP_DISABLE failed (EINVAL: a kernel without transparent huge pages' prctl)
  int previous_policy = 0;    // to restore with RealtimeSetup::revert()
  int previous_priority = 0;
  std::array<char, 512> warning{};  // '\0'-terminated; empty when everything requested succeeded

  bool all_applied() const {
    return (!fifo_requested || fifo_applied) && (!lock_requested || memory_locked) &&
           (!huge_pages_requested_off || huge_pages_disabled);
  }
};

class RealtimeSetup {
 public:
  // Tries each requested step on the calling thread / process. Never fails as a call.
  static RealtimeReport apply(const RealtimeRequest& request);
  // Undoes what `report` says was applied: the previous policy and priority of the calling
  // thread, munlockall(), transparent huge pages allowed again. For tests and for a clean shutdown.
  static void revert(const RealtimeReport& report);
};

}  // namespace rths::hal
