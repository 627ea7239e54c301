#pragma once
// Fixed-capacity history of a per-tick signal: push the newest sample each tick, read samples by
// age (0 = newest) or between samples by linear interpolation. O(1) per operation, no heap.

#include <array>
#include <cmath>

namespace rths::control {

template <typename T, int Capacity>
class History {
  static_assert(Capacity >= 2, "a history needs at least two samples");

 public:
  void clear() { size_ = 0, head_ = 0; }
  void push(const T& value) {
    head_ = (head_ + 1) % Capacity;
    buf_[static_cast<std::size_t>(head_)] = value;
    if (size_ < Capacity) ++size_;
  }
  int size() const { return size_; }
  static constexpr int capacity() { return Capacity; }

  // Precondition: 0 <= age < size().
  const T& at(int age) const { return buf_[static_cast<std::size_t>((head_ - age + Capacity) % Capacity)]; }

  // Value `age` samples ago, fractional ages linearly interpolated; ages past the oldest sample
  // return the oldest (the signal was constant before recording began). Precondition: size() > 0.
  template <typename Real>
  T interpolate(Real age) const {
    if (!(age > Real(0))) return at(0);
    const Real max_age = Real(size_ - 1);
    if (!(age < max_age)) return at(size_ - 1);
    const int k = static_cast<int>(age);
    const Real f = age - Real(k);
    return at(k) + (at(k + 1) - at(k)) * f;
  }

 private:
  std::array<T, Capacity> buf_{};
  int head_ = 0;
  int size_ = 0;
};

}  // namespace rths::control
