#pragma once
// The critical delay of the multi-rate hybrid-test loop (docs/theory.md section 8), from the lifted
// (monodromy) model of the loop the firmware and the rig emulator run (lifted_loop.hpp), here
// without delay compensation and with a pure-delay actuator:
//   - the numerical substructure integrated with Gui-lambda at Delta t = N dt (the firmware's
//     GuiLambdaSubstructure: correct() with the forces measured at the block's first tick, then
//     predict() the next target);
//   - one command per control tick dt from the firmware's predictor-corrector
//     rths::control::CommandGenerator (order p), the target handed to it at block tick L;
//     no delay compensation;
//   - the actuator a pure delay tau on the linearly interpolated command trajectory (command c_n,
//     issued at t_n, is the breakpoint (t_n + dt, c_n); host_sim ServoActuator);
//   - the physical floors in continuous time (host_sim Specimen), integrated exactly.
// The loop is linear and periodic with period Delta t, so its stability is that of the one-block
// map Phi(tau): loop state at tick kN (before that tick's measurement) -> state at tick (k+1)N.
// State: integrator d, v (the acceleration is recomputed from them at the block's first tick),
// the generator's target history (the taps its weights use), the last q + 2 commands
// (tau = (q + phi) dt), the physical floors' x, v. tau_cr is the smallest tau >= 0 with
// rho(Phi(tau)) >= 1 (the infimum where rho jumps past 1, below). With N = 1, L = 0 this is
// today's single-rate loop.
//
// Exactness: Phi is the exact map of that loop (up to rounding): the generator's weights are
// measured on the firmware class itself, and the physical floors are propagated with the matrix
// exponential over each sub-interval on which the delayed command is linear (at most two per tick).
// The measured actuator rate du(t_n) is the slope of the command segment that t_n - tau falls on,
// so it only changes when t_n - tau crosses a breakpoint: Phi(tau) is continuous on each
// (q dt, (q + 1) dt) and jumps at tau = q dt (the interface force by about c u'' dt). At
// tau = q dt, q >= 1, Phi is the emulator's (ServoActuator::reference: the slope after the
// breakpoint, the limit from below). At tau = 0 it is the limit tau -> 0+; the emulator at
// exactly 0 has no later breakpoint yet and reads a zero rate, which drops the interface damper
// from the measured force (an artefact of the exact zero, not a loop one could build).
// Cost per tau: O(N n^2) to assemble and O(n^3) to solve, n = lifted_states = 2 x numerical
// floors + r x (history taps + q + 2) + 2 x physical floors; the paper model at tau_cr and
// dt = 1/2048 s: n = 18 (N = 1), 22 (N = 10, p = 3), about 5 ms for the whole tau_cr search.

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "lifted_loop.hpp"
#include "rths/model/story.hpp"

namespace rths::analysis {

// The loop's rates (MultiRateLoop), validate() and command_generator_weights() are lifted_loop.hpp's.
// The one-block map is LiftedLoop's, with no compensation and a pure-delay actuator.
using MultiRateMap = LoopMap;

// Phi(tau) for a frame as the firmware builds it (substructure_from_model.hpp): any frame whose
// numerical stories join numerical floors, with at least one interface story. Throws
// std::invalid_argument for a bad loop (validate), tau_s < 0 or not finite ("tau_s"), or a frame
// the firmware cannot run ("stories: ...").
MultiRateMap multi_rate_map(const std::vector<model::Story>& stories, const MultiRateLoop& loop, double tau_s);

// Spectral radius of Phi(tau): < 1 stable, > 1 unstable (the free response grows by this factor
// per integration step Delta t). Throws as multi_rate_map().
double multi_rate_spectral_radius(const std::vector<model::Story>& stories, const MultiRateLoop& loop, double tau_s);

struct MultiRateCriticalDelay {
  bool unstable_without_delay = false;  // rho(Phi(0)) >= 1; then tau_cr = 0 and found
  bool found = false;                   // false: stable up to searched_tau_max_s
  double searched_tau_max_s = 0.0;      // the search's limit
  double tau_cr_s = 0.0;
  // Frequency of the critical eigenvalue mu: (arg mu + 2 pi m) / Delta t. The branch m is the
  // harmonic that carries most of the eigen-solution's commands over the N ticks of a block
  // (their DFT after removing mu^(j/N)), taken in -N/2 < m <= N/2, so it is resolved up to the
  // tick's Nyquist frequency pi/dt; with N = 1 it is the principal value |arg mu| / dt.
  double omega_cr_rad_s = 0.0;
  std::complex<double> critical_eigenvalue;  // of Phi at tau_cr (|mu| = 1 to the bisection's accuracy)
  double rho_at_zero = 0.0;             // rho(Phi(0))
  int lifted_states = 0;                // size of Phi at tau_cr (at 0 when unstable without delay)
  int evaluations = 0;                  // spectral radii computed by the search
};

// Scans tau = 0, dt/8, 2 dt/8, ... up to tau_max_s and bisects the first step with rho >= 1 to
// 1e-9 s (tau_cr is the middle of the last bracket). Why dt/8: the jumps of Phi (tau = q dt) are
// grid points, so every continuous piece is sampled at 9 points; an unstable window of tau opens
// where a loop mode's phase passes a critical value, and a step of dt/8 moves the phase of any
// frequency the tick carries (below pi/dt) by less than pi/8, so a window is missed only if it
// is shorter than 1/16 of that mode's period. Cost: about 8 tau_cr/dt + 17 evaluations; a loop
// that stays stable costs 8 tau_max/dt evaluations of growing size (10 s for 0.1 s at 1/2048 s).
// Throws as multi_rate_map(), and for tau_max_s <= 0 ("tau_max_s").
MultiRateCriticalDelay multi_rate_critical_delay(const std::vector<model::Story>& stories, const MultiRateLoop& loop,
                                                 double tau_max_s = 0.1);

}  // namespace rths::analysis
