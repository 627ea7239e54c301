// rths::fixed::Q (firmware/include/rths/fixed/q_format.hpp and q_format_eigen.hpp):
// conversions and their rounding, saturation of every operator at both ends for both storages,
// multiplication/division/sqrt against independent references (long double; exact __int128 where
// the host has it), the portable 128-bit helpers against __int128, constexpr evaluation, and
// fixed-size Eigen products against long double references.
//
// Error bounds checked (in LSB = 2^-FracBits):
//   conversion from double, *, /, sqrt: <= 0.5 LSB (exactly the round-half-away result)
//   Eigen product/dot of inner length n without saturation: <= n/2 LSB, and identical for
//   operator* and lazyProduct (each product is rounded once, sums are exact).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <type_traits>

#include "rths/fixed/q_format.hpp"
#include "rths/fixed/q_format_eigen.hpp"

#include <CppUTest/TestHarness.h>

using rths::fixed::Checked;
using rths::fixed::Q15_16;
using rths::fixed::Q31_32;
using rths::fixed::Status;

// Defined in firmware/src/q_format_check.cpp (part of rths_firmware).
namespace rths::fixed::detail {
std::int64_t instantiate_for_build_check(const std::int64_t* in, std::int64_t* out);
}  // namespace rths::fixed::detail

// CHECK_EQUAL support for Q values.
template <typename S, int F>
SimpleString StringFrom(const rths::fixed::Q<S, F>& q) {
  char text[96];
  std::snprintf(text, sizeof text, "Q(raw=%lld, %.17g)", static_cast<long long>(q.raw()), q.to_double());
  return SimpleString(text);
}

namespace {

// ---- helpers --------------------------------------------------------------------------------

// Deterministic on every standard library: raw mt19937 output only, no distributions.
class Rng {
 public:
  explicit Rng(std::uint32_t seed) : gen_(seed) {}

  std::uint32_t u32() { return static_cast<std::uint32_t>(gen_()); }
  std::uint64_t u64() {
    const std::uint64_t hi = u32();
    return (hi << 32) | u32();
  }
  // Raw value with a uniformly chosen bit length (0..digits) and a random sign, so that small,
  // medium and huge magnitudes are all well represented.
  template <typename S>
  S raw() {
    constexpr int kDigits = std::numeric_limits<S>::digits;
    const int len = static_cast<int>(u32() % (kDigits + 1));
    const std::uint64_t mag = len == 0 ? 0 : u64() >> (64 - len);
    const S v = static_cast<S>(mag);
    return (u32() & 1u) != 0 ? static_cast<S>(-v) : v;
  }
  // Uniform raw value of magnitude <= limit (limit < 2^62).
  std::int64_t raw_within(std::int64_t limit) {
    const std::uint64_t span = 2 * static_cast<std::uint64_t>(limit) + 1;
    return static_cast<std::int64_t>(u64() % span) - limit;
  }

 private:
  std::mt19937 gen_;
};

template <typename T>
using StorageOf = typename T::storage_type;

template <typename T>
long double lsb_scale() {
  return std::ldexp(1.0L, T::kFracBits);
}

template <typename T>
T q_raw(std::int64_t raw) {
  return T::from_raw(static_cast<StorageOf<T>>(raw));
}

// Interesting raw operands: the ends of the range, around zero, around +-1.0, a power of two in
// the middle.
template <typename T>
std::array<StorageOf<T>, 16> extreme_raws() {
  using S = StorageOf<T>;
  constexpr S kMax = std::numeric_limits<S>::max();
  constexpr S kMin = std::numeric_limits<S>::min();
  constexpr S kOne = S{1} << T::kFracBits;
  constexpr S kMid = S{1} << (T::kTotalBits / 2);
  return {kMin, static_cast<S>(kMin + 1), static_cast<S>(kMin / 2), static_cast<S>(-kOne), static_cast<S>(-kOne - 1),
          S{-1}, S{0}, S{1}, kOne, static_cast<S>(kOne + 1), static_cast<S>(kMax / 2), static_cast<S>(kMax - 1),
          kMax, kMid, static_cast<S>(-kMid), static_cast<S>(kMid - 1)};
}

#ifdef __SIZEOF_INT128__
__extension__ typedef __int128 I128;
__extension__ typedef unsigned __int128 U128n;
constexpr bool kHaveInt128 = true;
#else
constexpr bool kHaveInt128 = false;
#endif

// Wide signed integer in which the exact reference of a T operation can be computed.
#ifdef __SIZEOF_INT128__
template <typename T>
using Wide = std::conditional_t<std::is_same_v<StorageOf<T>, std::int32_t>, std::int64_t, I128>;
#else
template <typename T>
using Wide = std::int64_t;  // enough for Q15_16 only; Q31_32 exact checks are skipped
#endif

// n / d rounded to nearest, ties away from zero (d != 0). Independent of the implementation
// under test: native wide division.
template <typename W>
W div_round_away(W n, W d) {
  W q = n / d;
  const W r = n % d;
  const W ar = r < 0 ? -r : r;
  const W ad = d < 0 ? -d : d;
  if (2 * ar >= ad) q += ((n < 0) != (d < 0)) ? W{-1} : W{1};
  return q;
}

// Compares a checked result with the exact wide result `ref` (before clamping); true if equal.
template <typename T, typename W>
bool matches_exact(const Checked<T>& got, W ref) {
  using S = StorageOf<T>;
  const W hi = static_cast<W>(std::numeric_limits<S>::max());
  const W lo = static_cast<W>(std::numeric_limits<S>::min());
  const bool saturated = ref > hi || ref < lo;
  const W clamped = ref > hi ? hi : (ref < lo ? lo : ref);
  return static_cast<W>(got.value.raw()) == clamped && got.saturated == saturated && !got.invalid;
}

template <typename T>
Wide<T> exact_mul(T a, T b) {
  using W = Wide<T>;
  return div_round_away<W>(static_cast<W>(a.raw()) * static_cast<W>(b.raw()), W{1} << T::kFracBits);
}

template <typename T>
Wide<T> exact_div(T a, T b) {
  using W = Wide<T>;
  return div_round_away<W>(static_cast<W>(a.raw()) * (W{1} << T::kFracBits), static_cast<W>(b.raw()));
}

template <typename T>
constexpr bool exact_reference_available() {
  return std::is_same_v<StorageOf<T>, std::int32_t> || kHaveInt128;
}

void fail_with_operands(const char* what, long long a, long long b, long long got) {
  char text[200];
  std::snprintf(text, sizeof text, "%s: a=%lld b=%lld got raw %lld", what, a, b, got);
  FAIL(text);
}

// Largest |got - ref| in LSB over a loop, for the report.
struct ErrorStat {
  long double max_lsb = 0;
  long samples = 0;
  void add(long double err) {
    if (err > max_lsb) max_lsb = err;
    ++samples;
  }
};

void print_stat(const char* what, const ErrorStat& s) {
  char text[160];
  std::snprintf(text, sizeof text, "\n  %s: %ld samples, max |error| %.6Lf LSB", what, s.samples, s.max_lsb);
  UT_PRINT(text);
}

// Error in LSB of a raw result against a long double reference of the raw result, minus the
// reference's own rounding error bound (a few ulps of long double at |ref|).
long double lsb_error(long double got_raw, long double ref_raw) {
  const long double slack = std::fabs(ref_raw) * std::ldexp(1.0L, 2 - std::numeric_limits<long double>::digits);
  const long double err = std::fabs(got_raw - ref_raw) - slack;
  return err > 0 ? err : 0;
}

constexpr int kRandomOps = 200000;
constexpr std::uint32_t kSeed = 20240611u;

// ---- constexpr evaluation -------------------------------------------------------------------

static_assert(Q15_16(1.5).raw() == 98304);
static_assert(Q31_32(-0.25).raw() == -(std::int64_t{1} << 30));
static_assert(Q15_16(3).raw() == 3 << 16);
static_assert((Q31_32(1.5) * Q31_32(-2)).to_double() == -3.0);
static_assert((Q15_16(1.5) * Q15_16(2)).raw() == 3 << 16);
static_assert((Q31_32(1) / Q31_32(3)).raw() == 1431655765);  // 2^32 / 3 = 1431655765.33
static_assert((Q15_16(2) / Q15_16(3)).raw() == 43691);       // 2^17 / 3 = 43690.67
static_assert(sqrt(Q31_32(2)).raw() == 6074001000);          // sqrt(2) * 2^32 = 6074000999.95
static_assert(sqrt(Q15_16(2)).raw() == 92682);               // sqrt(2) * 2^16 = 92681.90
static_assert(Q31_32::max() + Q31_32::epsilon() == Q31_32::max());
static_assert(Q15_16::min() - Q15_16::epsilon() == Q15_16::min());
static_assert(-Q15_16::min() == Q15_16::max());
static_assert(abs(Q31_32::min()) == Q31_32::max());
static_assert(Q31_32::checked_mul(Q31_32::max(), Q31_32(2)).saturated);
static_assert(Q31_32::checked_from_double(std::numeric_limits<double>::quiet_NaN()).invalid);
static_assert(Q31_32::checked_div(Q31_32(1), Q31_32(0)).value == Q31_32::max());
static_assert(Q15_16(1) < Q15_16(1.0000153) && Q15_16(-1) <= Q15_16(-1));
static_assert(rths::fixed::detail::mul_u64(~std::uint64_t{0}, ~std::uint64_t{0}) ==
              rths::fixed::detail::U128{~std::uint64_t{0} - 1, 1});
static_assert(std::is_trivially_copyable_v<Q31_32> && std::is_trivial_v<Q15_16>);
static_assert(sizeof(Q15_16) == 4 && sizeof(Q31_32) == 8);
static_assert(!std::is_convertible_v<double, Q31_32> && !std::is_convertible_v<int, Q31_32> &&
              !std::is_convertible_v<Q31_32, double>);  // all conversions explicit

}  // namespace

// =============================================================================================
TEST_GROUP(QFormat){};

TEST(QFormat, RawAndConstants) {
  LONGS_EQUAL(1 << 16, Q15_16::one().raw());
  CHECK(Q31_32::one().raw() == std::int64_t{1} << 32);
  LONGS_EQUAL(1, Q31_32::epsilon().raw());
  DOUBLES_EQUAL(std::ldexp(1.0, -32), Q31_32::epsilon().to_double(), 0.0);
  DOUBLES_EQUAL(32768.0 - std::ldexp(1.0, -16), Q15_16::max().to_double(), 0.0);
  DOUBLES_EQUAL(-32768.0, Q15_16::min().to_double(), 0.0);
  DOUBLES_EQUAL(-2147483648.0, Q31_32::min().to_double(), 0.0);
  DOUBLES_EQUAL(2147483648.0, Q31_32::max().to_double(), 0.0);  // 2^31 - 2^-32 rounds to 2^31
  CHECK(Q31_32::lowest() == Q31_32::min());
  CHECK(Q31_32{}.raw() == 0 && Q31_32::zero().raw() == 0);
  LONGS_EQUAL(15, Q15_16::kIntBits);
  LONGS_EQUAL(31, Q31_32::kIntBits);
  CHECK_EQUAL(Q15_16::from_raw(-98304), Q15_16(-1.5));
  DOUBLES_EQUAL(-1.5, static_cast<double>(Q15_16::from_raw(-98304)), 0.0);
  CHECK(static_cast<float>(Q31_32(0.75)) == 0.75f);
}

TEST(QFormat, ConversionFromDoubleRoundsHalfAwayFromZero) {
  // Q15_16: LSB 2^-16.
  LONGS_EQUAL(1, Q15_16(std::ldexp(0.5, -16)).raw());
  LONGS_EQUAL(-1, Q15_16(std::ldexp(-0.5, -16)).raw());
  LONGS_EQUAL(2, Q15_16(std::ldexp(1.5, -16)).raw());
  LONGS_EQUAL(-2, Q15_16(std::ldexp(-1.5, -16)).raw());
  LONGS_EQUAL(3, Q15_16(std::ldexp(2.5, -16)).raw());   // away from zero, not to even
  LONGS_EQUAL(-3, Q15_16(std::ldexp(-2.5, -16)).raw());
  LONGS_EQUAL(0, Q15_16(std::nextafter(std::ldexp(0.5, -16), 0.0)).raw());
  LONGS_EQUAL(0, Q15_16(std::nextafter(std::ldexp(-0.5, -16), 0.0)).raw());
  LONGS_EQUAL(1, Q15_16(std::nextafter(std::ldexp(1.5, -16), 0.0)).raw());
  LONGS_EQUAL((1 << 16) + 1, Q15_16(1.0 + std::ldexp(0.5, -16)).raw());
  LONGS_EQUAL(-(1 << 16) - 1, Q15_16(-1.0 - std::ldexp(0.5, -16)).raw());
  LONGS_EQUAL(0, Q15_16(-0.0).raw());
  LONGS_EQUAL(0, Q15_16(std::numeric_limits<double>::denorm_min()).raw());
  // Q31_32: LSB 2^-32.
  CHECK(Q31_32(std::ldexp(0.5, -32)).raw() == 1);
  CHECK(Q31_32(std::ldexp(-0.5, -32)).raw() == -1);
  CHECK(Q31_32(std::ldexp(2.5, -32)).raw() == 3);
  CHECK(Q31_32(std::ldexp(-2.5, -32)).raw() == -3);
  CHECK(Q31_32(1.0 + std::ldexp(0.5, -32)).raw() == (std::int64_t{1} << 32) + 1);
  CHECK(Q31_32(-1.0 - std::ldexp(0.5, -32)).raw() == -(std::int64_t{1} << 32) - 1);
  CHECK(Q31_32(std::nextafter(std::ldexp(0.5, -32), 0.0)).raw() == 0);
  CHECK(Q31_32(3.141592653589793).raw() == 13493037705);  // pi * 2^32 = 13493037704.52
  CHECK(Q31_32(-3.141592653589793).raw() == -13493037705);
}

TEST(QFormat, ConversionFromFloat) {
  LONGS_EQUAL(1, Q15_16(std::ldexp(0.5f, -16)).raw());
  LONGS_EQUAL(-3, Q15_16(std::ldexp(-2.5f, -16)).raw());
  LONGS_EQUAL(98304, Q15_16(1.5f).raw());
  CHECK(Q31_32(-1.5f).raw() == -(std::int64_t{3} << 31));
  CHECK(Q15_16(1e30f) == Q15_16::max());
  CHECK(Q31_32(-1e30f) == Q31_32::min());
  CHECK(Q31_32(std::numeric_limits<float>::quiet_NaN()).raw() == 0);
  CHECK(Q31_32::checked_from_float(std::numeric_limits<float>::quiet_NaN()).invalid);
  CHECK(Q15_16::checked_from_float(std::numeric_limits<float>::infinity()).saturated);
  CHECK(Q15_16(0.1f).to_float() == Q15_16(static_cast<double>(0.1f)).to_float());
  CHECK(Q15_16(-1234.5f).to_float() == -1234.5f);
}

TEST(QFormat, ConversionRoundTrips) {
  Rng rng(kSeed);
  for (int i = 0; i < kRandomOps; ++i) {
    // Q15_16: every value is exact in double; values with <= 24 significant bits in float.
    const Q15_16 a = Q15_16::from_raw(rng.raw<std::int32_t>());
    if (Q15_16(a.to_double()) != a) fail_with_operands("Q15_16 double round trip", a.raw(), 0, 0);
    const Q15_16 f = Q15_16::from_raw(a.raw() / 256);
    if (Q15_16(f.to_float()) != f) fail_with_operands("Q15_16 float round trip", f.raw(), 0, 0);
    // Q31_32: values with <= 53 significant bits round-trip through double exactly.
    const Q31_32 b = Q31_32::from_raw(rng.raw<std::int64_t>() / 2048);
    if (Q31_32(b.to_double()) != b) fail_with_operands("Q31_32 double round trip", b.raw(), 0, 0);
    // Wider values: to_double is correctly rounded, so back conversion is within half a ulp.
    const Q31_32 c = Q31_32::from_raw(rng.raw<std::int64_t>());
    const long double back = static_cast<long double>(Q31_32(c.to_double()).raw());
    const double mag = std::fabs(static_cast<double>(c.raw()));
    const long double ulp = mag < 1.0 ? 0.0L : std::ldexp(1.0L, std::ilogb(mag) - 52);
    if (std::fabs(back - static_cast<long double>(c.raw())) > ulp / 2)
      fail_with_operands("Q31_32 wide round trip", c.raw(), 0, Q31_32(c.to_double()).raw());
  }
  // Doubles on the grid convert exactly, also the extremes.
  for (const std::int32_t r : extreme_raws<Q15_16>()) CHECK(Q15_16(Q15_16::from_raw(r).to_double()).raw() == r);
  CHECK(Q31_32(Q31_32::min().to_double()) == Q31_32::min());
}

TEST(QFormat, ConversionSaturatesAtBothEnds) {
  // Q15_16: max = 32768 - 2^-16; the tie 32768 - 2^-17 rounds up to 32768: out of range.
  const double lsb16 = std::ldexp(1.0, -16);
  CHECK(Q15_16::checked_from_double(32768.0 - lsb16).ok());
  CHECK(Q15_16(32768.0 - lsb16) == Q15_16::max());
  CHECK(Q15_16::checked_from_double(32768.0 - 0.75 * lsb16).ok());  // rounds to max
  Checked<Q15_16> c = Q15_16::checked_from_double(32768.0 - 0.5 * lsb16);
  CHECK(c.saturated && !c.invalid && c.value == Q15_16::max());
  c = Q15_16::checked_from_double(1e9);
  CHECK(c.saturated && c.value == Q15_16::max());
  CHECK(Q15_16::checked_from_double(-32768.0).ok());
  CHECK(Q15_16(-32768.0) == Q15_16::min());
  CHECK(Q15_16::checked_from_double(-32768.0 - 0.25 * lsb16).ok());  // rounds to min
  c = Q15_16::checked_from_double(-32768.0 - 0.5 * lsb16);
  CHECK(c.saturated && c.value == Q15_16::min());
  c = Q15_16::checked_from_double(-1e300);
  CHECK(c.saturated && c.value == Q15_16::min());
  // Q31_32: max = 2^31 - 2^-32 is not a double; the largest double below 2^31 is in range.
  const double below = std::nextafter(2147483648.0, 0.0);
  Checked<Q31_32> d = Q31_32::checked_from_double(below);
  CHECK(d.ok() && d.value.raw() == std::numeric_limits<std::int64_t>::max() - 1023);
  d = Q31_32::checked_from_double(2147483648.0);
  CHECK(d.saturated && d.value == Q31_32::max());
  d = Q31_32::checked_from_double(-2147483648.0);
  CHECK(d.ok() && d.value == Q31_32::min());
  d = Q31_32::checked_from_double(std::nextafter(-2147483648.0, -1e300));
  CHECK(d.saturated && d.value == Q31_32::min());
  d = Q31_32::checked_from_double(std::numeric_limits<double>::max());
  CHECK(d.saturated && d.value == Q31_32::max());
  d = Q31_32::checked_from_double(-std::numeric_limits<double>::max());
  CHECK(d.saturated && d.value == Q31_32::min());
}

TEST(QFormat, ConversionNaNAndInfinity) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Checked<Q31_32> c = Q31_32::checked_from_double(nan);
  CHECK(c.invalid && !c.saturated && c.value.raw() == 0);
  c = Q31_32::checked_from_double(-nan);
  CHECK(c.invalid && c.value.raw() == 0);
  CHECK(Q31_32(nan).raw() == 0);
  CHECK(Q15_16(nan).raw() == 0);
  CHECK(Q15_16::checked_from_double(std::numeric_limits<double>::signaling_NaN()).invalid);
  c = Q31_32::checked_from_double(inf);
  CHECK(c.saturated && !c.invalid && c.value == Q31_32::max());
  c = Q31_32::checked_from_double(-inf);
  CHECK(c.saturated && !c.invalid && c.value == Q31_32::min());
  CHECK(Q15_16(inf) == Q15_16::max());
  CHECK(Q15_16(-inf) == Q15_16::min());
}

TEST(QFormat, ConversionFromIntegers) {
  CHECK(Q15_16::checked_from_int(32767).ok());
  CHECK(Q15_16(32767).to_double() == 32767.0);
  Checked<Q15_16> c = Q15_16::checked_from_int(32768);
  CHECK(c.saturated && c.value == Q15_16::max());
  c = Q15_16::checked_from_int(-32768);
  CHECK(c.ok() && c.value == Q15_16::min());
  c = Q15_16::checked_from_int(-32769);
  CHECK(c.saturated && c.value == Q15_16::min());
  c = Q15_16::checked_from_int(std::numeric_limits<std::uint64_t>::max());
  CHECK(c.saturated && c.value == Q15_16::max());
  CHECK(Q15_16(static_cast<unsigned char>(200)).to_double() == 200.0);
  CHECK(Q15_16(static_cast<short>(-7)).to_double() == -7.0);
  CHECK(Q31_32(std::numeric_limits<std::int32_t>::max()).to_double() == 2147483647.0);
  CHECK(Q31_32(std::numeric_limits<std::int32_t>::min()) == Q31_32::min());
  Checked<Q31_32> d = Q31_32::checked_from_int(std::int64_t{1} << 31);
  CHECK(d.saturated && d.value == Q31_32::max());
  d = Q31_32::checked_from_int(std::numeric_limits<std::int64_t>::min());
  CHECK(d.saturated && d.value == Q31_32::min());
  d = Q31_32::checked_from_int(std::uint32_t{4000000000u});
  CHECK(d.saturated && d.value == Q31_32::max());
  CHECK(Q31_32(2147483647u).to_double() == 2147483647.0);
}

namespace {

template <typename T>
void check_add_sub_saturation() {
  const T eps = T::epsilon();
  Checked<T> c = T::checked_add(T::max(), eps);
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_add(T::max(), T::max());
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_add(T::min(), -eps);
  CHECK(c.saturated && c.value == T::min());
  c = T::checked_add(T::min(), T::min());
  CHECK(c.saturated && c.value == T::min());
  c = T::checked_add(T::max(), T::min());
  CHECK(c.ok() && c.value == -eps);
  c = T::checked_add(T::max() - eps, eps);
  CHECK(c.ok() && c.value == T::max());
  c = T::checked_sub(T::min(), eps);
  CHECK(c.saturated && c.value == T::min());
  c = T::checked_sub(T::min(), T::max());
  CHECK(c.saturated && c.value == T::min());
  c = T::checked_sub(T::max(), -eps);
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_sub(T::max(), T::min());
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_sub(T::zero(), T::min());  // -min
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_sub(-eps, T::min());       // -1 LSB - min = max exactly
  CHECK(c.ok() && c.value == T::max());
  c = T::checked_sub(T::min(), T::min());
  CHECK(c.ok() && c.value == T::zero());
  CHECK(T::max() + T::max() == T::max());
  CHECK(T::min() + T::min() == T::min());
  CHECK(T::min() - T::max() == T::min());
  CHECK(T::max() - T::min() == T::max());
}

template <typename T>
void check_add_sub_random() {
  using W = Wide<T>;
  Rng rng(kSeed + 1);
  for (int i = 0; i < kRandomOps; ++i) {
    const T a = T::from_raw(rng.raw<StorageOf<T>>());
    const T b = T::from_raw(rng.raw<StorageOf<T>>());
    if (!matches_exact(T::checked_add(a, b), static_cast<W>(a.raw()) + static_cast<W>(b.raw())))
      fail_with_operands("add", a.raw(), b.raw(), (a + b).raw());
    if (!matches_exact(T::checked_sub(a, b), static_cast<W>(a.raw()) - static_cast<W>(b.raw())))
      fail_with_operands("sub", a.raw(), b.raw(), (a - b).raw());
  }
  for (const auto ra : extreme_raws<T>()) {
    for (const auto rb : extreme_raws<T>()) {
      const T a = T::from_raw(ra);
      const T b = T::from_raw(rb);
      if (!matches_exact(T::checked_add(a, b), static_cast<W>(ra) + static_cast<W>(rb)))
        fail_with_operands("add extreme", ra, rb, (a + b).raw());
      if (!matches_exact(T::checked_sub(a, b), static_cast<W>(ra) - static_cast<W>(rb)))
        fail_with_operands("sub extreme", ra, rb, (a - b).raw());
    }
  }
}

template <typename T>
void check_neg_abs() {
  const T eps = T::epsilon();
  Checked<T> c = T::checked_neg(T::min());
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_abs(T::min());
  CHECK(c.saturated && c.value == T::max());
  CHECK(-T::min() == T::max());
  CHECK(abs(T::min()) == T::max());
  CHECK(-T::max() == T::min() + eps);
  CHECK(abs(T::min() + eps) == T::max());
  CHECK(T::checked_neg(T::max()).ok());
  CHECK(T::checked_abs(T::min() + eps).ok());
  CHECK(-T::zero() == T::zero());
  CHECK(abs(T(-2.5)) == T(2.5));
  CHECK(abs(T(2.5)) == T(2.5));
  CHECK(+T(-2.5) == T(-2.5));
  CHECK(-T(2.5) == T(-2.5));
}

template <typename T>
void check_mul_saturation() {
  const T eps = T::epsilon();
  Checked<T> c = T::checked_mul(T::max(), T::max());
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_mul(T::min(), T::min());
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_mul(T::min(), T::max());
  CHECK(c.saturated && c.value == T::min());
  c = T::checked_mul(T::max(), T::min());
  CHECK(c.saturated && c.value == T::min());
  c = T::checked_mul(T::min(), T(-1));
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_mul(T::max(), T(2));
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_mul(T::max(), T(-2));
  CHECK(c.saturated && c.value == T::min());
  c = T::checked_mul(T::min(), T(1));
  CHECK(c.ok() && c.value == T::min());
  c = T::checked_mul(T::max(), T(-1));
  CHECK(c.ok() && c.value == T::min() + eps);
  c = T::checked_mul(T::min(), T(0.5));
  CHECK(c.ok() && c.value.raw() == T::min().raw() / 2);
  // The half-range times 2 is exactly min (in range) but -min is not.
  c = T::checked_mul(T::from_raw(T::min().raw() / 2), T(2));
  CHECK(c.ok() && c.value == T::min());
  c = T::checked_mul(T::from_raw(T::min().raw() / 2), T(-2));
  CHECK(c.saturated && c.value == T::max());
  CHECK(T::max() * T::max() == T::max());
  CHECK(T::min() * T::max() == T::min());
}

template <typename T>
void check_mul_ties() {
  const T half(0.5);
  CHECK(T::from_raw(1) * half == T::from_raw(1));    // 0.5 LSB -> 1 LSB
  CHECK(T::from_raw(-1) * half == T::from_raw(-1));  // -0.5 LSB -> -1 LSB
  CHECK(T::from_raw(3) * half == T::from_raw(2));    // 1.5 LSB -> 2
  CHECK(T::from_raw(-3) * half == T::from_raw(-2));
  CHECK(T::from_raw(5) * -half == T::from_raw(-3));  // -2.5 LSB -> -3 (away, not to even)
  CHECK(T::from_raw(1) * T(0.25) == T::zero());      // 0.25 LSB -> 0, not flagged
  CHECK(T::checked_mul(T::from_raw(1), T::from_raw(1)).ok());
  CHECK(T::from_raw(1) * T::from_raw(1) == T::zero());
  CHECK(T(1.5) * T(-1.5) == T(-2.25));
  CHECK(T(-3) * T(-7) == T(21));
}

template <typename T>
void check_mul_against_reference(const char* name) {
  const long double scale = lsb_scale<T>();
  Rng rng(kSeed + 2);
  ErrorStat stat;
  long exact_checked = 0;
  long saturated = 0;
  for (int i = 0; i < kRandomOps; ++i) {
    const T a = T::from_raw(rng.raw<StorageOf<T>>());
    const T b = T::from_raw(rng.raw<StorageOf<T>>());
    const Checked<T> got = T::checked_mul(a, b);
    if constexpr (exact_reference_available<T>()) {
      if (!matches_exact(got, exact_mul(a, b))) fail_with_operands(name, a.raw(), b.raw(), got.value.raw());
      ++exact_checked;
    }
    const long double ref = static_cast<long double>(a.raw()) * static_cast<long double>(b.raw()) / scale;
    const bool out_of_range = ref > static_cast<long double>(T::max().raw()) + 0.5L ||
                              ref < static_cast<long double>(T::min().raw()) - 0.5L;
    if (out_of_range) {
      if (!got.saturated || got.value != (ref > 0 ? T::max() : T::min()))
        fail_with_operands(name, a.raw(), b.raw(), got.value.raw());
      ++saturated;
      continue;
    }
    if (got.saturated) continue;  // within 0.5 LSB of a bound: the exact check decides
    const long double err = lsb_error(static_cast<long double>(got.value.raw()), ref);
    if (err > 0.5L) fail_with_operands(name, a.raw(), b.raw(), got.value.raw());
    stat.add(err);
  }
  char text[160];
  std::snprintf(text, sizeof text, "%s * vs long double (%ld saturated, %ld exact vs wide int)", name, saturated,
                exact_checked);
  print_stat(text, stat);
  CHECK(stat.max_lsb <= 0.5L);
  CHECK(stat.samples > kRandomOps / 2);
}

template <typename T>
void check_mul_extremes_exact() {
  if constexpr (exact_reference_available<T>()) {
    for (const auto ra : extreme_raws<T>()) {
      for (const auto rb : extreme_raws<T>()) {
        const T a = T::from_raw(ra);
        const T b = T::from_raw(rb);
        if (!matches_exact(T::checked_mul(a, b), exact_mul(a, b)))
          fail_with_operands("mul extreme", ra, rb, (a * b).raw());
      }
    }
  }
}

}  // namespace

TEST(QFormat, AddSubSaturateAtBothEndsQ15_16) { check_add_sub_saturation<Q15_16>(); }
TEST(QFormat, AddSubSaturateAtBothEndsQ31_32) { check_add_sub_saturation<Q31_32>(); }
TEST(QFormat, AddSubRandomAgainstWideReferenceQ15_16) { check_add_sub_random<Q15_16>(); }

#ifdef __SIZEOF_INT128__
TEST(QFormat, AddSubRandomAgainstWideReferenceQ31_32) { check_add_sub_random<Q31_32>(); }
#endif

TEST(QFormat, NegationAndAbsOfMinSaturate) {
  check_neg_abs<Q15_16>();
  check_neg_abs<Q31_32>();
}

TEST(QFormat, MulSaturatesAtBothEnds) {
  check_mul_saturation<Q15_16>();
  check_mul_saturation<Q31_32>();
}

TEST(QFormat, MulRoundsHalfAwayFromZero) {
  check_mul_ties<Q15_16>();
  check_mul_ties<Q31_32>();
}

TEST(QFormat, MulQ15_16AgainstReference) { check_mul_against_reference<Q15_16>("Q15_16"); }
TEST(QFormat, MulQ31_32AgainstReference) { check_mul_against_reference<Q31_32>("Q31_32"); }

TEST(QFormat, MulExtremeOperandsExact) {
  check_mul_extremes_exact<Q15_16>();
  check_mul_extremes_exact<Q31_32>();
}

namespace {

template <typename T>
void check_div_by_zero() {
  Checked<T> c = T::checked_div(T(3), T::zero());
  CHECK(c.saturated && c.invalid && c.value == T::max());
  c = T::checked_div(T::epsilon(), T::zero());
  CHECK(c.saturated && c.invalid && c.value == T::max());
  c = T::checked_div(T(-3), T::zero());
  CHECK(c.saturated && c.invalid && c.value == T::min());
  c = T::checked_div(T::min(), T::zero());
  CHECK(c.saturated && c.invalid && c.value == T::min());
  c = T::checked_div(T::zero(), T::zero());
  CHECK(!c.saturated && c.invalid && c.value == T::zero());
  CHECK(T(1) / T::zero() == T::max());
  CHECK(T(-1) / T::zero() == T::min());
  CHECK(T::zero() / T::zero() == T::zero());
}

template <typename T>
void check_div_edges() {
  const T eps = T::epsilon();
  Checked<T> c = T::checked_div(T::min(), T(-1));
  CHECK(c.saturated && !c.invalid && c.value == T::max());
  c = T::checked_div(T::min(), T(1));
  CHECK(c.ok() && c.value == T::min());
  c = T::checked_div(T::max(), T(-1));
  CHECK(c.ok() && c.value == T::min() + eps);
  c = T::checked_div(T::max(), eps);
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_div(T::min(), eps);
  CHECK(c.saturated && c.value == T::min());
  c = T::checked_div(T::min(), -eps);
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_div(T::max(), T(0.5));
  CHECK(c.saturated && c.value == T::max());
  c = T::checked_div(eps, T::max());  // ~2^-(bits-1) LSB -> 0, not flagged
  CHECK(c.ok() && c.value == T::zero());
  c = T::checked_div(T::max(), T::max());
  CHECK(c.ok() && c.value == T(1));
  c = T::checked_div(T::min(), T::min());
  CHECK(c.ok() && c.value == T(1));
  c = T::checked_div(T::min(), T(2));
  CHECK(c.ok() && c.value.raw() == T::min().raw() / 2);
  // Ties, away from zero.
  CHECK(T::from_raw(1) / T(2) == T::from_raw(1));
  CHECK(T::from_raw(-1) / T(2) == T::from_raw(-1));
  CHECK(T::from_raw(1) / T(-2) == T::from_raw(-1));
  CHECK(T::from_raw(3) / T(2) == T::from_raw(2));
  CHECK(T::from_raw(5) / T(-2) == T::from_raw(-3));
  CHECK(T::from_raw(1) / T(4) == T::zero());
  CHECK(T(1) / T(3) * T(3) != T(1));  // rounding is real ...
  CHECK(abs(T(1) / T(3) * T(3) - T(1)) <= eps);  // ... but within an LSB here
  CHECK(T(7.5) / T(-2.5) == T(-3));
  CHECK(T(-1) / T(-8) == T(0.125));
}

template <typename T>
void check_div_against_reference(const char* name) {
  const long double scale = lsb_scale<T>();
  Rng rng(kSeed + 3);
  ErrorStat stat;
  long saturated = 0;
  for (int i = 0; i < kRandomOps; ++i) {
    const T a = T::from_raw(rng.raw<StorageOf<T>>());
    T b = T::from_raw(rng.raw<StorageOf<T>>());
    if (b.raw() == 0) b = T::epsilon();
    const Checked<T> got = T::checked_div(a, b);
    if constexpr (exact_reference_available<T>()) {
      if (!matches_exact(got, exact_div(a, b))) fail_with_operands(name, a.raw(), b.raw(), got.value.raw());
    }
    const long double ref = static_cast<long double>(a.raw()) * scale / static_cast<long double>(b.raw());
    if (got.saturated) {
      ++saturated;
      if (std::fabs(ref) < static_cast<long double>(T::max().raw()) - 1) fail_with_operands(name, a.raw(), b.raw(), 0);
      continue;
    }
    const long double err = lsb_error(static_cast<long double>(got.value.raw()), ref);
    if (err > 0.5L) fail_with_operands(name, a.raw(), b.raw(), got.value.raw());
    stat.add(err);
  }
  char text[160];
  std::snprintf(text, sizeof text, "%s / vs long double (%ld saturated)", name, saturated);
  print_stat(text, stat);
  CHECK(stat.max_lsb <= 0.5L);
  CHECK(stat.samples > kRandomOps / 3);
  if constexpr (exact_reference_available<T>()) {
    for (const auto ra : extreme_raws<T>()) {
      for (const auto rb : extreme_raws<T>()) {
        if (rb == 0) continue;
        if (!matches_exact(T::checked_div(T::from_raw(ra), T::from_raw(rb)), exact_div(T::from_raw(ra), T::from_raw(rb))))
          fail_with_operands("div extreme", ra, rb, (T::from_raw(ra) / T::from_raw(rb)).raw());
      }
    }
  }
}

template <typename T>
void check_sqrt(const char* name) {
  Checked<T> c = T::checked_sqrt(T(-1));
  CHECK(c.invalid && !c.saturated && c.value == T::zero());
  CHECK(sqrt(T::min()) == T::zero());
  CHECK(T::checked_sqrt(T::zero()).ok() && sqrt(T::zero()) == T::zero());
  CHECK(sqrt(T(4)) == T(2));
  CHECK(sqrt(T(0.25)) == T(0.5));
  CHECK(sqrt(T(1)) == T(1));
  CHECK(T::checked_sqrt(T::max()).ok());
  const long double scale = lsb_scale<T>();
  Rng rng(kSeed + 4);
  ErrorStat stat;
  for (int i = 0; i < kRandomOps; ++i) {
    StorageOf<T> r = rng.raw<StorageOf<T>>();
    if (r < 0) r = static_cast<StorageOf<T>>(-(r + 1));
    const T a = T::from_raw(r);
    const Checked<T> got = T::checked_sqrt(a);
    if (!got.ok()) fail_with_operands(name, r, 0, got.value.raw());
    const long double ref = std::sqrt(static_cast<long double>(r) * scale);
    const long double err = lsb_error(static_cast<long double>(got.value.raw()), ref);
    if (err > 0.5L) fail_with_operands(name, r, 0, got.value.raw());
    stat.add(err);
#ifdef __SIZEOF_INT128__
    // Exact: (2 root - 1)^2 <= 4 n < (2 root + 1)^2 with n = raw * 2^F.
    const U128n n4 = (static_cast<U128n>(static_cast<std::uint64_t>(r)) << T::kFracBits) * 4u;
    const U128n root = static_cast<U128n>(static_cast<std::uint64_t>(got.value.raw()));
    const U128n lo = root == 0 ? 0 : (2 * root - 1) * (2 * root - 1);
    if (n4 < lo || n4 >= (2 * root + 1) * (2 * root + 1)) fail_with_operands(name, r, 1, got.value.raw());
#endif
  }
  char text[160];
  std::snprintf(text, sizeof text, "%s sqrt vs long double", name);
  print_stat(text, stat);
  CHECK(stat.max_lsb <= 0.5L);
}

}  // namespace

TEST(QFormat, DivisionByZeroSaturatesTowardTheDividendsSign) {
  check_div_by_zero<Q15_16>();
  check_div_by_zero<Q31_32>();
}

TEST(QFormat, DivisionEdgeCases) {
  check_div_edges<Q15_16>();
  check_div_edges<Q31_32>();
}

TEST(QFormat, DivisionQ15_16AgainstReference) { check_div_against_reference<Q15_16>("Q15_16"); }
TEST(QFormat, DivisionQ31_32AgainstReference) { check_div_against_reference<Q31_32>("Q31_32"); }

TEST(QFormat, SqrtRoundsToNearest) {
  check_sqrt<Q15_16>("Q15_16");
  check_sqrt<Q31_32>("Q31_32");
}

#ifdef __SIZEOF_INT128__
TEST(QFormat, Portable128BitMultiplyMatchesInt128) {
  namespace d = rths::fixed::detail;
  const std::uint64_t m = ~std::uint64_t{0};
  const std::array<std::uint64_t, 14> edges = {0, 1, 2, 0xffffffffu, 0x100000000u, 0x1ffffffffu, m, m - 1,
                                               m >> 1, (m >> 1) + 1, 0x8000000000000001u, 0xdeadbeefcafebabeu,
                                               0x00000000ffffffffu << 16, 3};
  auto check_pair = [](std::uint64_t a, std::uint64_t b) {
    const d::U128 u = d::mul_u64(a, b);
    const U128n ru = static_cast<U128n>(a) * b;
    if (u.hi != static_cast<std::uint64_t>(ru >> 64) || u.lo != static_cast<std::uint64_t>(ru))
      fail_with_operands("mul_u64", static_cast<long long>(a), static_cast<long long>(b), 0);
    const auto sa = static_cast<std::int64_t>(a);
    const auto sb = static_cast<std::int64_t>(b);
    const d::U128 s = d::mul_i64(sa, sb);
    const U128n rs = static_cast<U128n>(static_cast<I128>(sa) * sb);
    if (s.hi != static_cast<std::uint64_t>(rs >> 64) || s.lo != static_cast<std::uint64_t>(rs))
      fail_with_operands("mul_i64", sa, sb, 0);
  };
  for (const std::uint64_t a : edges)
    for (const std::uint64_t b : edges) check_pair(a, b);
  Rng rng(kSeed + 5);
  for (int i = 0; i < kRandomOps; ++i) {
    const std::uint64_t a = rng.u64();
    const std::uint64_t b = rng.u64();
    check_pair(a, b);
    check_pair(a >> (rng.u32() % 64), b >> (rng.u32() % 64));
  }
}

TEST(QFormat, Portable128BitDivideAndSqrtMatchInt128) {
  namespace d = rths::fixed::detail;
  Rng rng(kSeed + 6);
  for (int i = 0; i < kRandomOps; ++i) {
    std::uint64_t den = rng.u64() >> (rng.u32() % 64);
    if (den == 0) den = 1;
    const std::uint64_t hi = rng.u64() % den;  // precondition hi < den
    const std::uint64_t lo = rng.u64();
    const d::DivMod64 qr = d::div_u128_u64(d::U128{hi, lo}, den);
    const U128n n = (static_cast<U128n>(hi) << 64) | lo;
    if (qr.quotient != static_cast<std::uint64_t>(n / den) || qr.remainder != static_cast<std::uint64_t>(n % den))
      fail_with_operands("div_u128_u64", static_cast<long long>(hi), static_cast<long long>(den), 0);
    const std::uint64_t h2 = rng.u64() >> (rng.u32() % 65 == 64 ? 63 : rng.u32() % 64);
    const d::SqrtRem<d::U128> s = d::isqrt(d::U128{h2, lo});
    const U128n n2 = (static_cast<U128n>(h2) << 64) | lo;
    const U128n root = (static_cast<U128n>(s.root.hi) << 64) | s.root.lo;
    const U128n rem = (static_cast<U128n>(s.remainder.hi) << 64) | s.remainder.lo;
    const bool below_next = root == ~std::uint64_t{0} || (root + 1) * (root + 1) > n2;
    if (s.root.hi != 0 || root * root > n2 || !below_next || rem != n2 - root * root)
      fail_with_operands("isqrt", static_cast<long long>(h2), static_cast<long long>(lo), 0);
  }
  // Extremes: the largest numerator, divisor 2^63 and 2^64 - 1.
  const std::uint64_t m = ~std::uint64_t{0};
  d::DivMod64 qr = d::div_u128_u64(d::U128{m - 1, m}, m);
  CHECK(qr.quotient == m && qr.remainder == m - 1);
  qr = d::div_u128_u64(d::U128{(m >> 1), m}, std::uint64_t{1} << 63);
  CHECK(qr.quotient == m && qr.remainder == (m >> 1));
  const d::SqrtRem<d::U128> s = d::isqrt(d::U128{m, m});
  CHECK(s.root == (d::U128{0, m}) && s.remainder == (d::U128{1, m - 1}));  // 2^128-1 - (2^64-1)^2
}
#endif

#ifdef __SIZEOF_INT128__
namespace {

// Every operation of a format against the exact wide reference, random and extreme operands.
template <typename T>
void check_format_exact(const char* name) {
  using W = Wide<T>;
  Rng rng(kSeed + 9);
  auto check = [name](T a, T b) {
    const W ra = static_cast<W>(a.raw());
    const W rb = static_cast<W>(b.raw());
    if (!matches_exact(T::checked_add(a, b), ra + rb)) fail_with_operands(name, a.raw(), b.raw(), 1);
    if (!matches_exact(T::checked_sub(a, b), ra - rb)) fail_with_operands(name, a.raw(), b.raw(), 2);
    if (!matches_exact(T::checked_mul(a, b), exact_mul(a, b))) fail_with_operands(name, a.raw(), b.raw(), 3);
    if (b.raw() != 0 && !matches_exact(T::checked_div(a, b), exact_div(a, b)))
      fail_with_operands(name, a.raw(), b.raw(), 4);
    if (a.raw() >= 0) {
      const U128n n4 = (static_cast<U128n>(static_cast<std::uint64_t>(a.raw())) << T::kFracBits) * 4u;
      const Checked<T> s = T::checked_sqrt(a);
      const U128n root = static_cast<U128n>(static_cast<std::uint64_t>(s.value.raw()));
      const U128n lo = root == 0 ? 0 : (2 * root - 1) * (2 * root - 1);
      if (!s.ok() || n4 < lo || n4 >= (2 * root + 1) * (2 * root + 1)) fail_with_operands(name, a.raw(), 0, 5);
    }
  };
  for (int i = 0; i < kRandomOps / 4; ++i)
    check(T::from_raw(rng.raw<StorageOf<T>>()), T::from_raw(rng.raw<StorageOf<T>>()));
  for (const auto ra : extreme_raws<T>())
    for (const auto rb : extreme_raws<T>()) check(T::from_raw(ra), T::from_raw(rb));
}

}  // namespace

TEST(QFormat, OtherFormatsAgainstWideReference) {
  check_format_exact<rths::fixed::Q<std::int32_t, 1>>("Q30_1");
  check_format_exact<rths::fixed::Q<std::int32_t, 30>>("Q1_30");
  check_format_exact<rths::fixed::Q<std::int64_t, 1>>("Q62_1");
  check_format_exact<rths::fixed::Q<std::int64_t, 62>>("Q1_62");
  check_format_exact<Q15_16>("Q15_16");
  check_format_exact<Q31_32>("Q31_32");
}
#endif

TEST(QFormat, ComparisonsAndCompoundAssignment) {
  CHECK(Q31_32(1) < Q31_32(2));
  CHECK(Q31_32(-2) < Q31_32(-1));
  CHECK(Q31_32::min() < Q31_32::max());
  CHECK(Q31_32(1.5) >= Q31_32(1.5));
  CHECK(Q31_32(1.5) != Q31_32(1.5) + Q31_32::epsilon());
  CHECK((Q15_16(3) <=> Q15_16(3)) == 0);
  CHECK((Q15_16(-3) <=> Q15_16(3)) < 0);
  Q31_32 x(10);
  x += Q31_32(2.5);
  CHECK(x == Q31_32(12.5));
  x -= Q31_32(0.5);
  CHECK(x == Q31_32(12));
  x *= Q31_32(-0.25);
  CHECK(x == Q31_32(-3));
  x /= Q31_32(-4);
  CHECK(x == Q31_32(0.75));
  Q15_16 y = Q15_16::max();
  y += Q15_16::max();
  CHECK(y == Q15_16::max());
  y *= Q15_16(-2);
  CHECK(y == Q15_16::min());
  y -= Q15_16(1);
  CHECK(y == Q15_16::min());
  y /= Q15_16::zero();
  CHECK(y == Q15_16::min());
}

TEST(QFormat, StatusAccumulatesStickyFlags) {
  Status st;
  CHECK(st.ok());
  Q31_32 v = st.take(Q31_32::checked_mul(Q31_32(3), Q31_32(4)));
  CHECK(v == Q31_32(12) && st.ok());
  v = st.take(Q31_32::checked_add(Q31_32::max(), v));
  CHECK(v == Q31_32::max() && st.saturated && !st.invalid);
  v = st.take(Q31_32::checked_sub(Q31_32(1), Q31_32(1)));  // ok, flags stay
  CHECK(v == Q31_32::zero() && st.saturated && !st.ok());
  v = st.take(Q31_32::checked_from_double(std::numeric_limits<double>::quiet_NaN()));
  CHECK(st.invalid && st.saturated);
  st.clear();
  CHECK(st.ok());
  (void)st.take(Q15_16::checked_div(Q15_16::zero(), Q15_16::zero()));
  CHECK(st.invalid && !st.saturated);
  // Status works in constant expressions too.
  constexpr bool kFlagged = [] {
    Status s;
    (void)s.take(Q15_16::checked_neg(Q15_16::min()));
    return s.saturated && !s.invalid;
  }();
  CHECK(kFlagged);
}

TEST(QFormat, ConstexprEvaluation) {
  // The static_asserts at the top of this file are the test; this repeats a few at run time so
  // that a constant-folding difference would show.
  volatile double one_and_half = 1.5;
  CHECK(Q15_16(one_and_half).raw() == 98304);
  constexpr Q31_32 kDiv = Q31_32(1) / Q31_32(3);
  CHECK(kDiv == Q31_32(static_cast<double>(one_and_half) - 0.5) / Q31_32(3));
  constexpr Q31_32 kRoot = sqrt(Q31_32(2));
  CHECK(kRoot == sqrt(Q31_32(static_cast<double>(one_and_half) + 0.5)));
  constexpr Q15_16 kSat = Q15_16::max() * Q15_16(3) - Q15_16::min();
  CHECK(kSat == Q15_16::max());
}

// =============================================================================================
namespace {

template <typename T, int R, int C>
using Mat = Eigen::Matrix<T, R, C>;

template <typename T, int R, int C>
Mat<T, R, C> random_matrix(Rng& rng, long double bound) {
  const std::int64_t limit = static_cast<std::int64_t>(bound * lsb_scale<T>());
  Mat<T, R, C> m;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) m(i, j) = q_raw<T>(rng.raw_within(limit));
  return m;
}

// Exact values as long double (64-bit significand holds any int64 raw).
template <typename T, int R, int C>
Mat<long double, R, C> to_ld(const Mat<T, R, C>& m) {
  Mat<long double, R, C> out;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) out(i, j) = static_cast<long double>(m(i, j).raw()) / lsb_scale<T>();
  return out;
}

// Largest |got - ref| in LSB.
template <typename T, int R, int C>
long double max_lsb_error(const Mat<T, R, C>& got, const Mat<long double, R, C>& ref) {
  long double worst = 0;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j)
      worst = std::max(worst, lsb_error(static_cast<long double>(got(i, j).raw()), ref(i, j) * lsb_scale<T>()));
  return worst;
}

// Bounds keep every sum of up to 16 products in range for both formats.
template <typename T>
long double value_bound() {
  return std::is_same_v<StorageOf<T>, std::int32_t> ? 40.0L : 1000.0L;
}

template <typename T>
void check_small_products(const char* name) {
  constexpr int kTrials = 20000;
  Rng rng(kSeed + 7);
  ErrorStat ax_stat;
  ErrorStat ab_stat;
  ErrorStat dot_stat;
  ErrorStat axpy_stat;
  const long double bound = value_bound<T>();
  for (int t = 0; t < kTrials; ++t) {
    const Mat<T, 2, 2> A = random_matrix<T, 2, 2>(rng, bound);
    const Mat<T, 2, 2> B = random_matrix<T, 2, 2>(rng, bound);
    const Mat<T, 2, 1> x = random_matrix<T, 2, 1>(rng, bound);
    const Mat<T, 2, 1> y = random_matrix<T, 2, 1>(rng, bound);
    const Mat<T, 2, 1> ax = A * x;
    const Mat<T, 2, 2> ab = A * B;
    const Mat<T, 2, 2> lazy = A.lazyProduct(B);
    const T dot = x.dot(y);
    const Mat<T, 2, 1> axpy = A * x + x * T(2);
    ax_stat.add(max_lsb_error(ax, Mat<long double, 2, 1>(to_ld(A) * to_ld(x))));
    ab_stat.add(max_lsb_error(ab, Mat<long double, 2, 2>(to_ld(A) * to_ld(B))));
    dot_stat.add(lsb_error(static_cast<long double>(dot.raw()), to_ld(x).dot(to_ld(y)) * lsb_scale<T>()));
    axpy_stat.add(max_lsb_error(axpy, Mat<long double, 2, 1>(to_ld(A) * to_ld(x) + to_ld(x) * 2.0L)));
    if (ab != lazy) FAIL("A * B differs from A.lazyProduct(B)");
    // Each coefficient is the exactly summed, individually rounded products.
    for (int i = 0; i < 2; ++i) {
      if (ax(i) != A(i, 0) * x(0) + A(i, 1) * x(1)) FAIL("A * x is not the sum of rounded products");
      if (axpy(i) != ax(i) + x(i) * T(2)) FAIL("A * x + x * 2 is not the coefficient-wise result");
    }
  }
  char text[200];
  std::snprintf(text, sizeof text, "%s 2x2 A*x (bound 1 LSB)", name);
  print_stat(text, ax_stat);
  std::snprintf(text, sizeof text, "%s 2x2 A*B and lazyProduct (bound 1 LSB)", name);
  print_stat(text, ab_stat);
  std::snprintf(text, sizeof text, "%s 2-vector dot (bound 1 LSB)", name);
  print_stat(text, dot_stat);
  std::snprintf(text, sizeof text, "%s A*x + x*2 (bound 1 LSB)", name);
  print_stat(text, axpy_stat);
  CHECK(ax_stat.max_lsb <= 1.0L);
  CHECK(ab_stat.max_lsb <= 1.0L);
  CHECK(dot_stat.max_lsb <= 1.0L);
  CHECK(axpy_stat.max_lsb <= 1.0L);
}

template <typename T>
void check_large_products(const char* name) {
  constexpr int kTrials = 300;
  Rng rng(kSeed + 8);
  ErrorStat gemm;
  ErrorStat gemv;
  const long double bound = value_bound<T>();
  for (int t = 0; t < kTrials; ++t) {
    const Mat<T, 8, 8> A = random_matrix<T, 8, 8>(rng, bound);
    const Mat<T, 8, 8> B = random_matrix<T, 8, 8>(rng, bound);
    const Mat<T, 8, 8> ab = A * B;  // Eigen's blocked GEMM path (8 + 8 + 8 >= 20)
    gemm.add(max_lsb_error(ab, Mat<long double, 8, 8>(to_ld(A) * to_ld(B))));
    if (ab != A.lazyProduct(B)) FAIL("8x8 GEMM differs from lazyProduct");
    const Mat<T, 16, 16> D = random_matrix<T, 16, 16>(rng, bound);
    const Mat<T, 16, 1> v = random_matrix<T, 16, 1>(rng, bound);
    const Mat<T, 16, 1> dv = D * v;  // GEMV path
    gemv.add(max_lsb_error(dv, Mat<long double, 16, 1>(to_ld(D) * to_ld(v))));
    if (dv != D.lazyProduct(v)) FAIL("16x16 GEMV differs from lazyProduct");
  }
  char text[200];
  std::snprintf(text, sizeof text, "%s 8x8 A*B, GEMM (bound 4 LSB)", name);
  print_stat(text, gemm);
  std::snprintf(text, sizeof text, "%s 16x16 A*v, GEMV (bound 8 LSB)", name);
  print_stat(text, gemv);
  CHECK(gemm.max_lsb <= 4.0L);
  CHECK(gemv.max_lsb <= 8.0L);
}

}  // namespace

TEST_GROUP(QFormatEigen){};

TEST(QFormatEigen, NumTraits) {
  using NT = Eigen::NumTraits<Q31_32>;
  LONGS_EQUAL(0, NT::IsComplex);
  LONGS_EQUAL(0, NT::IsInteger);
  LONGS_EQUAL(1, NT::IsSigned);
  LONGS_EQUAL(0, NT::RequireInitialization);
  LONGS_EQUAL(1, NT::ReadCost);
  LONGS_EQUAL(1, NT::AddCost);
  LONGS_EQUAL(3, NT::MulCost);
  CHECK(NT::epsilon() == Q31_32::epsilon());
  CHECK(NT::highest() == Q31_32::max());
  CHECK(NT::lowest() == Q31_32::min());
  CHECK(NT::dummy_precision() == Q31_32(std::ldexp(1.0, -16)));
  CHECK(Eigen::NumTraits<Q15_16>::dummy_precision() == Q15_16(std::ldexp(1.0, -8)));
  LONGS_EQUAL(9, NT::digits10());
  LONGS_EQUAL(4, Eigen::NumTraits<Q15_16>::digits10());
  LONGS_EQUAL(32, NT::digits());
  CHECK((std::is_same_v<NT::Real, Q31_32>));
  CHECK(Eigen::numext::isfinite(Q31_32::max()));
  CHECK(!Eigen::numext::isnan(Q31_32::min()));
  CHECK(!Eigen::numext::isinf(Q31_32::min()));
  CHECK(Eigen::numext::abs(Q31_32(-2)) == Q31_32(2));
  CHECK(Eigen::numext::abs2(Q31_32(-3)) == Q31_32(9));
  CHECK(Eigen::numext::sqrt(Q31_32(9)) == Q31_32(3));
  CHECK(Eigen::numext::conj(Q31_32(-3)) == Q31_32(-3));
  CHECK(Eigen::numext::real(Q31_32(-3)) == Q31_32(-3));
  CHECK(Eigen::numext::imag(Q31_32(-3)) == Q31_32::zero());
}

TEST(QFormatEigen, FixedSizeTypesHoldTheirStorageInline) {
  using M2 = Eigen::Matrix<Q31_32, 2, 2>;
  using V2 = Eigen::Matrix<Q31_32, 2, 1>;
  static_assert(sizeof(M2) == 4 * sizeof(Q31_32));
  static_assert(sizeof(Eigen::Matrix<Q15_16, 16, 16>) == 256 * sizeof(Q15_16));
  M2 A = M2::Identity();
  V2 x = V2::Ones();
  using AxPlain = typename decltype(A * x)::PlainObject;
  using ABPlain = typename decltype(A * A)::PlainObject;
  using AxpyPlain = typename decltype(A * x + x * Q31_32(2))::PlainObject;
  static_assert(AxPlain::MaxSizeAtCompileTime == 2 && AxPlain::SizeAtCompileTime == 2);
  static_assert(ABPlain::MaxSizeAtCompileTime == 4);
  static_assert(AxpyPlain::MaxSizeAtCompileTime == 2);
  static_assert(std::is_same_v<decltype(x.dot(x)), Q31_32>);
  // The heap-free guarantee at build level: firmware/src/q_format_check.cpp instantiates these
  // operations with -fno-exceptions -fno-rtti -DEIGEN_NO_MALLOC (rths_firmware_freestanding_check).
  CHECK((A * x + x * Q31_32(2)) == V2::Constant(Q31_32(3)));
}

TEST(QFormatEigen, SmallProductsQ15_16AgainstLongDouble) { check_small_products<Q15_16>("Q15_16"); }
TEST(QFormatEigen, SmallProductsQ31_32AgainstLongDouble) { check_small_products<Q31_32>("Q31_32"); }
TEST(QFormatEigen, LargerFixedSizeProductsQ15_16) { check_large_products<Q15_16>("Q15_16"); }
TEST(QFormatEigen, LargerFixedSizeProductsQ31_32) { check_large_products<Q31_32>("Q31_32"); }

TEST(QFormatEigen, HandComputedProducts) {
  Eigen::Matrix<Q31_32, 2, 2> A;
  A << Q31_32(1.5), Q31_32(-2), Q31_32(0.25), Q31_32(4);
  Eigen::Matrix<Q31_32, 2, 1> x(Q31_32(2), Q31_32(-1));
  Eigen::Matrix<Q31_32, 2, 1> y(Q31_32(0.5), Q31_32(3));
  const Eigen::Matrix<Q31_32, 2, 1> ax = A * x;
  CHECK_EQUAL(Q31_32(5), ax(0));      // 3 + 2
  CHECK_EQUAL(Q31_32(-3.5), ax(1));   // 0.5 - 4
  const Eigen::Matrix<Q31_32, 2, 2> aa = A * A;
  CHECK_EQUAL(Q31_32(1.75), aa(0, 0));   // 2.25 - 0.5
  CHECK_EQUAL(Q31_32(-11), aa(0, 1));    // -3 - 8
  CHECK_EQUAL(Q31_32(1.375), aa(1, 0));  // 0.375 + 1
  CHECK_EQUAL(Q31_32(15.5), aa(1, 1));   // -0.5 + 16
  CHECK_EQUAL(Q31_32(-2), x.dot(y));     // 1 - 3
  const Eigen::Matrix<Q31_32, 2, 1> axpy = A * x + x * Q31_32(2);
  CHECK_EQUAL(Q31_32(9), axpy(0));
  CHECK_EQUAL(Q31_32(-5.5), axpy(1));
  CHECK(A.lazyProduct(A) == aa);
  CHECK((A.transpose() * x)(1) == Q31_32(-8));  // -4 - 4
}

TEST(QFormatEigen, SaturationInsideExpressions) {
  using V = Eigen::Matrix<Q15_16, 4, 1>;
  const V big = V::Constant(Q15_16(20000));
  CHECK(big.sum() == Q15_16::max());
  CHECK(big.dot(big) == Q15_16::max());
  CHECK((-big).sum() == Q15_16::min());
  CHECK((big * Q15_16(4))(0) == Q15_16::max());
  Eigen::Matrix<Q31_32, 2, 2> A = Eigen::Matrix<Q31_32, 2, 2>::Constant(Q31_32(1e5));
  const Eigen::Matrix<Q31_32, 2, 1> x = Eigen::Matrix<Q31_32, 2, 1>::Constant(Q31_32(-1e5));
  const Eigen::Matrix<Q31_32, 2, 1> ax = A * x;
  CHECK(ax(0) == Q31_32::min() && ax(1) == Q31_32::min());
  CHECK((A * A)(1, 1) == Q31_32::max());
}

TEST(QFormatEigen, NormCastIsApproxAndReductions) {
  Eigen::Matrix<Q31_32, 2, 1> v(Q31_32(3), Q31_32(-4));
  CHECK_EQUAL(Q31_32(25), v.squaredNorm());
  CHECK_EQUAL(Q31_32(5), v.norm());
  CHECK_EQUAL(Q31_32(-4), v.minCoeff());
  CHECK_EQUAL(Q31_32(4), v.cwiseAbs().maxCoeff());
  CHECK_EQUAL(Q31_32(-1), v.sum());
  CHECK(v.allFinite() && !v.hasNaN());
  const Eigen::Vector2d vd = v.cast<double>();
  CHECK(vd(0) == 3.0 && vd(1) == -4.0);
  const Eigen::Matrix<Q15_16, 2, 1> back = Eigen::Vector2d(0.1, -1e9).cast<Q15_16>();
  CHECK(back(0) == Q15_16(0.1) && back(1) == Q15_16::min());
  Eigen::Matrix<Q31_32, 2, 2> A = Eigen::Matrix<Q31_32, 2, 2>::Identity() * Q31_32(10);
  Eigen::Matrix<Q31_32, 2, 2> B = A;
  B(0, 1) = Q31_32(1e-6);
  CHECK(A.isApprox(B));
  B(0, 1) = Q31_32(0.01);
  CHECK(!A.isApprox(B));
  CHECK(A.isApprox(A));
  CHECK((Eigen::Matrix<Q31_32, 2, 2>::Zero()).isZero());
}

TEST(QFormatEigen, BuildCheckInstantiationRuns) {
  std::array<std::int64_t, 13> in = {1 << 20, -(1 << 17), 3 << 16, 5, -7, 1 << 16, 2 << 16, 123456,
                                     -(1 << 16), 1 << 15, 99, -(1 << 18), 10};
  std::array<std::int64_t, 4> out{};
  const std::int64_t flagged = rths::fixed::detail::instantiate_for_build_check(in.data(), out.data());
  CHECK(flagged == 0 || flagged == 1);
  std::array<std::int64_t, 4> again{};
  CHECK(rths::fixed::detail::instantiate_for_build_check(in.data(), again.data()) == flagged);
  CHECK(out == again);
}
