#pragma once
// Small dense matrix functions for the lifted loop maps: the exponential, a balancing similarity
// and the spectral radius. The maps mix metres, m/s and 1/dt-scaled differences, so eigenvalues
// are taken of the balanced matrix.

#include <Eigen/Dense>

namespace rths::analysis {

// e^A by scaling and squaring with a Taylor series (to 1e-20 relative). Cost: O(n^3 log ||A||).
Eigen::MatrixXd expm(const Eigen::MatrixXd& A);

// Diagonal similarity by powers of 2 that evens out row and column norms (Parlett-Reinsch):
// A <- D^-1 A D; returns D. Cost: O(n^2) per sweep, at most 100 sweeps.
Eigen::VectorXd balance(Eigen::MatrixXd& A);

// max |eigenvalue| of the balanced matrix. Throws std::runtime_error naming `what` if the
// eigenvalues do not converge. Cost: O(n^3).
double spectral_radius(Eigen::MatrixXd A, const char* what);

}  // namespace rths::analysis
