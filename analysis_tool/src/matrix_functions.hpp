#pragma once
// Small dense matrix functions for the lifted loop maps: the exponential, a balancing similarity,
// the eigenvalues and the spectral radius. The maps mix metres, m/s and 1/dt-scaled differences,
// so eigenvalues are taken of the balanced matrix.

#include <Eigen/Dense>

namespace rths::analysis {

// e^A by scaling and squaring with a Taylor series (to 1e-20 relative). Cost: O(n^3 log ||A||).
Eigen::MatrixXd expm(const Eigen::MatrixXd& A);

// Diagonal similarity by powers of 2 that evens out row and column norms (Parlett-Reinsch):
// A <- D^-1 A D; returns D. Cost: O(n^2) per sweep, at most 100 sweeps.
Eigen::VectorXd balance(Eigen::MatrixXd& A);

// The eigenvalues of an upper Hessenberg matrix H (overwritten; the entries below the
// subdiagonal are ignored) by the Francis double-shift QR iteration with deflation. Only the
// active window of H is updated: no Schur form and no vectors, about half the work of
// Eigen::RealSchur, which keeps the whole quasi-triangular factor. False when it does not
// converge within 60 n double steps. Precondition: H finite. Order: as they deflate.
bool hessenberg_eigenvalues(Eigen::MatrixXd& H, Eigen::VectorXcd& eigenvalues);

// The eigenvalues of the balanced A (Hessenberg reduction, then hessenberg_eigenvalues). Throws
// std::runtime_error naming `what` if A is not finite or they do not converge. Cost: O(n^3).
Eigen::VectorXcd eigenvalues(Eigen::MatrixXd A, const char* what);

// max |eigenvalue| of the balanced matrix, by eigenvalues(). Throws as eigenvalues(). Cost: O(n^3).
double spectral_radius(Eigen::MatrixXd A, const char* what);

}  // namespace rths::analysis
