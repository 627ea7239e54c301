#pragma once
// The rig-loop method: the set of actual actuator delays tau_a for which the loop the rig runs is
// stable (docs/theory.md "The rig loop"). The loop is LiftedLoop's (lifted_loop.hpp): the
// firmware's integrator, command generator and delay compensation, the command trajectory, the
// actuator's dynamics and pure delay, the specimen in continuous time. Unlike tau_cr this set need
// not be one interval: over-compensation can make small delays unstable, and a heavy damper read
// through a piecewise-linear trajectory has narrow unstable windows (docs/theory.md).

#include <string>
#include <vector>

#include "lifted_loop.hpp"
#include "rths/limit/limit_artifact.hpp"
#include "rths/model/story.hpp"

namespace rths::analysis {

inline constexpr const char* kRigLoopMethod = limit::method_name(limit::Method::rig_loop);

struct DelayEdge {
  double tau_s = 0.0;        // where rho(Phi) crosses 1 (to 1e-9 s)
  double omega_rad_s = 0.0;  // frequency of the dominant mode on the edge's unstable side
  bool destabilising = true; // stable below, unstable above (false: unstable below, stable above)
};

struct StableDelaySet {
  // Stable intervals [lo, hi] of tau_a in seconds, ascending. lo = 0 when stable from no delay;
  // hi = searched_tau_max_s when still stable at the search's limit (then no edge there).
  std::vector<std::pair<double, double>> intervals;
  std::vector<DelayEdge> edges;  // every crossing found, ascending
  double searched_tau_max_s = 0.0;
  double rho_at_zero = 0.0;  // spectral radius of the map at tau_a = 0
  int evaluations = 0;       // maps solved
  // The first interval's upper edge when it starts at 0 (the rig-loop tau_cr); 0 when unstable at 0.
  double tau_cr_s() const;
};

// Scans tau_a = 0, dt/8, 2 dt/8, ... up to tau_max_s (the jumps of Phi at tau_a = q dt are grid
// points, and a step of dt/8 moves the phase of any frequency the tick carries by less than pi/8:
// multi_rate.hpp) and bisects every change of stability to 1e-9 s. A window of either kind shorter
// than 1/16 of its mode's period between two grid points is missed.
// Cost: 8 tau_max / dt maps of growing size (2 numerical floors + r (taps + q + 2) + continuous
// states). Throws as LiftedLoop(), and std::invalid_argument for tau_max_s <= 0 ("tau_max_s").
StableDelaySet rig_loop_stable_delays(const std::vector<model::Story>& stories, const RigLoop& loop, double tau_max_s);

// At a given actual delay tau_a, the compensated delays tau_c that keep the loop stable: the
// interval of tau_c around the configured one (polynomial) or around what the estimator converges
// to (adaptive: tau_a plus the actuator's lag, model::low_frequency_lag_s; tau_c less that is the
// delay estimate's error). `stable` is false, and lo = hi = that centre, when
// the loop is unstable there.
struct CompensatedDelayBand {
  double tau_a_s = 0.0;
  double centre_s = 0.0;  // the tau_c the band is taken around
  bool stable = false;
  double lo_s = 0.0, hi_s = 0.0;  // stable tau_c in [lo, hi]
  bool lo_edge_found = false, hi_edge_found = false;  // false: stable to 0, or to tau_c_max_s
  DelayEdge lo_edge, hi_edge;     // tau_s here is the tau_c of the edge; destabilising: leaving the band
  double tau_c_max_s = 0.0;       // the search's upper limit (at least the centre)
};

// Scans tau_c from the centre down to 0 and up to tau_c_max_s in steps of dt/8 at tau_a and bisects
// the first change each way to 1e-9 s. Precondition: loop.compensation is polynomial or adaptive
// (its order is used; adaptive's centre is tau_a). Throws as LiftedLoop(), and std::invalid_argument
// for compensation none ("compensation"). Cost: up to 8 (tau_c_max / dt) maps of one size.
CompensatedDelayBand stable_compensated_delays(const std::vector<model::Story>& stories, const RigLoop& loop, double tau_a_s,
                                               double tau_c_max_s);

// "none", "poly:N", "adaptive" (the --compensation spelling).
std::string compensation_name(const LoopCompensation& c);

}  // namespace rths::analysis
