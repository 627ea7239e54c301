#pragma once
// A bounded, lock-free, single-producer / single-consumer FIFO over caller-provided storage.
//
// One thread may call try_push() (the producer), one other thread try_pop() (the consumer); both
// are wait-free, O(1), never allocate and never block. The capacity is fixed at construction (any
// size >= 1); the storage (an array of `capacity` T) is the caller's, so the queue lives without a
// heap on a microcontroller (StaticSpscQueue) or in memory allocated once at open() on Linux.
//
// Indices are free-running 64-bit counters (never wrap in practice); head is written only by the
// consumer, tail only by the producer, each on its own cache line. The release store of tail after
// writing a slot and the acquire load of tail before reading it order the slot's contents between
// the two threads (and the same for head in the other direction), so T needs no atomics of its own.
// T must be trivially copyable in spirit (it is copied by assignment).

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace rths::hal {

template <typename T>
class SpscQueue {
 public:
  // Precondition: storage points to `capacity` >= 1 elements that outlive the queue.
  SpscQueue(T* storage, std::size_t capacity) : slots_(storage), capacity_(capacity) {}
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  // Producer only. False (and nothing changes) when the queue is full.
  bool try_push(const T& value) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - cached_head_ >= capacity_) {
      cached_head_ = head_.load(std::memory_order_acquire);
      if (tail - cached_head_ >= capacity_) return false;
    }
    slots_[static_cast<std::size_t>(tail % capacity_)] = value;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer only. False when the queue is empty.
  bool try_pop(T& out) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == cached_tail_) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head == cached_tail_) return false;
    }
    out = slots_[static_cast<std::size_t>(head % capacity_)];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Either thread; a snapshot that may be stale by the time it is used.
  std::size_t size() const {
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    return static_cast<std::size_t>(tail - head);
  }
  bool empty() const { return size() == 0; }
  std::size_t capacity() const { return capacity_; }

 private:
  static constexpr std::size_t kLine = 64;
  T* const slots_;
  const std::size_t capacity_;
  alignas(kLine) std::atomic<std::uint64_t> head_{0};  // next slot to read (consumer writes)
  std::uint64_t cached_tail_ = 0;                       // consumer's copy of tail_
  alignas(kLine) std::atomic<std::uint64_t> tail_{0};  // next slot to write (producer writes)
  std::uint64_t cached_head_ = 0;                       // producer's copy of head_
};

namespace detail {
// Base-from-member: the array is constructed before the SpscQueue base that points into it.
template <typename T, std::size_t N>
struct SpscStorage {
  std::array<T, N> storage_{};
};
}  // namespace detail

// The same queue with its storage inside: no heap at all. Size: N * sizeof(T) plus two cache lines.
template <typename T, std::size_t N>
class StaticSpscQueue : private detail::SpscStorage<T, N>, public SpscQueue<T> {
  static_assert(N >= 1, "capacity must be at least 1");

 public:
  StaticSpscQueue() : detail::SpscStorage<T, N>(), SpscQueue<T>(this->storage_.data(), N) {}
};

}  // namespace rths::hal
