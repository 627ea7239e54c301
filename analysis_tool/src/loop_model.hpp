#pragma once
// The characteristic matrix of the delayed loop, in one form for both domains:
//
//   T(sigma, h) = P(sigma) + h U R(sigma),   P = P0 + P1 sigma + P2 sigma^2,   R = R0 + R1 sigma
//
// where h is the delay operator (e^{-s tau}, a Pade form, z^{-tau/dt}, ...).
//   continuous (sigma = s):  P = M s^2 + C1 s + K1,  U R = C2 s + K2
//   discrete (sigma = z, Gui-lambda step dt):
//     P = Mt (z-1)^2 + dt C1 (z-1) + dt^2 K1 z,  U R = dt C2 (z-1) + dt^2 K2 z,
//     Mt = M + (dt/2) C + (dt^2/lambda) K
//   (derived in docs/theory.md from v+ = v + dt a a, d+ = d + dt v + dt^2 a a, with a = alpha).
// The closed-loop poles are the roots of det T; with G(sigma) = R P^{-1} U (r x r),
// det T = det P det(I + h G), so a root on the boundary needs an eigenvalue of G of modulus 1.

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "delay_model.hpp"
#include "frame_matrices.hpp"

namespace rths::analysis {

struct LoopModel {
  Domain domain = Domain::continuous;
  double dt_s = 0.0;      // discrete only
  double lambda = 4.0;    // discrete only
  Eigen::MatrixXd P0, P1, P2;  // M x M
  Eigen::MatrixXd R0, R1;      // r x M
  Eigen::MatrixXd U;           // M x r

  int dofs() const { return static_cast<int>(P0.rows()); }
  int interfaces() const { return static_cast<int>(U.cols()); }
};

LoopModel continuous_loop(const FrameMatrices& f);
// Preconditions: dt_s > 0, lambda > 0.
LoopModel discrete_loop(const FrameMatrices& f, double dt_s, double lambda);

using cd = std::complex<double>;

// P(sigma), R(sigma), and the open-loop interface transfer G(sigma) = R P^{-1} U.
Eigen::MatrixXcd eval_P(const LoopModel& L, cd sigma);
Eigen::MatrixXcd eval_R(const LoopModel& L, cd sigma);
Eigen::MatrixXcd interface_transfer(const LoopModel& L, cd sigma);

// The boundary point for a frequency: j w or e^{j w dt}.
cd boundary_point(const LoopModel& L, double omega);

// Closed-loop poles of the undelayed loop (h = 1): roots of det(P + U R).
std::vector<cd> undelayed_poles(const LoopModel& L);

// Closed-loop poles for a delay whose operator is rational in sigma (Pade forms, or an
// integer number of samples for discrete-exact). Throws std::invalid_argument otherwise.
std::vector<cd> closed_loop_poles(const LoopModel& L, const DelayModel& d, double tau);

// A point where the loop touches the boundary for some delay: an eigenvalue mu of G(boundary)
// with |mu| = 1, hence h = -1/mu.
struct BoundaryCrossing {
  double omega = 0.0;   // rad/s, > 0
  cd sigma;             // j w or e^{j w dt}
  cd mu;                // eigenvalue of G with |mu| = 1
  double phase = 0.0;   // phi in [0, 2 pi) with h = e^{-j phi}
};

// Every boundary crossing of the loop with 0 < w (< pi/dt for discrete), ascending in w.
// Method: w is an eigenvalue of the 2 r M quadratic eigenproblem that expresses
// det(I - G(sigma) (x) G(sigma~)) = 0 with sigma~ = -s or 1/z (so that mu conj(mu) = 1), each
// candidate then refined by Newton on log|mu(w)| and checked. Cost: one (4 r M)^3 eigensolve.
std::vector<BoundaryCrossing> boundary_crossings(const LoopModel& L);

}  // namespace rths::analysis
