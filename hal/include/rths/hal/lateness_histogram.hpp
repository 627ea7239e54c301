#pragma once
// A fixed-size histogram of non-negative durations in nanoseconds (wake-up lateness of a periodic
// tick), with count, exact maximum and quantiles to a bounded relative error.
//
// Buckets are log-linear (the HdrHistogram layout): values below 2^kSubBits ns each have their own
// bucket; above that, every power-of-two range [2^e, 2^(e+1)) is split into 2^(kSubBits-1) equal
// buckets, so a bucket is never wider than 1/2^(kSubBits-1) = 1/32 of its lower bound (3.1 %).
// Values of 2^kMaxExponent ns (~18 minutes) and more land in the last bucket.
// quantile() returns the upper bound of the bucket holding the requested rank, capped at the exact
// maximum: an upper bound on the true quantile, never an underestimate.
//
// No heap, no exceptions; not thread-safe (one writer, read it from the same thread or after).
// Size: kBucketCount * 4 bytes plus 24 (about 4.5 KiB).

#include <array>
#include <cstddef>
#include <cstdint>

namespace rths::hal {

class LatenessHistogram {
 public:
  static constexpr int kSubBits = 6;          // 64 exact buckets, then 32 per octave
  static constexpr int kMaxExponent = 40;     // 2^40 ns ~ 1100 s: the last bucket is open-ended
  static constexpr std::size_t kSubCount = std::size_t{1} << kSubBits;
  static constexpr std::size_t kHalfSub = kSubCount / 2;
  static constexpr std::size_t kBucketCount = kSubCount + static_cast<std::size_t>(kMaxExponent - kSubBits) * kHalfSub;

  // Bucket of a value. O(1).
  static constexpr std::size_t bucket_of(std::uint64_t v) {
    if (v < kSubCount) return static_cast<std::size_t>(v);
    const int e = 63 - __builtin_clzll(v);  // v >= 64, so e >= kSubBits
    if (e >= kMaxExponent) return kBucketCount - 1;
    const int shift = e - (kSubBits - 1);   // keeps the top kSubBits bits: kHalfSub..kSubCount-1
    const std::size_t sub = static_cast<std::size_t>(v >> shift) - kHalfSub;
    return kSubCount + static_cast<std::size_t>(e - kSubBits) * kHalfSub + sub;
  }
  // Smallest and largest value that fall into bucket b (the last bucket has no upper bound).
  static constexpr std::uint64_t bucket_lower(std::size_t b) {
    if (b < kSubCount) return b;
    const std::size_t k = b - kSubCount;
    const int e = kSubBits + static_cast<int>(k / kHalfSub);
    const int shift = e - (kSubBits - 1);
    return static_cast<std::uint64_t>(kHalfSub + k % kHalfSub) << shift;
  }
  static constexpr std::uint64_t bucket_upper(std::size_t b) {
    if (b + 1 >= kBucketCount) return UINT64_MAX;
    return bucket_lower(b + 1) - 1;
  }

  void record(std::uint64_t value_ns) {
    ++buckets_[bucket_of(value_ns)];
    ++count_;
    if (value_ns > max_) max_ = value_ns;
    sum_ += value_ns;
  }
  void reset() { *this = LatenessHistogram{}; }

  std::uint64_t count() const { return count_; }
  std::uint64_t max() const { return max_; }
  // Mean [ns]; 0 when empty.
  std::uint64_t mean() const { return count_ == 0 ? 0 : sum_ / count_; }

  // Upper bound of the q-quantile, q in [0, 1]: the smallest bucket upper bound at or below which
  // at least ceil(q * count) values lie, capped at max(). 0 when empty. Cost: O(kBucketCount).
  std::uint64_t quantile(double q) const {
    if (count_ == 0) return 0;
    if (q < 0.0) q = 0.0;
    if (q > 1.0) q = 1.0;
    std::uint64_t rank = static_cast<std::uint64_t>(q * static_cast<double>(count_));
    if (static_cast<double>(rank) < q * static_cast<double>(count_)) ++rank;  // ceil
    if (rank == 0) rank = 1;
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < kBucketCount; ++b) {
      seen += buckets_[b];
      if (seen >= rank) {
        const std::uint64_t upper = bucket_upper(b);
        return upper < max_ ? upper : max_;
      }
    }
    return max_;
  }

 private:
  std::array<std::uint32_t, kBucketCount> buckets_{};
  std::uint64_t count_ = 0;
  std::uint64_t max_ = 0;
  std::uint64_t sum_ = 0;
};

}  // namespace rths::hal
