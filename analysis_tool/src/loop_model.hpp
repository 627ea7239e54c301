#pragma once
// The characteristic matrix of the delayed loop, in one form for both domains:
//
//   T(x, h) = P(x) + h U R(x),   P = P0 + P1 x + P2 x^2,   R = R0 + R1 x
//
// where h is the delay operator (e^{-s tau}, a Pade form, z^{-tau/dt}, ...) and x is the loop's
// local variable: x = s (continuous), or the delta operator x = (z - 1)/dt (discrete).
//   continuous:  P = M x^2 + C1 x + K1,  U R = C2 x + K2
//   discrete (Gui-lambda step dt), from the z form (derived in docs/theory.md from
//   v+ = v + dt a a, d+ = d + dt v + dt^2 a a, with a = alpha)
//     P(z) = Mt (z-1)^2 + dt C1 (z-1) + dt^2 K1 z,  U R(z) = dt C2 (z-1) + dt^2 K2 z,
//     Mt = M + (dt/2) C + (dt^2/lambda) K,
//   divided by dt^2:  P = Mt x^2 + (C1 + dt K1) x + K1,  U R = (C2 + dt K2) x + K2.
// Why x and not z: the z coefficients are O(M) and cancel to O(dt^2 K) near z = 1, so every
// digit of P is gone once w dt is below ~1e-4 (a 0.1 Hz mode at 2 kHz). In x they are the
// continuous loop's plus O(dt) terms, and z = 1 + dt x is formed only where a z is reported.
// The closed-loop poles are the roots of det T; with G(x) = R P^{-1} U (r x r),
// det T = det P det(I + h G), so a root on the boundary needs an eigenvalue of G of modulus 1.
//
// The public functions take and return sigma = s or z; the local variable is internal.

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
  Eigen::MatrixXd P0, P1, P2;  // M x M, in the local variable x
  Eigen::MatrixXd R0, R1;      // r x M, in the local variable x
  Eigen::MatrixXd U;           // M x r

  int dofs() const { return static_cast<int>(P0.rows()); }
  int interfaces() const { return static_cast<int>(U.cols()); }
};

LoopModel continuous_loop(const FrameMatrices& f);
// Preconditions: dt_s > 0, lambda > 0.
LoopModel discrete_loop(const FrameMatrices& f, double dt_s, double lambda);

using cd = std::complex<double>;

// The local variable of a pole sigma (s, or (z - 1)/dt), and back.
cd to_local(const LoopModel& L, cd sigma);
cd from_local(const LoopModel& L, cd x);

// P(sigma), R(sigma) (for a discrete loop the z form, dt^2 times the local one), and the
// open-loop interface transfer G(sigma) = R P^{-1} U (the same in both scalings).
Eigen::MatrixXcd eval_P(const LoopModel& L, cd sigma);
Eigen::MatrixXcd eval_R(const LoopModel& L, cd sigma);
Eigen::MatrixXcd interface_transfer(const LoopModel& L, cd sigma);

// The boundary point for a frequency: j w or e^{j w dt}.
cd boundary_point(const LoopModel& L, double omega);

// The boundary point in the local variable: j w, or (e^{j w dt} - 1)/dt formed without
// cancellation.
cd local_boundary_point(const LoopModel& L, double omega);
Eigen::MatrixXcd local_interface_transfer(const LoopModel& L, cd x);

// Signed distance of a local pole from the boundary, in 1/s: Re x, or (|1 + dt x|^2 - 1)/(2 dt)
// = Re x + dt |x|^2 / 2 (the same sign as |z| - 1). Stable poles have it < 0.
double boundary_distance(const LoopModel& L, cd x);

// Closed-loop poles of the undelayed loop (h = 1): roots of det(P + U R), as sigma and in x.
std::vector<cd> undelayed_poles(const LoopModel& L);
std::vector<cd> undelayed_local_poles(const LoopModel& L);
// True when every undelayed pole is strictly inside the boundary.
bool undelayed_stable(const LoopModel& L);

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
