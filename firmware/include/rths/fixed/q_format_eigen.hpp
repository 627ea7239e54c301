#pragma once
// Eigen integration of rths::fixed::Q: Q<S, F> as the scalar of Eigen matrices, e.g.
//   Eigen::Matrix<Q31_32, 2, 2> A;  Eigen::Matrix<Q31_32, 2, 1> x;
//   A * x, A * B, A.lazyProduct(B), x.dot(y), A * x + x * Q31_32(2), x.norm(), A.cast<double>()
//
// - Every scalar operation Eigen performs is the saturating Q operation (products rounded to
//   nearest, ties away from zero; sums exact unless they saturate). A dot product of length n is
//   therefore within n/2 LSB of the exact result as long as no partial sum saturates. Saturating
//   addition is not associative: whether an intermediate sum of a product saturates can depend
//   on Eigen's evaluation order. Code that must know uses the Q::checked_* forms (the
//   controller's overflow monitor does).
// - Fixed-size matrices never allocate: the storage is inline and Eigen's products of fixed-size
//   operands use fixed-size temporaries. Use only fixed-size types in the firmware (it builds with
//   EIGEN_NO_MALLOC). Dynamic-size matrices of Q work on the host but allocate like any other.
//   One caveat: a matrix-matrix product with rows + cols + depth >= 20 (Eigen's
//   EIGEN_GEMM_TO_COEFFBASED_THRESHOLD, e.g. 8x8 * 8x8) goes through Eigen's blocked GEMM. For
//   fixed sizes that uses static blocks and does not allocate at run time, but its code keeps a
//   heap fallback, so the object file references malloc/free. Firmware code writes such products
//   as A.lazyProduct(B) (same result, see below; no heap code at all). Matrix-vector products of
//   any fixed size (GEMV) and all smaller products have no heap code.
// - Results do not depend on the product path: each scalar product is rounded once and the sums
//   are exact, so A * B == A.lazyProduct(B) bit for bit unless a partial sum saturates.
// - Q has no infinity and no NaN: NumTraits provides neither infinity() nor quiet_NaN(), and
//   isfinite() is always true, isnan()/isinf() always false.
// - No vectorisation: Eigen treats Q as a scalar without SIMD packets.
// - Conversions stay explicit: Q31_32(2), A.cast<double>(), Ad.cast<Q31_32>() (saturating).

#include <Eigen/Core>

#include "rths/fixed/q_format.hpp"

namespace rths::fixed {

// The real-valued helpers Eigen (and generic numeric code) look up by ADL.
template <typename S, int F>
constexpr Q<S, F> conj(Q<S, F> x) noexcept {
  return x;
}
template <typename S, int F>
constexpr Q<S, F> real(Q<S, F> x) noexcept {
  return x;
}
template <typename S, int F>
constexpr Q<S, F> imag(Q<S, F>) noexcept {
  return Q<S, F>::zero();
}
template <typename S, int F>
constexpr Q<S, F> abs2(Q<S, F> x) noexcept {
  return x * x;  // saturating
}
template <typename S, int F>
constexpr bool isfinite(Q<S, F>) noexcept {
  return true;
}
template <typename S, int F>
constexpr bool isnan(Q<S, F>) noexcept {
  return false;
}
template <typename S, int F>
constexpr bool isinf(Q<S, F>) noexcept {
  return false;
}

}  // namespace rths::fixed

namespace Eigen {

template <typename S, int F>
struct NumTraits<rths::fixed::Q<S, F>> {
  using Real = rths::fixed::Q<S, F>;
  using NonInteger = Real;
  using Literal = Real;
  using Nested = Real;

  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 3
  };

  static constexpr Real epsilon() noexcept { return Real::epsilon(); }  // 1 LSB
  // Weak epsilon for isApprox & co: 2^-floor(F/2), the smallest power of two whose square is
  // still at least 1 LSB (Eigen compares squared norms against precision^2).
  static constexpr Real dummy_precision() noexcept {
    return Real::from_raw(static_cast<S>(S{1} << (F - F / 2)));
  }
  static constexpr Real highest() noexcept { return Real::max(); }
  static constexpr Real lowest() noexcept { return Real::min(); }
  // Radix digits of the resolution (epsilon() == 2^-digits()), as Eigen derives them for
  // floating-point types, and the decimal digits of the fraction that survive a round trip:
  // floor(F * log10(2)).
  static constexpr int digits() noexcept { return F; }
  static constexpr int digits10() noexcept { return static_cast<int>(static_cast<long>(F) * 30103L / 100000L); }
};

}  // namespace Eigen
