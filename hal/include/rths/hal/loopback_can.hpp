#pragma once
// An in-process CAN bus between two endpoints, for unit tests: what one sends the other receives,
// through fixed-capacity queues (a full queue drops and counts, like a real receive buffer).
// Single-threaded; no heap. Endpoint::inject_fault lets a test corrupt or drop frames in flight.

#include <array>
#include <cstdint>

#include "rths/hal/can_port.hpp"

namespace rths::hal {

template <int Capacity>
class LoopbackCan {
 public:
  class Endpoint : public CanPort {
   public:
    CanStatus send(const CanFrame& frame) override {
      if (drop_next_ > 0) {
        --drop_next_;
        ++counters_.sent;  // it left this node; the bus lost it
        return CanStatus::ok;
      }
      CanFrame f = frame;
      if (flip_next_ > 0 && f.len > 0) {
        --flip_next_;
        f.data[static_cast<std::size_t>(f.len - 1)] ^= 0x01;  // one bit in the payload
      }
      if (!peer_->push(f, now_ns_)) return CanStatus::ok;  // sent; dropped at the receiver (counted there)
      ++counters_.sent;
      return CanStatus::ok;
    }
    CanStatus receive(ReceivedFrame& out) override {
      if (count_ == 0) {
        ++counters_.receive_would_block;
        return CanStatus::would_block;
      }
      out = queue_[static_cast<std::size_t>(head_)];
      head_ = (head_ + 1) % Capacity;
      --count_;
      ++counters_.received;
      return CanStatus::ok;
    }
    const CanCounters& counters() const override { return counters_; }

    // Test hooks: lose the next n frames this endpoint sends, or flip a bit in them.
    void drop_next(int n) { drop_next_ = n; }
    void corrupt_next(int n) { flip_next_ = n; }
    void set_time_ns(std::uint64_t t) { now_ns_ = t; }

   private:
    friend class LoopbackCan;
    bool push(const CanFrame& f, std::uint64_t t) {
      if (count_ == Capacity) {
        ++counters_.receive_dropped;
        return false;
      }
      queue_[static_cast<std::size_t>((head_ + count_) % Capacity)] = {f, t};
      ++count_;
      return true;
    }
    Endpoint* peer_ = nullptr;
    std::array<ReceivedFrame, Capacity> queue_{};
    int head_ = 0, count_ = 0;
    int drop_next_ = 0, flip_next_ = 0;
    std::uint64_t now_ns_ = 0;
    CanCounters counters_{};
  };

  LoopbackCan() {
    a_.peer_ = &b_;
    b_.peer_ = &a_;
  }
  Endpoint& controller_side() { return a_; }
  Endpoint& node_side() { return b_; }

 private:
  Endpoint a_, b_;
};

}  // namespace rths::hal
