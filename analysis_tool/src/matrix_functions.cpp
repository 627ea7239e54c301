#include "matrix_functions.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <utility>
#include <stdexcept>
#include <string>

namespace rths::analysis {

using Eigen::MatrixXd;

MatrixXd expm(const MatrixXd& A) {
  const double norm = A.cwiseAbs().colwise().sum().maxCoeff();
  int s = 0;
  if (norm > 0.25) s = static_cast<int>(std::ceil(std::log2(norm / 0.25)));
  const MatrixXd B = A / std::ldexp(1.0, s);
  MatrixXd E = MatrixXd::Identity(A.rows(), A.cols()), term = E;
  for (int k = 1; k <= 30; ++k) {  // ||B|| <= 1/4: 1/4^k / k! < 1e-20 by k = 18
    term = term * B / static_cast<double>(k);
    E += term;
    if (term.cwiseAbs().maxCoeff() < 1e-20 * E.cwiseAbs().maxCoeff()) break;
  }
  for (int i = 0; i < s; ++i) E = E * E;
  return E;
}

Eigen::VectorXd balance(MatrixXd& A) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  bool changed = true;
  for (int sweep = 0; changed && sweep < 100; ++sweep) {
    changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = A.col(i).cwiseAbs().sum() - std::abs(A(i, i));
      const double r = A.row(i).cwiseAbs().sum() - std::abs(A(i, i));
      if (!(c > 0.0) || !(r > 0.0)) continue;
      double f = 1.0, cc = c;
      const double s = c + r;
      while (cc < r / 2.0) cc *= 2.0, f *= 2.0;
      while (cc >= r * 2.0) cc /= 2.0, f /= 2.0;
      if ((cc + r / f) < 0.95 * s) {
        changed = true;
        d(i) *= f;
        A.row(i) /= f;
        A.col(i) *= f;
      }
    }
  }
  return d;
}

bool hessenberg_eigenvalues(MatrixXd& H, Eigen::VectorXcd& out) {
  using Eigen::Index;
  const Index n = H.rows();
  out.resize(n);
  const double eps = std::numeric_limits<double>::epsilon();
  double norm = 0.0;  // of the Hessenberg part: the scale of a zero diagonal pair
  for (Index i = 0; i < n; ++i)
    for (Index j = std::max<Index>(i - 1, 0); j < n; ++j) norm += std::abs(H(i, j));
  Index hi = n - 1;          // the active window is l..hi; below hi all has deflated
  int iter = 0, steps = 0;   // double steps since the last deflation, and in all
  double shifted = 0.0;      // the sum of the exceptional shifts taken off the diagonal
  while (hi >= 0) {
    // The lowest negligible subdiagonal entry splits off the window l..hi.
    Index l = hi;
    for (; l > 0; --l) {
      double s = std::abs(H(l - 1, l - 1)) + std::abs(H(l, l));
      if (s == 0.0) s = norm;
      if (std::abs(H(l, l - 1)) <= eps * s) break;
    }
    if (l == hi) {  // a 1 x 1 block: one real eigenvalue
      out(hi) = H(hi, hi) + shifted;
      --hi, iter = 0;
      continue;
    }
    if (l == hi - 1) {  // a 2 x 2 block: a real pair or a complex-conjugate pair
      const double a = H(hi - 1, hi - 1) + shifted, b = H(hi - 1, hi), c = H(hi, hi - 1), d = H(hi, hi) + shifted;
      const double mid = 0.5 * (a + d), half = 0.5 * (a - d), disc = half * half + b * c;
      if (disc >= 0.0) {
        // The root of larger magnitude directly, the other from the product (no cancellation).
        const double big = mid + std::copysign(std::sqrt(disc), mid);
        out(hi - 1) = big;
        out(hi) = big != 0.0 ? (a * d - b * c) / big : 0.0;
      } else {
        const double im = std::sqrt(-disc);
        out(hi - 1) = std::complex<double>(mid, im);
        out(hi) = std::complex<double>(mid, -im);
      }
      hi -= 2, iter = 0;
      continue;
    }
    if (++steps > 60 * static_cast<int>(n)) return false;
    // Shifts: the eigenvalues of the trailing 2 x 2 (through their sum and product), or an
    // exceptional pair every 10 steps without deflation, which breaks a cycle.
    double x = H(hi, hi), y = H(hi - 1, hi - 1), w = H(hi, hi - 1) * H(hi - 1, hi);
    if (iter > 0 && iter % 10 == 0) {
      shifted += x;
      for (Index i = 0; i <= hi; ++i) H(i, i) -= x;
      const double s = std::abs(H(hi, hi - 1)) + std::abs(H(hi - 1, hi - 2));
      x = y = 0.75 * s;
      w = -0.4375 * s * s;
    }
    ++iter;
    // Where the bulge starts: the lowest m >= l at which the first column of the shifted product
    // (p, q, r) makes H(m, m - 1) negligible, so that the step can start there.
    Index m = hi - 2;
    double p = 0.0, q = 0.0, r = 0.0;
    for (;; --m) {
      const double z = H(m, m), xz = x - z, yz = y - z;
      p = (xz * yz - w) / H(m + 1, m) + H(m, m + 1);
      q = H(m + 1, m + 1) - z - xz - yz;
      r = H(m + 2, m + 1);
      const double scale = std::abs(p) + std::abs(q) + std::abs(r);
      p /= scale, q /= scale, r /= scale;
      if (m == l) break;
      const double below = std::abs(H(m, m - 1)) * (std::abs(q) + std::abs(r));
      const double beside = std::abs(p) * (std::abs(H(m - 1, m - 1)) + std::abs(z) + std::abs(H(m + 1, m + 1)));
      if (below <= eps * beside) break;
    }
    for (Index i = m + 2; i <= hi; ++i) {
      H(i, i - 2) = 0.0;
      if (i != m + 2) H(i, i - 3) = 0.0;
    }
    // The double step: 3 x 3 Householder reflections chase the bulge from m down to hi, applied to
    // rows and columns of the window only.
    for (Index k = m; k <= hi - 1; ++k) {
      const bool last = k == hi - 1;  // a 2-row reflection at the bottom
      double scale = 1.0;
      if (k != m) {
        p = H(k, k - 1);
        q = H(k + 1, k - 1);
        r = last ? 0.0 : H(k + 2, k - 1);
        scale = std::abs(p) + std::abs(q) + std::abs(r);
        if (scale == 0.0) continue;
        p /= scale, q /= scale, r /= scale;
      }
      const double s = std::copysign(std::sqrt(p * p + q * q + r * r), p);
      if (k == m) {
        if (l != m) H(k, k - 1) = -H(k, k - 1);
      } else {
        H(k, k - 1) = -s * scale;
      }
      p += s;
      const double vx = p / s, vy = q / s, vz = r / s;
      q /= p, r /= p;
      for (Index j = k; j <= hi; ++j) {
        double t = H(k, j) + q * H(k + 1, j);
        if (!last) {
          t += r * H(k + 2, j);
          H(k + 2, j) -= t * vz;
        }
        H(k + 1, j) -= t * vy;
        H(k, j) -= t * vx;
      }
      for (Index i = l, top = std::min(hi, k + 3); i <= top; ++i) {
        double t = vx * H(i, k) + vy * H(i, k + 1);
        if (!last) {
          t += vz * H(i, k + 2);
          H(i, k + 2) -= t * r;
        }
        H(i, k + 1) -= t * q;
        H(i, k) -= t;
      }
    }
  }
  return true;
}

Eigen::VectorXcd eigenvalues(MatrixXd A, const char* what) {
  if (!A.allFinite()) throw std::runtime_error(std::string(what) + ": the matrix holds a NaN or an infinity");
  balance(A);
  Eigen::VectorXcd out;
  if (A.rows() > 0) {
    Eigen::HessenbergDecomposition<MatrixXd> hd(A);
    MatrixXd H = hd.matrixH();
    if (hessenberg_eigenvalues(H, out) && out.allFinite()) return out;
    throw std::runtime_error(std::string(what) + ": eigenvalues did not converge");
  }
  return out;
}

double spectral_radius(MatrixXd A, const char* what) {
  const Eigen::VectorXcd ev = eigenvalues(std::move(A), what);
  return ev.size() == 0 ? 0.0 : ev.cwiseAbs().maxCoeff();
}

}  // namespace rths::analysis
