#pragma once
// Ground excitation on the controller, in two forms (no heap, no exceptions, no RTTI):
//
//   GroundMotionBuffer<Capacity>    the whole record preloaded before the test (ARMED), read by
//                                   time with linear interpolation: at(t).
//   StreamedGroundMotion<Capacity>  a ring buffer the host keeps filled ahead of the controller,
//                                   which takes one sample per tick: push() / pop(). For records
//                                   longer than the memory, or already resampled to the tick.
//
// Samples are ground accelerations in m/s^2 (what Controller's ground_accel_mps2 takes).
// Storage is inside the object: sizeof is about 8 * Capacity bytes, so a large buffer belongs in
// static storage, not on a task's stack (a 31 s record at 2048 Hz is 512 KiB; the El Centro
// record at its own 0.02 s step is 1560 samples, 12.2 KiB).

#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace rths::control {

template <int Capacity>
class GroundMotionBuffer {
  static_assert(Capacity >= 1, "a ground-motion buffer needs room for at least one sample");

 public:
  // Copies count samples taken at t = i * dt_s, i = 0 .. count-1. Returns false, and changes
  // nothing, when count < 0 or count > Capacity, samples is null with count > 0, dt_s is not
  // finite and > 0, or a sample is not finite. count = 0 loads an empty record (at() is 0).
  // Cost: O(count), two passes (check, then copy) and one division. Not for the tick: call it
  // before the test starts; it must not run concurrently with at().
  bool load(const double* samples, int count, double dt_s) {
    if (count < 0 || count > Capacity) return false;
    if (count > 0 && samples == nullptr) return false;
    if (!std::isfinite(dt_s) || !(dt_s > 0.0)) return false;
    for (int i = 0; i < count; ++i)
      if (!std::isfinite(samples[i])) return false;
    for (int i = 0; i < count; ++i) buf_[static_cast<std::size_t>(i)] = samples[i];
    size_ = count;
    dt_ = dt_s;
    inv_dt_ = 1.0 / dt_s;
    duration_ = count > 1 ? static_cast<double>(count - 1) * dt_s : 0.0;
    return true;
  }

  // Forgets the record (at() is then 0 everywhere). O(1).
  void clear() { size_ = 0, dt_ = 0.0, inv_dt_ = 0.0, duration_ = 0.0; }

  // The record at time t_s (s from the start of the record), linearly interpolated between
  // samples; 0 before t = 0, after the last sample, for a NaN time and when nothing is loaded
  // (the ground is at rest outside the record). At t = 0 and at duration_s() it is the sample.
  // Cost: O(1), one multiply, one float-to-int conversion and one multiply-add (software floating
  // point on an FPU-less core), no loops, no branches that depend on the record length.
  double at(double t_s) const {
    if (size_ == 0 || !(t_s >= 0.0)) return 0.0;  // also NaN
    if (t_s > duration_) return 0.0;
    if (size_ == 1) return buf_[0];  // duration_ is 0, so t_s == 0
    const double x = t_s * inv_dt_;
    const int k = static_cast<int>(x);  // x <= size_ - 1 (+ rounding), so no overflow
    if (k >= size_ - 1) return buf_[static_cast<std::size_t>(size_ - 1)];
    const double f = x - static_cast<double>(k);
    const double a0 = buf_[static_cast<std::size_t>(k)];
    return a0 + (buf_[static_cast<std::size_t>(k + 1)] - a0) * f;
  }

  // Time of the last sample, (size - 1) * dt; 0 with fewer than 2 samples.
  double duration_s() const { return duration_; }
  int size() const { return size_; }
  double dt_s() const { return dt_; }  // 0 when nothing is loaded
  static constexpr int capacity() { return Capacity; }
  // Precondition: 0 <= i < size().
  double sample(int i) const { return buf_[static_cast<std::size_t>(i)]; }

 private:
  std::array<double, static_cast<std::size_t>(Capacity)> buf_{};
  int size_ = 0;
  double dt_ = 0.0;
  double inv_dt_ = 0.0;
  double duration_ = 0.0;
};

// Single-producer / single-consumer ring of ground-acceleration samples, one per controller
// tick, pushed by the host link ahead of time and popped by the control loop. push() and pop()
// may run in different contexts (e.g. a CAN receive interrupt and the control task): the indices
// are lock-free atomics with acquire/release ordering, so a popped sample is always the one
// pushed. At most one context may push and at most one may pop at a time.
// Costs: push(), pop(), size() are O(1), wait-free, a few loads and stores; no floating point.
// Counters saturate at UINT32_MAX instead of wrapping.
template <int Capacity>
class StreamedGroundMotion {
  static_assert(Capacity >= 1, "a streamed ground motion needs room for at least one sample");
  static_assert(Capacity < (1 << 30), "capacity too large for int indices");
  static_assert(std::atomic<int>::is_always_lock_free, "needs lock-free int atomics (Cortex-M3 and up)");
  static constexpr int kSlots = Capacity + 1;  // one slot stays free to tell full from empty

 public:
  // Producer side. Appends a sample; returns false and counts an overflow when Capacity samples
  // are already waiting (the sample is dropped: the stream then skips it, so the host must keep
  // no more than Capacity samples ahead). Non-finite samples are passed through unchanged; the
  // controller trips on them (TripReason::not_finite) rather than the stream shifting in time.
  bool push(double sample) {
    const int head = head_.load(std::memory_order_relaxed);
    const int next = head + 1 == kSlots ? 0 : head + 1;
    if (next == tail_.load(std::memory_order_acquire)) {
      bump(overflows_);
      return false;
    }
    buf_[static_cast<std::size_t>(head)] = sample;
    head_.store(next, std::memory_order_release);
    return true;
  }

  // Consumer side, once per tick. Takes the oldest sample into out; returns false, leaves out
  // unchanged and counts an underrun when none is waiting (the host fell behind: the caller
  // decides, e.g. hold 0 and trip on repeated underruns).
  bool pop(double& out) {
    const int tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) {
      bump(underruns_);
      return false;
    }
    out = buf_[static_cast<std::size_t>(tail)];
    tail_.store(tail + 1 == kSlots ? 0 : tail + 1, std::memory_order_release);
    return true;
  }

  // Samples waiting. Exact when called from a quiescent context; from the producer it is an
  // upper bound, from the consumer a lower bound, while the other side runs.
  int size() const {
    const int n = head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
    return n < 0 ? n + kSlots : n;
  }
  bool empty() const { return size() == 0; }
  bool full() const { return size() == Capacity; }
  static constexpr int capacity() { return Capacity; }

  std::uint32_t overflows() const { return overflows_.load(std::memory_order_relaxed); }  // failed push() calls
  std::uint32_t underruns() const { return underruns_.load(std::memory_order_relaxed); }  // failed pop() calls

  // Empties the ring and zeroes both counters. Precondition: neither side is running. O(1).
  void clear() {
    head_.store(0, std::memory_order_relaxed);
    tail_.store(0, std::memory_order_relaxed);
    overflows_.store(0, std::memory_order_relaxed);
    underruns_.store(0, std::memory_order_relaxed);
  }

 private:
  // Only one context writes each counter (overflows: producer, underruns: consumer).
  static void bump(std::atomic<std::uint32_t>& counter) {
    const std::uint32_t v = counter.load(std::memory_order_relaxed);
    if (v != UINT32_MAX) counter.store(v + 1, std::memory_order_relaxed);
  }

  std::array<double, static_cast<std::size_t>(kSlots)> buf_{};
  std::atomic<int> head_{0};  // next slot to write; written by the producer only
  std::atomic<int> tail_{0};  // next slot to read; written by the consumer only
  std::atomic<std::uint32_t> overflows_{0};
  std::atomic<std::uint32_t> underruns_{0};
};

}  // namespace rths::control
