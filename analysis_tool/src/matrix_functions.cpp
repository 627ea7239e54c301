#include "matrix_functions.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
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

double spectral_radius(MatrixXd A, const char* what) {
  balance(A);
  Eigen::EigenSolver<MatrixXd> es(A, false);
  if (es.info() != Eigen::Success) throw std::runtime_error(std::string(what) + ": eigenvalues did not converge");
  return es.eigenvalues().cwiseAbs().maxCoeff();
}


}  // namespace rths::analysis
