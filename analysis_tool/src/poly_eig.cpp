#include "poly_eig.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace rths::analysis {

Eigen::MatrixXd kron(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd out(a.rows() * b.rows(), a.cols() * b.cols());
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      out.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) = a(i, j) * b;
  return out;
}

std::vector<std::complex<double>> polynomial_eigenvalues(const std::vector<Eigen::MatrixXd>& coeffs) {
  const int d = static_cast<int>(coeffs.size()) - 1;
  const Eigen::Index n = coeffs.front().rows();
  std::vector<std::complex<double>> out;
  if (d < 1 || n == 0) return out;

  // Scale the variable, x = gamma y, so that the end coefficients have equal norm: this keeps
  // the companion matrix balanced when stiffness and mass differ by orders of magnitude.
  const double n0 = coeffs.front().norm();
  const double nd = coeffs.back().norm();
  const double gamma = (n0 > 0.0 && nd > 0.0) ? std::pow(n0 / nd, 1.0 / d) : 1.0;
  std::vector<Eigen::MatrixXd> c(coeffs.size());
  double g = 1.0;
  for (int k = 0; k <= d; ++k, g *= gamma) c[static_cast<std::size_t>(k)] = coeffs[static_cast<std::size_t>(k)] * g;

  const Eigen::Index N = d * n;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(c.back());
  const bool leading_ok = lu.rcond() > 1e-11;

  if (leading_ok) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
    for (int k = 0; k + 1 < d; ++k) A.block(k * n, (k + 1) * n, n, n).setIdentity();
    for (int k = 0; k < d; ++k) A.block((d - 1) * n, k * n, n, n) = -lu.solve(c[static_cast<std::size_t>(k)]);
    Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
    if (es.info() == Eigen::Success) {
      out.reserve(static_cast<std::size_t>(N));
      for (Eigen::Index i = 0; i < N; ++i) out.push_back(gamma * es.eigenvalues()(i));
      return out;
    }
  }

  // Pencil A - x B with B = diag(I, ..., I, Ld): handles a singular leading coefficient.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N), B = Eigen::MatrixXd::Identity(N, N);
  for (int k = 0; k + 1 < d; ++k) A.block(k * n, (k + 1) * n, n, n).setIdentity();
  for (int k = 0; k < d; ++k) A.block((d - 1) * n, k * n, n, n) = -c[static_cast<std::size_t>(k)];
  B.block((d - 1) * n, (d - 1) * n, n, n) = c.back();
  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges(A, B, false);
  const double scale = std::max(1.0, B.norm());
  for (Eigen::Index i = 0; i < N; ++i) {
    const std::complex<double> alpha = ges.alphas()(i);
    const double beta = ges.betas()(i);
    if (std::abs(beta) <= 1e-13 * scale * std::max(1.0, std::abs(alpha))) continue;  // infinite
    out.push_back(gamma * alpha / beta);
  }
  return out;
}

}  // namespace rths::analysis
