// Build check for rths/fixed/q_format.hpp and q_format_eigen.hpp: instantiates every Q operation
// and the fixed-size Eigen products the controller uses, for both storages. Part of
// RTHS_FIRMWARE_SOURCES, so it is also compiled with -fno-exceptions -fno-rtti -DEIGEN_NO_MALLOC
// (rths_firmware_freestanding_check). Nothing here is called by the firmware.

#include <cstdint>

#include "rths/fixed/q_format.hpp"
#include "rths/fixed/q_format_eigen.hpp"

namespace rths::fixed::detail {

// Declared here only; referenced by nothing, so it has external linkage to keep the code alive.
std::int64_t instantiate_for_build_check(const std::int64_t* in, std::int64_t* out);

namespace {

template <typename T>
std::int64_t exercise_scalar(std::int64_t a_raw, std::int64_t b_raw, double d, Status& st) {
  using S = typename T::storage_type;
  const T a = T::from_raw(static_cast<S>(a_raw));
  const T b = T::from_raw(static_cast<S>(b_raw));
  T acc = T(d) + T(static_cast<float>(d)) + T(3);
  acc += a * b;
  acc -= a / b;
  acc *= -a;
  acc /= abs(b) + sqrt(a);
  acc = acc + (a < b ? T::max() : T::min()) - T::epsilon() + (+T::lowest());
  acc = acc + st.take(T::checked_add(a, b)) + st.take(T::checked_sub(a, b)) +
        st.take(T::checked_mul(a, b)) + st.take(T::checked_div(a, b)) +
        st.take(T::checked_neg(a)) + st.take(T::checked_abs(b)) + st.take(T::checked_sqrt(a)) +
        st.take(T::checked_from_double(d)) + st.take(T::checked_from_float(static_cast<float>(d))) +
        st.take(T::checked_from_int(a_raw));
  const bool ordered = (a <=> b) < 0 && a != b && !(a == b);
  return static_cast<std::int64_t>(acc.raw()) + static_cast<std::int64_t>(acc.to_double()) +
         static_cast<std::int64_t>(acc.to_float()) + (ordered ? 1 : 0);
}

template <typename T>
std::int64_t exercise_eigen(const std::int64_t* in) {
  using S = typename T::storage_type;
  Eigen::Matrix<T, 2, 2> A;
  Eigen::Matrix<T, 2, 2> B;
  Eigen::Matrix<T, 2, 1> x;
  Eigen::Matrix<T, 2, 1> y;
  for (int i = 0; i < 4; ++i) {
    A(i / 2, i % 2) = T::from_raw(static_cast<S>(in[i]));
    B(i % 2, i / 2) = T::from_raw(static_cast<S>(in[i + 4]));
  }
  x << T::from_raw(static_cast<S>(in[8])), T::from_raw(static_cast<S>(in[9]));
  y << T::from_raw(static_cast<S>(in[10])), T::from_raw(static_cast<S>(in[11]));
  const Eigen::Matrix<T, 2, 1> ax = A * x + x * T(2);
  const Eigen::Matrix<T, 2, 2> ab = A * B;
  const Eigen::Matrix<T, 2, 2> lazy = A.lazyProduct(B);
  const T dot = x.dot(y);
  const T nrm = x.norm();
  const T sum = (ab + lazy).sum();
  // Larger fixed sizes: matrix-vector takes Eigen's GEMV path (fixed-size temporaries, no heap
  // code at all); matrix-matrix products with rows + cols + depth >= 20 would take the blocked
  // GEMM, whose (unused for fixed sizes) heap fallback references malloc, so they use lazyProduct.
  Eigen::Matrix<T, 8, 8> C = Eigen::Matrix<T, 8, 8>::Identity() * A(0, 0);
  const Eigen::Matrix<T, 8, 8> cc = C.lazyProduct(C);
  const Eigen::Matrix<T, 16, 16> D = Eigen::Matrix<T, 16, 16>::Constant(A(1, 1));
  const Eigen::Matrix<T, 16, 1> dv = D * Eigen::Matrix<T, 16, 1>::Constant(x(0));
  return static_cast<std::int64_t>(ax(0).raw()) + ab(1, 1).raw() + dot.raw() + nrm.raw() +
         sum.raw() + cc(7, 7).raw() + dv(15).raw() + (ab.isApprox(lazy) ? 1 : 0) +
         (ab.allFinite() ? 1 : 0) + ab.cwiseAbs().maxCoeff().raw();
}

}  // namespace

std::int64_t instantiate_for_build_check(const std::int64_t* in, std::int64_t* out) {
  Status st;
  const double d = static_cast<double>(in[12]) * 0.25;
  out[0] = exercise_scalar<Q15_16>(in[0], in[1], d, st);
  out[1] = exercise_scalar<Q31_32>(in[0], in[1], d, st);
  out[2] = exercise_eigen<Q15_16>(in);
  out[3] = exercise_eigen<Q31_32>(in);
  return st.ok() ? 0 : 1;
}

}  // namespace rths::fixed::detail
