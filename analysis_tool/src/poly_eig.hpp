#pragma once
// Eigenvalues of a real matrix polynomial L(x) = L0 + L1 x + ... + Ld x^d (each n x n), by
// companion linearisation. Used for every closed-loop pole set and for the crossing
// eigenproblems; no determinant polynomial is ever expanded.
//
// Cost: one dense (d n) x (d n) real eigenvalue problem, O((d n)^3). When Ld is well conditioned
// the companion matrix is formed with Ld^{-1} (standard Hessenberg-QR, ~2.5x faster than QZ);
// otherwise the pencil is solved with QZ and infinite eigenvalues are dropped.

#include <Eigen/Dense>
#include <complex>
#include <vector>

namespace rths::analysis {

// coeffs[k] multiplies x^k; all the same square size; coeffs.size() >= 2.
// Returns the finite eigenvalues (up to d n of them).
std::vector<std::complex<double>> polynomial_eigenvalues(const std::vector<Eigen::MatrixXd>& coeffs);

// Kronecker product A (x) B.
Eigen::MatrixXd kron(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

}  // namespace rths::analysis
