#pragma once
// Fixed-point Q-format scalar for the controller firmware (Cortex-M4 class: 32-bit, no FPU, no
// __int128). Header-only; no heap, no exceptions, no RTTI; depends on <compare>, <cstdint>,
// <limits> and <type_traits> only. The Eigen integration is in q_format_eigen.hpp so that this
// header stays free of Eigen.
//
//   Q<Storage, FracBits>   Storage: std::int32_t or std::int64_t; 0 < FracBits < bits - 1, so
//                          that 1.0 is representable.
//   value = raw / 2^FracBits, raw in [Storage min, Storage max].
//
//   Q15_16 = Q<int32_t, 16>  range [-32768, 32768 - 2^-16],      resolution 2^-16 = 1.5e-5
//   Q31_32 = Q<int64_t, 32>  range [-2^31, 2^31 - 2^-32] (+-2.1e9), resolution 2^-32 = 2.3e-10
//                            (the one the controller uses for physical quantities)
//
// Semantics (every operation, every operand; there is no undefined behaviour, ever):
//   - Results outside [min(), max()] saturate to the nearer bound. In particular -min() == max()
//     and abs(min()) == max().
//   - Rounding is to nearest, ties away from zero: conversion from double/float, *, / and sqrt.
//     + and - are exact unless they saturate. Results smaller than half an LSB become 0 (that is
//     rounding, not saturation, and is not flagged).
//   - Conversion from NaN gives 0; +-inf and finite out-of-range values saturate.
//   - x / 0 saturates toward the sign of x (max() for x > 0, min() for x < 0); 0 / 0 gives 0.
//   - sqrt of a negative value gives 0.
//
// Reporting without exceptions or global state: every operation has a constexpr "checked" core,
// Q::checked_add(a, b), checked_sub, checked_neg, checked_abs, checked_mul, checked_div,
// checked_sqrt, checked_from_double, checked_from_float, checked_from_int, returning
//   Checked<Q>{value, saturated, invalid}
//     saturated: the exact result was outside [min(), max()] and value was clamped (includes
//                x / 0 with x != 0 and conversion of +-inf);
//     invalid:   the operation has no meaningful result (conversion of NaN, any division by
//                zero including 0 / 0, sqrt of a negative value).
// The operators and constructors call these cores and discard the flags. The controller's
// NaN/overflow monitor uses the checked forms, typically through a Status accumulator it owns
// (sticky flags, no globals):
//     rths::fixed::Status st;
//     const Q31_32 f = st.take(Q31_32::checked_mul(k, x));
//     const Q31_32 u = st.take(Q31_32::checked_add(f, d));
//     if (!st.ok()) { ...trip... }
//
// Cost notes for the 32-bit target (no FPU, no __int128): Q15_16 * is one 32x32->64 multiply;
// Q15_16 / is one 64-bit division (__aeabi_uldivmod on ARM). Q31_32 * is four 32x32->64 partial
// products plus 128-bit add and shift in uint64 pairs; Q31_32 / is a bit-serial 128/64 division
// (64 shift-and-subtract steps, no library call); sqrt is a digit-by-digit integer square root
// (no division). + - and comparisons are a few instructions. double/float conversions go through
// the soft-float library and are meant for configuration and logging, not for the control loop.

#include <compare>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace rths::fixed {

// Result of a checked operation; see the header comment for the meaning of the flags.
template <typename T>
struct Checked {
  T value;
  bool saturated;
  bool invalid;

  constexpr bool ok() const noexcept { return !saturated && !invalid; }
};

// Sticky accumulator of the flags of checked operations. Owned by whoever monitors (e.g. the
// controller's overflow/NaN monitor for one control step); not shared, so no synchronisation.
struct Status {
  bool saturated = false;
  bool invalid = false;

  // Records the flags of c and returns its value.
  template <typename T>
  constexpr T take(const Checked<T>& c) noexcept {
    saturated = saturated || c.saturated;
    invalid = invalid || c.invalid;
    return c.value;
  }
  constexpr bool ok() const noexcept { return !saturated && !invalid; }
  constexpr void clear() noexcept {
    saturated = false;
    invalid = false;
  }
};

namespace detail {

// Unsigned 128-bit integer from two uint64 halves, for targets without __int128. Only the
// operations the Q arithmetic needs. The defaulted <=> compares hi first, then lo: numeric order.
struct U128 {
  std::uint64_t hi;
  std::uint64_t lo;

  friend constexpr bool operator==(const U128&, const U128&) = default;
  friend constexpr auto operator<=>(const U128&, const U128&) = default;

  friend constexpr U128 operator+(U128 a, U128 b) noexcept {
    const std::uint64_t sum_lo = a.lo + b.lo;
    const std::uint64_t carry = sum_lo < a.lo ? 1u : 0u;
    return {a.hi + b.hi + carry, sum_lo};
  }
  friend constexpr U128 operator-(U128 a, U128 b) noexcept {
    const std::uint64_t borrow = a.lo < b.lo ? 1u : 0u;
    return {a.hi - b.hi - borrow, a.lo - b.lo};
  }
  // 0 <= s < 128.
  friend constexpr U128 operator>>(U128 a, int s) noexcept {
    if (s == 0) return a;
    if (s >= 64) return {0, a.hi >> (s - 64)};
    return {a.hi >> s, (a.lo >> s) | (a.hi << (64 - s))};
  }
  // 0 <= s < 128.
  friend constexpr U128 operator<<(U128 a, int s) noexcept {
    if (s == 0) return a;
    if (s >= 64) return {a.lo << (s - 64), 0};
    return {(a.hi << s) | (a.lo >> (64 - s)), a.lo << s};
  }
};

// Exact 64x64 -> 128 unsigned product from four 32x32 -> 64 partial products (uint64 only, so it
// is portable to 32-bit targets, where each partial product is one UMULL).
constexpr U128 mul_u64(std::uint64_t a, std::uint64_t b) noexcept {
  constexpr std::uint64_t kMask32 = 0xffffffffu;
  const std::uint64_t a_lo = a & kMask32;
  const std::uint64_t a_hi = a >> 32;
  const std::uint64_t b_lo = b & kMask32;
  const std::uint64_t b_hi = b >> 32;
  const std::uint64_t p00 = a_lo * b_lo;
  const std::uint64_t p01 = a_lo * b_hi;
  const std::uint64_t p10 = a_hi * b_lo;
  const std::uint64_t p11 = a_hi * b_hi;
  // Sum of the bits 32..63 contributions; at most 3 * (2^32 - 1), no overflow.
  const std::uint64_t mid = (p00 >> 32) + (p01 & kMask32) + (p10 & kMask32);
  return {p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32), (mid << 32) | (p00 & kMask32)};
}

// Exact 64x64 -> 128 signed product, returned as the two's-complement bit pattern. Derived from
// the unsigned product of the bit patterns: subtract b * 2^64 if a < 0 and a * 2^64 if b < 0.
constexpr U128 mul_i64(std::int64_t a, std::int64_t b) noexcept {
  const std::uint64_t ua = static_cast<std::uint64_t>(a);
  const std::uint64_t ub = static_cast<std::uint64_t>(b);
  U128 p = mul_u64(ua, ub);
  if (a < 0) p.hi -= ub;
  if (b < 0) p.hi -= ua;
  return p;
}

struct DivMod64 {
  std::uint64_t quotient;
  std::uint64_t remainder;
};

// Unsigned 128 / 64 division by shift and subtract (64 steps, uint64 only).
// Preconditions: d != 0 and n.hi < d (so the quotient fits in 64 bits).
constexpr DivMod64 div_u128_u64(U128 n, std::uint64_t d) noexcept {
  std::uint64_t rem = n.hi;
  std::uint64_t q = 0;
  for (int i = 63; i >= 0; --i) {
    const bool top = (rem >> 63) != 0;  // the shifted remainder would be >= 2^64 > d
    rem = (rem << 1) | ((n.lo >> i) & 1u);
    q <<= 1;
    if (top || rem >= d) {
      rem -= d;  // modulo 2^64 this is exact: the true difference is < d
      q |= 1u;
    }
  }
  return {q, rem};
}

template <typename UInt>
struct SqrtRem {
  UInt root;
  UInt remainder;  // n - root^2
};

template <typename UInt>
constexpr UInt one_shl(int s) noexcept {
  if constexpr (std::is_same_v<UInt, U128>) {
    return U128{0, 1} << s;
  } else {
    return UInt{1} << s;
  }
}

// Digit-by-digit integer square root: root = floor(sqrt(n)). UInt: std::uint64_t or U128.
template <typename UInt>
constexpr SqrtRem<UInt> isqrt(UInt n) noexcept {
  constexpr int kBits = std::is_same_v<UInt, U128> ? 128 : 64;
  UInt x = n;
  UInt c{};
  UInt d = one_shl<UInt>(kBits - 2);  // highest power of four representable
  while (d > x) d = d >> 2;
  while (d != UInt{}) {
    if (x >= c + d) {
      x = x - (c + d);
      c = (c >> 1) + d;
    } else {
      c = c >> 1;
    }
    d = d >> 2;
  }
  return {c, x};
}

// |x| as the unsigned type of the same width; exact also for the most negative value.
template <typename S>
constexpr std::make_unsigned_t<S> magnitude(S x) noexcept {
  using U = std::make_unsigned_t<S>;
  return x < 0 ? static_cast<U>(U{0} - static_cast<U>(x)) : static_cast<U>(x);
}

}  // namespace detail

template <typename Storage, int FracBits>
class Q {
  static_assert(std::is_same_v<Storage, std::int32_t> || std::is_same_v<Storage, std::int64_t>,
                "Q storage must be std::int32_t or std::int64_t");
  static constexpr int kStorageBits = std::numeric_limits<Storage>::digits + 1;
  static_assert(FracBits > 0 && FracBits < kStorageBits - 1,
                "Q needs 0 < FracBits < storage bits - 1 (1.0 must be representable)");

  using U = std::make_unsigned_t<Storage>;
  static constexpr Storage kMaxRaw = std::numeric_limits<Storage>::max();
  static constexpr Storage kMinRaw = std::numeric_limits<Storage>::min();
  static constexpr U kMaxMag = static_cast<U>(kMaxRaw);         // 2^(bits-1) - 1
  static constexpr U kMinMag = static_cast<U>(kMaxMag + 1u);    // 2^(bits-1) = |min|
  static constexpr double kScale = static_cast<double>(std::int64_t{1} << FracBits);
  static constexpr double kInvScale = 1.0 / kScale;            // exact: a power of two
  static constexpr float kInvScaleF = 1.0f / static_cast<float>(std::int64_t{1} << FracBits);

 public:
  using storage_type = Storage;
  using Checked = rths::fixed::Checked<Q>;
  static constexpr int kFracBits = FracBits;
  static constexpr int kTotalBits = kStorageBits;
  static constexpr int kIntBits = kStorageBits - 1 - FracBits;  // integer bits, sign excluded

  // Uninitialised, like a built-in arithmetic type (Q{} is zero). Trivial, so Eigen may skip it.
  Q() noexcept = default;

  // Conversions. All explicit; all saturate; see checked_from_* for the flags.
  explicit constexpr Q(double v) noexcept : raw_(checked_from_double(v).value.raw_) {}
  explicit constexpr Q(float v) noexcept : raw_(checked_from_float(v).value.raw_) {}
  template <typename I>
    requires(std::is_integral_v<I> && !std::is_same_v<I, bool>)
  explicit constexpr Q(I v) noexcept : raw_(checked_from_int(v).value.raw_) {}

  static constexpr Q from_raw(Storage raw) noexcept {
    Q q;
    q.raw_ = raw;
    return q;
  }
  constexpr Storage raw() const noexcept { return raw_; }

  // Correctly rounded (to nearest even) conversions; double is exact for Q15_16 and for Q31_32
  // values with at most 53 significant bits.
  constexpr double to_double() const noexcept { return static_cast<double>(raw_) * kInvScale; }
  constexpr float to_float() const noexcept { return static_cast<float>(raw_) * kInvScaleF; }
  explicit constexpr operator double() const noexcept { return to_double(); }
  explicit constexpr operator float() const noexcept { return to_float(); }

  // Limits. min() is the most negative value (as std::numeric_limits<int>::min()).
  static constexpr Q max() noexcept { return from_raw(kMaxRaw); }
  static constexpr Q min() noexcept { return from_raw(kMinRaw); }
  static constexpr Q lowest() noexcept { return from_raw(kMinRaw); }
  static constexpr Q epsilon() noexcept { return from_raw(1); }  // 1 LSB = 2^-FracBits
  static constexpr Q zero() noexcept { return from_raw(0); }
  static constexpr Q one() noexcept { return from_raw(static_cast<Storage>(Storage{1} << FracBits)); }

  // ---- checked cores --------------------------------------------------------------------------

  static constexpr Checked checked_from_double(double v) noexcept {
    if (v != v) return {zero(), false, true};  // NaN
    const double scaled = v * kScale;          // exact (a power of two) unless it overflows to inf
    // Saturate when round-half-away(scaled) is out of range. For 64-bit storage the thresholds
    // 2^63 - 0.5 and -2^63 - 0.5 are not doubles; the nearest doubles are 2^63 and -2^63 - 2048,
    // so the tests below are exact there.
    if constexpr (kStorageBits == 32) {
      if (scaled >= 2147483647.5) return {max(), true, false};
      if (scaled <= -2147483648.5) return {min(), true, false};
    } else {
      if (scaled >= 9223372036854775808.0) return {max(), true, false};
      if (scaled < -9223372036854775808.0) return {min(), true, false};
    }
    std::int64_t t = static_cast<std::int64_t>(scaled);  // truncation; in range by the tests above
    const double frac = scaled - static_cast<double>(t);  // exact
    if (frac >= 0.5) ++t;
    if (frac <= -0.5) --t;
    return {from_raw(static_cast<Storage>(t)), false, false};
  }

  static constexpr Checked checked_from_float(float v) noexcept {
    return checked_from_double(static_cast<double>(v));  // float -> double is exact
  }

  template <typename I>
    requires(std::is_integral_v<I> && !std::is_same_v<I, bool>)
  static constexpr Checked checked_from_int(I v) noexcept {
    constexpr Storage kMaxInt = kMaxRaw >> FracBits;  // floor(max())
    constexpr Storage kMinInt = kMinRaw >> FracBits;  // min() exactly (arithmetic shift)
    if constexpr (std::is_signed_v<I>) {
      const std::int64_t w = v;
      if (w > kMaxInt) return {max(), true, false};
      if (w < kMinInt) return {min(), true, false};
      return {from_raw(static_cast<Storage>(w * (std::int64_t{1} << FracBits))), false, false};
    } else {
      const std::uint64_t w = v;
      if (w > static_cast<std::uint64_t>(kMaxInt)) return {max(), true, false};
      return {from_raw(static_cast<Storage>(w << FracBits)), false, false};
    }
  }

  static constexpr Checked checked_add(Q a, Q b) noexcept {
    const Storage r = static_cast<Storage>(static_cast<U>(static_cast<U>(a.raw_) + static_cast<U>(b.raw_)));
    // Overflow iff both operands have the same sign and the wrapped sum has the other one.
    if ((a.raw_ < 0) == (b.raw_ < 0) && (r < 0) != (a.raw_ < 0)) return saturate(a.raw_ < 0);
    return {from_raw(r), false, false};
  }

  static constexpr Checked checked_sub(Q a, Q b) noexcept {
    const Storage r = static_cast<Storage>(static_cast<U>(static_cast<U>(a.raw_) - static_cast<U>(b.raw_)));
    // Overflow iff the operands have different signs and the wrapped difference has b's sign.
    if ((a.raw_ < 0) != (b.raw_ < 0) && (r < 0) != (a.raw_ < 0)) return saturate(a.raw_ < 0);
    return {from_raw(r), false, false};
  }

  static constexpr Checked checked_neg(Q a) noexcept {
    if (a.raw_ == kMinRaw) return {max(), true, false};
    return {from_raw(static_cast<Storage>(-a.raw_)), false, false};
  }

  static constexpr Checked checked_abs(Q a) noexcept {
    return a.raw_ < 0 ? checked_neg(a) : Checked{a, false, false};
  }

  static constexpr Checked checked_mul(Q a, Q b) noexcept {
    const bool negative = (a.raw_ < 0) != (b.raw_ < 0);
    if constexpr (kStorageBits == 32) {
      // |a * b| <= 2^62: exact in 64 bits; adding the half LSB cannot overflow either.
      const std::uint64_t p = static_cast<std::uint64_t>(detail::magnitude(a.raw_)) * detail::magnitude(b.raw_);
      return from_magnitude((p + (std::uint64_t{1} << (FracBits - 1))) >> FracBits, negative);
    } else {
      // |a * b| <= 2^126: exact in 128 bits; adding the half LSB cannot overflow either.
      detail::U128 p = detail::mul_u64(detail::magnitude(a.raw_), detail::magnitude(b.raw_));
      p = (p + detail::U128{0, std::uint64_t{1} << (FracBits - 1)}) >> FracBits;
      if (p.hi != 0) return saturate(negative);
      return from_magnitude(p.lo, negative);
    }
  }

  static constexpr Checked checked_div(Q a, Q b) noexcept {
    if (b.raw_ == 0) {
      if (a.raw_ == 0) return {zero(), false, true};
      return {a.raw_ > 0 ? max() : min(), true, true};
    }
    const bool negative = (a.raw_ < 0) != (b.raw_ < 0);
    const U d = detail::magnitude(b.raw_);
    if constexpr (kStorageBits == 32) {
      // |a| * 2^F <= 2^61: fits in 64 bits.
      const std::uint64_t n = static_cast<std::uint64_t>(detail::magnitude(a.raw_)) << FracBits;
      std::uint64_t q = n / d;
      const std::uint64_t r = n % d;
      if (r >= d - r) ++q;  // remainder >= d/2: round the magnitude up (ties away from zero)
      return from_magnitude(q, negative);
    } else {
      const detail::U128 n = detail::U128{0, detail::magnitude(a.raw_)} << FracBits;
      if (n.hi >= d) return saturate(negative);  // quotient >= 2^64
      const detail::DivMod64 qr = detail::div_u128_u64(n, d);
      std::uint64_t q = qr.quotient;
      if (qr.remainder >= d - qr.remainder) {
        if (q == std::numeric_limits<std::uint64_t>::max()) return saturate(negative);
        ++q;
      }
      return from_magnitude(q, negative);
    }
  }

  // sqrt(a) rounded to nearest; never saturates (sqrt(max()) < max() for FracBits < bits - 1).
  static constexpr Checked checked_sqrt(Q a) noexcept {
    if (a.raw_ < 0) return {zero(), false, true};
    // raw result = sqrt(raw * 2^F). Round: root + 1 when n - root^2 > root (no ties: n integer).
    if constexpr (kStorageBits == 32) {
      const std::uint64_t n = static_cast<std::uint64_t>(a.raw_) << FracBits;  // <= 2^61
      const detail::SqrtRem<std::uint64_t> s = detail::isqrt(n);
      const std::uint64_t root = s.remainder > s.root ? s.root + 1 : s.root;
      return {from_raw(static_cast<Storage>(root)), false, false};
    } else {
      const detail::U128 n = detail::U128{0, static_cast<std::uint64_t>(a.raw_)} << FracBits;
      const detail::SqrtRem<detail::U128> s = detail::isqrt(n);
      const std::uint64_t root = s.remainder > s.root ? s.root.lo + 1 : s.root.lo;
      return {from_raw(static_cast<Storage>(root)), false, false};
    }
  }

  // ---- operators (saturating; flags discarded) ------------------------------------------------

  friend constexpr Q operator+(Q a) noexcept { return a; }
  friend constexpr Q operator-(Q a) noexcept { return checked_neg(a).value; }
  friend constexpr Q operator+(Q a, Q b) noexcept { return checked_add(a, b).value; }
  friend constexpr Q operator-(Q a, Q b) noexcept { return checked_sub(a, b).value; }
  friend constexpr Q operator*(Q a, Q b) noexcept { return checked_mul(a, b).value; }
  friend constexpr Q operator/(Q a, Q b) noexcept { return checked_div(a, b).value; }

  constexpr Q& operator+=(Q b) noexcept { return *this = *this + b; }
  constexpr Q& operator-=(Q b) noexcept { return *this = *this - b; }
  constexpr Q& operator*=(Q b) noexcept { return *this = *this * b; }
  constexpr Q& operator/=(Q b) noexcept { return *this = *this / b; }

  friend constexpr bool operator==(const Q&, const Q&) = default;
  friend constexpr std::strong_ordering operator<=>(const Q&, const Q&) = default;

 private:
  static constexpr Checked saturate(bool negative) noexcept {
    return {negative ? min() : max(), true, false};
  }

  // Value with magnitude m (already rounded) and the given sign, saturated.
  static constexpr Checked from_magnitude(std::uint64_t m, bool negative) noexcept {
    if (m > (negative ? kMinMag : kMaxMag)) return saturate(negative);
    const U um = static_cast<U>(m);
    return {from_raw(static_cast<Storage>(negative ? static_cast<U>(U{0} - um) : um)), false, false};
  }

  Storage raw_;
};

// Saturating |a| (abs(min()) == max()) and rounded square root (0 for negative a). Found by ADL,
// so `using std::abs; abs(x)` works for Q as for double.
template <typename S, int F>
constexpr Q<S, F> abs(Q<S, F> a) noexcept {
  return Q<S, F>::checked_abs(a).value;
}
template <typename S, int F>
constexpr Q<S, F> sqrt(Q<S, F> a) noexcept {
  return Q<S, F>::checked_sqrt(a).value;
}

using Q15_16 = Q<std::int32_t, 16>;
using Q31_32 = Q<std::int64_t, 32>;

}  // namespace rths::fixed
