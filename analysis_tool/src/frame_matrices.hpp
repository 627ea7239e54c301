#pragma once
// Mass, damping and stiffness matrices of a partitioned shear frame, split into the part the
// numerical floors feel at once and the part that reaches them through the actuator delay.
//
//   M x'' + C1 x' + K1 x + C2 x'(t - tau) + K2 x(t - tau) = -M r xg''
//
// K2 = S K_P, C2 = S C_P: the physical stories' matrices seen by the numerical floors
// (S = diag(1 on numerical floors)); K1 = K - K2, C1 = C - C2. The delayed part has low rank:
// one column per "interface story" (a physical story with a numerical floor at an end), so
// K2 = U Kr and C2 = U Cr with U (M x r) and Kr, Cr (r x M). The solvers work with that factor.

#include <Eigen/Dense>
#include <vector>

#include "rths/model/story.hpp"

namespace rths::analysis {

struct FrameMatrices {
  Eigen::MatrixXd M, C, K;  // whole frame (M x M)
  Eigen::MatrixXd C1, K1;   // undelayed part
  Eigen::MatrixXd C2, K2;   // delayed part
  Eigen::MatrixXd U;        // M x r: where each interface story's force enters the numerical floors
  Eigen::MatrixXd Kr, Cr;   // r x M: each interface story's drift and drift rate, scaled by k and c
  std::vector<int> interface_stories;  // 0-based story index of each column of U

  int dofs() const { return static_cast<int>(M.rows()); }
  int interfaces() const { return static_cast<int>(U.cols()); }
};

// Throws std::invalid_argument ("stories: " + model::describe) for a partition no rig can run
// (rths/model/partition.hpp): every analysis method assembles its frame here or checks it so.
void require_runnable(const std::vector<model::Story>& stories);

// Precondition: stories non-empty with positive mass (the model reader guarantees it).
// Throws as require_runnable(). Cost: O(M^2) memory (dense), O(M) work per story.
FrameMatrices assemble_frame(const std::vector<model::Story>& stories);

// Undamped natural frequencies of the whole frame [rad/s], ascending.
Eigen::VectorXd natural_frequencies(const FrameMatrices& f);

}  // namespace rths::analysis
