#pragma once
// How an analysis method represents the actuator delay tau.
//
// Every model here is all-pass on the stability boundary (s = j w, or z = e^{j w dt}), so a
// stability crossing is fixed by the loop alone (a frequency w and a unit phasor h) and each
// model only maps the phase of h back to the delays that produce it:
//   continuous exact   h = e^{-s tau}                      phase -w tau
//   continuous Pade-n  h = p_n(-s tau) / p_n(s tau)        phase -2 arg p_n(j w tau)
//   discrete Pade-n    the bilinear transform of Pade-n,   phase -2 arg p_n(j W tau),
//                      s = (2/dt)(z-1)/(z+1),              W = (2/dt) tan(w dt / 2)
//   discrete exact     z^{-k} times the band-limited fractional delay z^{-f}, k + f = tau/dt:
//                      on |z| = 1 it is e^{-j w tau} exactly (docs/theory.md, "discrete-exact")
// p_n is the Pade denominator sum_k (2n-k)! n! / ((2n)! k! (n-k)!) x^k, Hurwitz for every n,
// so arg p_n(j x) rises monotonically from 0 to n pi/2 and the map phase -> tau is one-to-one on
// each branch.

#include <complex>
#include <string>
#include <vector>

namespace rths::analysis {

enum class Domain { continuous, discrete };
enum class DelayKind { exact, pade };

struct DelayModel {
  Domain domain = Domain::continuous;
  DelayKind kind = DelayKind::exact;
  int pade_order = 1;  // 1..6, used when kind == pade
  double dt_s = 0.0;   // used when domain == discrete

  // "continuous-pade", "discrete-exact", ... (the method names of the command line).
  std::string method_name() const;
};

inline constexpr int kMaxPadeOrder = 6;

// h(sigma, tau) and its partial derivatives, sigma = s (continuous) or z (discrete).
struct DelayValue {
  std::complex<double> h, dh_dsigma, dh_dtau;
};
DelayValue evaluate_delay(const DelayModel& m, std::complex<double> sigma, double tau);

// All delays 0 < tau <= tau_max for which h on the boundary at frequency omega [rad/s] equals
// e^{-j phi}, ascending. phi is taken modulo 2 pi. Cost: O(branches x 60 x n) for Pade-n.
std::vector<double> delays_for_phase(const DelayModel& m, double omega, double phi, double tau_max);

// Coefficients of the Pade denominator p_n (ascending powers), and h for x = s tau.
std::vector<double> pade_denominator(int order);
std::complex<double> pade_allpass(int order, std::complex<double> x);

}  // namespace rths::analysis
