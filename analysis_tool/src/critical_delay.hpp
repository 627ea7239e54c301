#pragma once
// The critical time delay of one method: the smallest actuator delay at which a closed-loop
// pole reaches the stability boundary, with the frequency there, the inherent mode that pole
// belongs to and the direction it crosses in.

#include <complex>
#include <optional>
#include <functional>
#include <string>
#include <vector>

#include "delay_model.hpp"
#include "frame_matrices.hpp"
#include "loop_model.hpp"

namespace rths::analysis {

enum class CrossingDirection { destabilising, stabilising, tangent };
const char* to_string(CrossingDirection d);

struct DelayCrossing {
  double tau_s = 0.0;
  double omega_rad_s = 0.0;
  std::complex<double> sigma;   // the boundary pole (j w or e^{j w dt})
  CrossingDirection direction = CrossingDirection::tangent;
  double rate = 0.0;            // d Re(s)/d tau [1/s^2] or d|z|/d tau [1/s]
};

inline constexpr std::size_t kReportedCrossings = 8;

struct CriticalDelayResult {
  DelayModel method;
  double lambda = 4.0;                 // discrete methods
  bool unstable_without_delay = false; // then tau_cr = 0
  bool found = false;                  // false: no crossing for any delay up to tau_max
  double searched_tau_max_s = 0.0;     // that limit (CriticalDelayOptions::tau_max_s)
  std::string reason;                  // why tau_cr is not positive (no_crossing_reason), or empty
  double tau_cr_s = 0.0;
  double omega_cr_rad_s = 0.0;
  int critical_mode = 0;               // 1-based inherent mode (by natural frequency); 0 = a pole
                                       // the delay itself creates (it starts at infinity)
  double critical_mode_hz = 0.0;       // that mode's undelayed natural frequency
  CrossingDirection direction = CrossingDirection::tangent;
  double rate = 0.0;
  std::vector<DelayCrossing> crossings;  // the first kReportedCrossings crossings, ascending in tau
};

// Why a result has no positive tau_cr, for tables and JSON: "unstable without delay" (tau_cr = 0),
// or "stable for every delay up to 1 s (the searched limit)"; empty when a crossing was found.
// Shared by the single-rate methods and the multi-rate loop. A Pade method whose loop does cross
// the boundary, at a phase w tau beyond the n pi that Pade-n can represent, says that instead
// (CriticalDelayResult::reason): its "none" is a limit of the approximation, not stability.
std::string no_crossing_reason(bool found, bool unstable_without_delay, double searched_tau_max_s);

// The range the crossing search is verified for (the property test PropertyDiscreteTauCr, on
// random 2-6 storey frames): a frame outside it is refused, not answered.
//   story masses within a ratio of kMaxMassRatio (beyond 1e10 the continuous eigenproblem loses
//     the delay pole of a light numerical floor: tau_cr ~ 1e-10 s reported as none);
//   for the discrete methods, kMinOmegaDt <= w1 dt (w1 the frame's lowest natural frequency)
//     and dt within kTimeStepRange (value_range.hpp).
inline constexpr double kMaxMassRatio = 1e10;
inline constexpr double kMinOmegaDt = 1e-6;
// Empty when the frame and the methods' dt are in range; else the reason, naming the value.
std::string verified_range_error(const FrameMatrices& f, const std::vector<DelayModel>& methods);

struct CriticalDelayOptions {
  double tau_max_s = 1.0;      // crossings beyond this are not listed (tau_cr is searched to it)
  bool trace_mode = true;      // continuation to tau = 0 to name the critical inherent mode
  // critical_delays: called before each method with the fraction done and the method's name.
  std::function<void(double, const std::string&)> progress;
};

CriticalDelayResult critical_delay(const FrameMatrices& f, const DelayModel& method, double lambda,
                                   const CriticalDelayOptions& opt = {});

// d tau_cr / d q at q = 1, for a frame that depends on a parameter q (frame_at(q); frame_at(1) is
// the one `nominal` was computed for, e.g. a story's stiffness times q: then this is
// d tau_cr / d log p). From the crossing condition, not by solving again: the root x(tau, q) of
// 1 + h(x, tau) mu(x; q) = 0 stays on the boundary g(x) = 0, so
//   d tau / d q = -Re(c x_q) / Re(c x_tau),   x_q = -h mu_q / (h_x mu + h mu_x),
// c = dg/dx (1 continuous, 1 + dt conj(x) discrete), mu the interface transfer's eigenvalue at the
// crossing. mu_q and mu_x are central differences of mu at the fixed crossing point (the loop's
// matrices at q = 1 +- 1e-6). Empty without a crossing or at a tangent one. Cost: three loop
// builds and a few r x r eigen-solves.
std::optional<double> tau_cr_sensitivity(const std::function<FrameMatrices(double)>& frame_at, const DelayModel& method,
                                         double lambda, const CriticalDelayResult& nominal);

// Several methods on one frame. Throws std::invalid_argument with verified_range_error() for a
// frame or dt outside the verified range. Methods that share a loop (same domain and dt) share its boundary
// crossings, which are most of the cost: the four methods cost two eigen-solves, not four.
std::vector<CriticalDelayResult> critical_delays(const FrameMatrices& f, const std::vector<DelayModel>& methods,
                                                 double lambda, const CriticalDelayOptions& opt = {});

// Continuation of one closed-loop root in tau (Newton on det T with the trace formula).
// Returns the root at tau_to, or nothing if the path left the finite plane or Newton failed.
std::optional<std::complex<double>> continue_root(const LoopModel& L, const DelayModel& d,
                                                  std::complex<double> sigma, double tau_from,
                                                  double tau_to);
// The scale of the pole positions in the local variable: the largest undelayed local pole's
// magnitude (an eigen-solve of the undelayed loop).
double pole_scale(const LoopModel& L);
// continue_root() with that scale given: the one above finds it with an eigen-solve of its own
// per call, which a caller continuing many roots of one loop does once.
std::optional<std::complex<double>> continue_root(const LoopModel& L, const DelayModel& d,
                                                  std::complex<double> sigma, double tau_from,
                                                  double tau_to, double pole_scale);

// Sensitivity of a simple root sigma of det T(sigma, tau): d sigma / d tau.
std::complex<double> root_sensitivity(const LoopModel& L, const DelayModel& d, std::complex<double> sigma,
                                      double tau);

// Index (1-based) of the inherent mode whose undelayed pole is nearest sigma, with its frequency;
// 0 when no undelayed pole is near.
int inherent_mode_of(const LoopModel& L, std::complex<double> sigma, double* mode_hz = nullptr);

// Undelayed poles of the inherent modes, one per mode (upper half plane), by natural frequency.
std::vector<std::complex<double>> inherent_mode_poles(const LoopModel& L);

// Natural frequency [rad/s] of a pole: |s|, or |log z| / dt.
double pole_frequency(const LoopModel& L, std::complex<double> sigma);
// Equivalent damping ratio: -Re s/|s|, or -ln|z| / sqrt(ln^2|z| + arg^2 z).
double equivalent_damping(const LoopModel& L, std::complex<double> sigma);

}  // namespace rths::analysis
