#pragma once
// The hybrid-test loop as the rig runs it, lifted over one integration step: the exact map
// Phi(tau) of the loop state from one block's first tick (before its measurement) to the next
// (docs/theory.md section 8 and "The rig loop"). The multi-rate analysis (multi_rate.hpp) and the
// rig-loop analysis (rig_loop.hpp) are searches on this one map. What it models, tick by tick:
//   - measure: the actuators' positions u and rates du, and the interface forces f of the specimen;
//   - the numerical substructure, Gui-lambda at Delta t = N dt (the firmware's substructure:
//     correct() with the forces measured at the block's first tick, then predict());
//   - the reference for the tick: the target at N = 1, else rths::control::CommandGenerator's
//     command (order p, the target handed to it at block tick L), by the weights measured on it;
//   - delay compensation, the firmware's DelayCompensator: the command sent is
//     sum_j w_j ref_{n-j}, w = rths::control::extrapolation_weights(order, tau_c / dt);
//     adaptive compensation is analysed converged, tau_c = tau;
//   - the actuator: the command trajectory (breakpoint (t_n + dt, c_n), linear between them,
//     host_sim ServoActuator), late by the pure delay tau, through model::Actuator dynamics;
//   - the physical floors in continuous time (host_sim Specimen).
// The actuator's dynamics and the physical floors are integrated exactly (matrix exponential) on
// each sub-interval on which the delayed reference is linear, at most two per tick.
// State, in this order: integrator d, v; the generator's target history; the compensator's
// earlier references; the last q + 2 commands (tau = (q + phi) dt); the continuous part w (the
// physical floors' x, v, then the actuators' dynamic states).

#include <Eigen/Dense>
#include <array>
#include <complex>
#include <vector>

#include "lifted_frame.hpp"
#include "rths/control/delay_compensation.hpp"
#include "rths/model/actuator.hpp"
#include "rths/model/compensation.hpp"
#include "rths/model/story.hpp"

namespace rths::analysis {

struct MultiRateLoop {
  int substeps = 1;               // N >= 1 control ticks per integration step: Delta t = N tick_s
  int command_order = 3;          // p in 1..3, the CommandGenerator's order (no effect when N = 1)
  int target_latency_ticks = 0;   // L in 0..N-1: the target reaches the generator at block tick L
  double tick_s = 1.0 / 2048;     // dt > 0, the control tick
  double lambda = 4.0;            // Gui-lambda parameter > 0 (4: CR)
};

// Throws std::invalid_argument naming the bad field ("substeps", "command_order",
// "target_latency_ticks", "tick_s", "lambda").
void validate(const MultiRateLoop& loop);

// The generator's command weights, measured on rths::control::CommandGenerator<1, double> with
// a full history: row j (block tick j = 0..N-1, the command reached at s = (j + 1)/N) gives the
// command as sum_i W(j, i) d_{b-i} (i = 0..3, the targets the block starts from, newest first)
// + W(j, 4) d_{b+1} (the target set at tick L). Throws as validate().
Eigen::MatrixXd command_generator_weights(const MultiRateLoop& loop);

// The controller's delay compensation, as configured (control::compensation_of). Adaptive: the
// estimator has converged to what it reads, tau_c = tau + the actuator's low-frequency lag
// (model::low_frequency_lag_s).
using LoopCompensation = model::Compensation;

// Throws std::invalid_argument naming the bad field ("compensation order", "compensated delay").
void validate(const LoopCompensation& c);

struct RigLoop {
  MultiRateLoop rates;
  LoopCompensation compensation;
  model::Actuator actuator;
};

// The one-block map and its state layout (row offsets and sizes).
struct LoopMap {
  Eigen::MatrixXd phi;
  int numerical_dofs = 0, interfaces = 0, physical_floors = 0;
  int history_taps = 0;      // generator targets kept (each `interfaces` long)
  int compensator_taps = 0;  // earlier references the compensator keeps (its order)
  int command_taps = 0;      // q + 2 commands kept, newest first
  int actuator_states = 0;   // per interface: 0 none, 1 first order, 3 third order
  int history_offset() const { return 2 * numerical_dofs; }
  int compensator_offset() const { return history_offset() + history_taps * interfaces; }
  int command_offset() const { return compensator_offset() + compensator_taps * interfaces; }
  int physical_offset() const { return command_offset() + command_taps * interfaces; }
  int actuator_offset() const { return physical_offset() + 2 * physical_floors; }
  int states() const { return static_cast<int>(phi.rows()); }
};

// The loop at one actuator delay tau: everything the block map needs, built once (O(n^3) for the
// matrix exponentials). Throws std::invalid_argument for a bad loop, compensation or actuator
// (naming the field), tau < 0 or not finite ("tau_s"), or a frame no rig can run ("stories: ...").
class LiftedLoop {
 public:
  LiftedLoop(const std::vector<model::Story>& stories, const RigLoop& loop, double tau_s);

  LoopMap map() const;
  // Spectral radius of the map: < 1 stable; the free response grows by it per integration step.
  double spectral_radius() const;
  // The dominant eigenvalue mu and its frequency (arg mu + 2 pi m) / Delta t: the branch m is the
  // harmonic carrying most of the eigen-solution's commands over the block's N ticks, taken in
  // -N/2 < m <= N/2 (resolved up to the tick's Nyquist frequency); at N = 1, |arg mu| / dt.
  struct Mode {
    std::complex<double> eigenvalue;
    double omega_rad_s = 0.0;
    int states = 0;
  };
  Mode dominant_mode() const;

 private:
  struct Piece {  // the continuous part over h with the reference r0 + t g
    Eigen::MatrixXd ww, wr, wg;
  };
  // The continuous part: w' = A w + Br r + Bg g; u = Cu w + Du r; du = Cd w + Dd r + Gd g.
  struct Continuous {
    int size = 0;
    Eigen::MatrixXd A, Br, Bg, Cu, Du, Cd, Dd, Gd, Fw;  // Fw: the forces' rows over w (Fz on x, v)
  };
  Piece piece(double h) const;
  Eigen::MatrixXd propagate(const Eigen::MatrixXd& S, std::vector<Eigen::MatrixXd>* commands = nullptr) const;
  int states() const;

  LiftedFrame frame_;
  RigLoop loop_;
  Continuous cont_;
  Eigen::MatrixXd weights_;  // N x 5 (command_generator_weights)
  std::array<double, control::kMaxExtrapolationOrder + 1> comp_{};  // compensator weights
  int history_ = 0, comp_taps_ = 0, act_states_ = 0;
  int q_ = 0;  // tau = (q + phi) dt
  double phi_ = 0.0;
  Piece first_, second_;  // [t_n, t_n + phi dt] and [t_n + phi dt, t_{n+1}]
};

}  // namespace rths::analysis
