#pragma once
// Where a running controller's ground acceleration comes from, one sample per tick.
//
//   GroundSource              the interface ControllerNode::tick() takes.
//   PreloadedGround<Cap>      reads a GroundMotionBuffer (the whole record loaded while ARMED) at
//                             the run time; the record has ended once the run time reaches its last
//                             sample (the node then calls Controller::finish()).
//   StreamedGround<Cap>       takes the next sample of a StreamedGroundMotion ring that the host link
//                             keeps filled ahead (on Linux a reader thread of rths-controller). An
//                             empty ring is an underrun: the last sample is held and reported as not
//                             fresh, and the controller trips (ground_motion_underrun) after
//                             ControllerConfig::ground_underrun_ticks of them in a row. The record
//                             has ended once the producer called close() and the ring is empty.
//
// No heap, no exceptions; virtual calls only (no RTTI needed). Sources are not copyable: each is
// bound to one buffer for the whole test.

#include <atomic>

#include "rths/control/ground_motion_buffer.hpp"

namespace rths::control {

struct GroundSample {
  double accel_mps2 = 0.0;
  bool fresh = true;  // false: the stream had no sample for this tick (an underrun); accel is held
};

class GroundSource {
 public:
  GroundSource() = default;
  GroundSource(const GroundSource&) = delete;
  GroundSource& operator=(const GroundSource&) = delete;
  virtual ~GroundSource() = default;

  // True when the record has no sample for run time t_s (s since start()): the run is complete.
  virtual bool ended(double run_time_s) const = 0;
  // The sample for the tick at run time t_s. Called once per RUNNING tick, in tick order.
  virtual GroundSample next(double run_time_s) = 0;
};

// Ground acceleration given by the caller for every tick (tests, host code that computes it).
class CallerGround final : public GroundSource {
 public:
  void set(double accel_mps2) { accel_ = accel_mps2; }
  bool ended(double) const override { return false; }
  GroundSample next(double) override { return GroundSample{accel_, true}; }

 private:
  double accel_ = 0.0;
};

template <int Capacity>
class PreloadedGround final : public GroundSource {
 public:
  // Precondition: `record` outlives this and is not reloaded while RUNNING.
  explicit PreloadedGround(const GroundMotionBuffer<Capacity>& record) : record_(record) {}
  // The run ends at the record's last sample (a tolerance of 1 ns absorbs tick-time rounding).
  bool ended(double run_time_s) const override { return run_time_s >= record_.duration_s() - 1e-9; }
  GroundSample next(double run_time_s) override { return GroundSample{record_.at(run_time_s), true}; }

 private:
  const GroundMotionBuffer<Capacity>& record_;
};

template <int Capacity>
class StreamedGround final : public GroundSource {
 public:
  // Precondition: `ring` outlives this; one producer pushes (and finally calls close()).
  explicit StreamedGround(StreamedGroundMotion<Capacity>& ring) : ring_(ring) {}

  // Producer side: no more samples will come. The run ends when the ring has been drained.
  void close() { closed_.store(true, std::memory_order_release); }
  // Consumer side, before a new run (precondition: the producer is not running).
  void reopen() {
    closed_.store(false, std::memory_order_relaxed);
    held_ = 0.0;
  }

  bool ended(double) const override { return closed_.load(std::memory_order_acquire) && ring_.empty(); }
  GroundSample next(double) override {
    double a = held_;
    if (!ring_.pop(a)) return GroundSample{held_, false};
    held_ = a;
    return GroundSample{a, true};
  }

 private:
  StreamedGroundMotion<Capacity>& ring_;
  std::atomic<bool> closed_{false};
  double held_ = 0.0;
};

}  // namespace rths::control
