#include "frame_matrices.hpp"

#include <Eigen/Eigenvalues>
#include <stdexcept>
#include <string>

#include "rths/model/partition.hpp"

namespace rths::analysis {

void require_runnable(const std::vector<model::Story>& stories) {
  const model::PartitionCheck c = model::check_partition(stories.data(), stories.size());
  if (c.ok()) return;
  char why[320];
  throw std::invalid_argument(std::string("stories: ") + model::describe(c, why, sizeof why));
}

FrameMatrices assemble_frame(const std::vector<model::Story>& stories) {
  require_runnable(stories);
  const int n = static_cast<int>(stories.size());
  FrameMatrices f;
  f.M = Eigen::MatrixXd::Zero(n, n);
  f.C = Eigen::MatrixXd::Zero(n, n);
  f.K = Eigen::MatrixXd::Zero(n, n);
  f.C2 = Eigen::MatrixXd::Zero(n, n);
  f.K2 = Eigen::MatrixXd::Zero(n, n);

  auto numerical_floor = [&](int floor) {  // floor 0 is the ground: neither side
    return model::numerical_floor(stories.data(), stories.size(), static_cast<std::size_t>(floor));
  };

  std::vector<Eigen::VectorXd> u_cols, drift_rows;
  std::vector<double> k_int, c_int;
  for (int i = 0; i < n; ++i) {
    const model::Story& s = stories[static_cast<std::size_t>(i)];
    f.M(i, i) = s.mass_kg;
    // Incidence of story i (0-based): +1 on the floor it carries (i), -1 on the floor below (i-1).
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e(i) = 1.0;
    if (i > 0) e(i - 1) = -1.0;
    f.K += s.stiffness_N_per_m * e * e.transpose();
    f.C += s.damping_Ns_per_m * e * e.transpose();
    if (s.force_from != model::Substructure::physical) continue;

    Eigen::VectorXd se = Eigen::VectorXd::Zero(n);  // S e: the numerical floors it acts on
    if (numerical_floor(i + 1)) se(i) = e(i);
    if (i > 0 && numerical_floor(i)) se(i - 1) = e(i - 1);
    if (se.isZero()) continue;  // acts on physical floors only: no delay in this model
    f.K2 += s.stiffness_N_per_m * se * e.transpose();
    f.C2 += s.damping_Ns_per_m * se * e.transpose();
    u_cols.push_back(se);
    drift_rows.push_back(e);
    k_int.push_back(s.stiffness_N_per_m);
    c_int.push_back(s.damping_Ns_per_m);
    f.interface_stories.push_back(i);
  }
  f.K1 = f.K - f.K2;
  f.C1 = f.C - f.C2;

  const int r = static_cast<int>(u_cols.size());
  f.U.resize(n, r);
  f.Kr.resize(r, n);
  f.Cr.resize(r, n);
  for (int j = 0; j < r; ++j) {
    f.U.col(j) = u_cols[static_cast<std::size_t>(j)];
    f.Kr.row(j) = k_int[static_cast<std::size_t>(j)] * drift_rows[static_cast<std::size_t>(j)].transpose();
    f.Cr.row(j) = c_int[static_cast<std::size_t>(j)] * drift_rows[static_cast<std::size_t>(j)].transpose();
  }
  return f;
}

Eigen::VectorXd natural_frequencies(const FrameMatrices& f) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(f.K, f.M, Eigen::EigenvaluesOnly);
  return es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace rths::analysis
