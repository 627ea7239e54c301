#pragma once
// LU factorisation with partial pivoting of a small fixed-size matrix, for the controller's
// configure() step (no heap, no exceptions, no static locals: unlike Eigen's PartialPivLU, whose
// blocked path keeps a heap fallback and a thread-safe static, it links on bare metal without
// malloc, free or __cxa_guard_*).
//
//   SmallLu<N> lu;
//   if (!lu.factor(A)) ...           // a zero pivot: A is singular
//   lu.rcond()                        // reciprocal 1-norm condition number, 1 / (|A|_1 |A^-1|_1)
//   X = lu.solve(B)                   // A X = B for any number of right-hand sides
//   Ainv = lu.inverse()
// Costs: factor O(N^3), solve O(N^2) per right-hand side, rcond O(N^3) (it forms the inverse:
// exact, not an estimate). Meant for N up to a few tens, once, before the test.

#include <Eigen/Core>
#include <cmath>

namespace rths::control {

template <int N>
class SmallLu {
 public:
  using Mat = Eigen::Matrix<double, N, N>;

  // Factors PA = LU. Returns false (and rcond() is 0) on a zero or non-finite pivot.
  bool factor(const Mat& a) {
    lu_ = a;
    ok_ = false;
    rcond_ = 0.0;
    for (int i = 0; i < N; ++i) perm_[i] = i;
    double norm = 0.0;  // 1-norm: the largest column sum
    for (int j = 0; j < N; ++j) {
      double s = 0.0;
      for (int i = 0; i < N; ++i) s += std::abs(a(i, j));
      norm = s > norm ? s : norm;
    }
    for (int k = 0; k < N; ++k) {
      int p = k;
      for (int i = k + 1; i < N; ++i)
        if (std::abs(lu_(i, k)) > std::abs(lu_(p, k))) p = i;
      if (!(std::abs(lu_(p, k)) > 0.0) || !std::isfinite(lu_(p, k))) return false;
      if (p != k) {
        for (int j = 0; j < N; ++j) {
          const double t = lu_(k, j);
          lu_(k, j) = lu_(p, j);
          lu_(p, j) = t;
        }
        const int t = perm_[k];
        perm_[k] = perm_[p];
        perm_[p] = t;
      }
      for (int i = k + 1; i < N; ++i) {
        const double m = lu_(i, k) / lu_(k, k);
        lu_(i, k) = m;
        for (int j = k + 1; j < N; ++j) lu_(i, j) -= m * lu_(k, j);
      }
    }
    ok_ = true;
    const Mat inv = inverse();
    double inv_norm = 0.0;
    for (int j = 0; j < N; ++j) {
      double s = 0.0;
      for (int i = 0; i < N; ++i) s += std::abs(inv(i, j));
      inv_norm = s > inv_norm ? s : inv_norm;
    }
    rcond_ = (norm > 0.0 && std::isfinite(inv_norm) && inv_norm > 0.0) ? 1.0 / (norm * inv_norm) : 0.0;
    return true;
  }

  bool ok() const { return ok_; }
  double rcond() const { return rcond_; }

  // Precondition: factor() returned true.
  template <int K>
  Eigen::Matrix<double, N, K> solve(const Eigen::Matrix<double, N, K>& b) const {
    Eigen::Matrix<double, N, K> x;
    for (int c = 0; c < K; ++c) {
      double y[N];
      for (int i = 0; i < N; ++i) {  // L y = P b
        double s = b(perm_[i], c);
        for (int j = 0; j < i; ++j) s -= lu_(i, j) * y[j];
        y[i] = s;
      }
      for (int i = N - 1; i >= 0; --i) {  // U x = y
        double s = y[i];
        for (int j = i + 1; j < N; ++j) s -= lu_(i, j) * x(j, c);
        x(i, c) = s / lu_(i, i);
      }
    }
    return x;
  }

  Mat inverse() const { return solve<N>(Mat::Identity()); }

 private:
  Mat lu_ = Mat::Zero();
  int perm_[N] = {};
  bool ok_ = false;
  double rcond_ = 0.0;
};

}  // namespace rths::control
