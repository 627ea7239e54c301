#pragma once
// Models made by the tool rather than read from a file: the 2-DOF split of the parametric
// studies and uniform M-storey frames for the scaling benchmark.

#include "model_file.hpp"

namespace rths::analysis {

struct TwoDofSplit {
  double omega_n_rad_s = 2.0 * 3.14159265358979323846 * 5.0;  // numerical story, sqrt(k_N / m_N)
  double frequency_ratio = 1.0;                               // A = w_P / w_N
  double mass_ratio = 1.0;                                    // m_P / m_N
  double zeta = 0.044;
  double mass_n_kg = 1.0;                                     // cancels out of tau_cr
  double lambda = 4.0;
  double dt_s = 1.0 / 2048.0;
};

// A numerical lower story (mass m_N, frequency w_N) under a physical upper story
// (m_P = mass_ratio m_N, w_P = A w_N), equal damping ratios.
FrameModel make_two_dof(const TwoDofSplit& p);

// M identical stories (mass, story frequency, damping ratio); the top `physical_top` stories are
// physical, the rest numerical: one interface story, as when the upper part is tested.
FrameModel make_uniform_frame(int stories, int physical_top = 1, double mass_kg = 1.0e4, double story_hz = 5.0,
                              double zeta = 0.05, double dt_s = 1.0 / 2048.0);

}  // namespace rths::analysis
