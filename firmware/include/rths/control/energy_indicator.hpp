#pragma once
// The energy indicator (independent of the delay estimate; docs/safety.md): in the band of the
// limit's critical frequency, the energy the interface injects against the energy the whole
// loop's damping takes out. A loop is unstable in its critical mode exactly when, over cycles of
// that mode, the first exceeds the second; below tau_cr the damping wins. The band makes the
// comparison the critical mode's own: the other modes, where the delay may add damping instead
// (a specimen that acts as a mass), would otherwise hide the growth.
//
// Every signal below passes the same band-pass at omega_cr (band_pass.hpp), so each product is
// the band's part of the power (the gap measured - target is filtered as one signal: linear):
//   injected    s_j f_j (dx_measured,j - dx_target,j), f at mid-tick (trapezoidal): the work the
//               interface forces do on the numerical side plus the work the actuator does on the
//               specimen; s_j is the sign of c_j . U_j (-1 for a specimen standing on a numerical
//               floor).
//   dissipated  dt (v C v) of the numerical velocity (the numerical stories' damping), plus
//               dt c_j w_j^2 of each interface story: its drift rate w_j is what makes its
//               modelled restoring force k_j u_j + c_j w_j equal the measured force f_j (an
//               observer of the specimen from its model: c_j w_j + k_j u_j = f_j, bilinear).
//               Physical stories beyond the interface story are not seen, so their damping is
//               not counted: the indicator errs towards tripping early there.
// Per window of window_s, the window is bad when injected > ratio_limit x dissipated + floor_J
// (floor_J: the smallest net gain that counts, so that sensor noise at rest is never a trip);
// confirm_windows consecutive bad windows trip.
// Lifecycle: configure() with the model, tune() with the limit's omega_cr (at arm), reset() at
// start, update() every running tick. Cost per tick: 10 (2R + N) multiply-adds of filtering plus
// N^2 for v C v; no heap.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "rths/control/band_pass.hpp"

namespace rths::control {

struct EnergyIndicatorConfig {
  double window_s = 0.5;      // indicator window
  double ratio_limit = 1.0;   // injected / dissipated in the band per window: 1 is the stability edge
  int confirm_windows = 3;    // consecutive bad windows -> trip
  double band_q = 1.5;        // quality factor of each band-pass section (band_pass.hpp)
  double floor_J = 1e-9;      // net band gain per window below which a window is never bad
};

// Empty when usable, else the setting that is wrong.
inline const char* check(const EnergyIndicatorConfig& c) {
  if (!(c.window_s > 0.0) || !std::isfinite(c.window_s)) return "energy.window_s must be finite and > 0";
  if (!(c.ratio_limit > 0.0) || !std::isfinite(c.ratio_limit)) return "energy.ratio_limit must be finite and > 0";
  if (c.confirm_windows < 1) return "energy.confirm_windows must be >= 1";
  if (!(c.band_q > 0.0) || !std::isfinite(c.band_q)) return "energy.band_q must be finite and > 0";
  if (!(c.floor_J >= 0.0) || !std::isfinite(c.floor_J)) return "energy.floor_J must be finite and >= 0";
  return nullptr;
}

template <int N, int R>
class EnergyIndicator {
 public:
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  using VecR = Eigen::Matrix<double, R, 1>;

  // Precondition: check(config) is empty, dt_s > 0; damping is the numerical stories' C;
  // interface_sign(j) = s_j; interface_stiffness / interface_damping are the modelled k_j, c_j of
  // actuator j's story (>= 0). Until tune(), the band is the whole spectrum.
  void configure(const EnergyIndicatorConfig& config, double dt_s, const MatN& damping, const VecR& interface_sign,
                 const VecR& interface_stiffness, const VecR& interface_damping) {
    cfg_ = config;
    dt_ = dt_s;
    window_ticks_ = std::max(1L, std::lround(config.window_s / dt_s));
    damping_dt_ = dt_s * damping;
    half_sign_ = 0.5 * interface_sign;  // with the trapezoidal rule's 1/2
    // The observer's coefficients (bilinear), per actuator: u+ = decay u + gain (f + f_prev),
    // and c w^2 dt = (dt / c) (f - k u)^2; an undamped story (c = 0) dissipates nothing.
    for (int j = 0; j < R; ++j) {
      const double c = interface_damping(j), k = interface_stiffness(j);
      const double g = c > 0.0 ? dt_s * k / (2.0 * c) : 0.0;
      decay_(j) = (1.0 - g) / (1.0 + g);
      gain_(j) = c > 0.0 ? dt_s / (2.0 * c) / (1.0 + g) : 0.0;
      k_(j) = k;
      dt_over_c_(j) = c > 0.0 ? dt_s / c : 0.0;
    }
    tune(0.0);
  }
  // The band's centre: the limit's omega_cr. False (and the whole spectrum) when no band can be
  // designed at this tick (omega_cr not positive or too close to the Nyquist frequency).
  bool tune(double omega_cr_rad_s) {
    band_.design(omega_cr_rad_s, cfg_.band_q, dt_);
    return !band_.pass_through();
  }
  bool band_limited() const { return !band_.pass_through(); }

  // Precondition: the loop is at rest (start of a test).
  void reset() {
    band_.reset();
    injected_ = window_injected_ = window_dissipated_ = 0.0;
    last_ratio_ = std::numeric_limits<double>::quiet_NaN();
    ticks_ = bad_windows_ = 0;
    prev_force_.setZero();
    prev_gap_.setZero();
    drift_.setZero();
  }

  // Every running tick: the measured displacement and force, the target meant for now, and the
  // numerical velocity at the same instant. True: the indicator trips (it stays true).
  bool update(const VecR& measured, const VecR& force, const VecR& target, const VecN& velocity) {
    Channels in;
    in.template segment<R>(0) = force;
    in.template segment<R>(R) = measured - target;
    in.template segment<N>(2 * R) = velocity;
    const Channels b = band_.step(in);
    const VecR f = b.template segment<R>(0);
    const VecR gap = b.template segment<R>(R);
    const VecN v = b.template segment<N>(2 * R);
    const VecR f_sum = f + prev_force_;
    const VecR gap_step = gap - prev_gap_;
    const double injected = (half_sign_.array() * f_sum.array() * gap_step.array()).sum();
    drift_ = decay_.cwiseProduct(drift_) + gain_.cwiseProduct(f_sum);
    const double dissipated = dt_over_c_.dot((f - k_.cwiseProduct(drift_)).cwiseAbs2()) + v.dot(damping_dt_ * v);
    prev_force_ = f;
    prev_gap_ = gap;
    injected_ += injected;
    window_injected_ += injected;
    window_dissipated_ += dissipated;
    if (++ticks_ < window_ticks_) return tripped();
    const bool bad = window_injected_ > cfg_.ratio_limit * window_dissipated_ + cfg_.floor_J;
    last_ratio_ = window_dissipated_ > 0.0 ? window_injected_ / window_dissipated_ : std::numeric_limits<double>::quiet_NaN();
    if (!tripped()) bad_windows_ = bad ? bad_windows_ + 1 : 0;
    window_injected_ = window_dissipated_ = 0.0;
    ticks_ = 0;
    return tripped();
  }
  bool tripped() const { return bad_windows_ >= cfg_.confirm_windows; }
  double injected_J() const { return injected_; }  // in the band, since start
  double last_window_ratio() const { return last_ratio_; }  // NaN until a window with dissipation closed

 private:
  using Channels = Eigen::Matrix<double, 2 * R + N, 1>;  // force, measured - target, numerical velocity

  EnergyIndicatorConfig cfg_{};
  double dt_ = 1.0;
  long window_ticks_ = 1;
  MatN damping_dt_ = MatN::Zero();  // dt C
  VecR half_sign_ = VecR::Constant(0.5);
  VecR decay_ = VecR::Zero(), gain_ = VecR::Zero(), k_ = VecR::Zero(), dt_over_c_ = VecR::Zero();  // the observer
  BandPass<2 * R + N> band_;
  double injected_ = 0.0, window_injected_ = 0.0, window_dissipated_ = 0.0;
  double last_ratio_ = std::numeric_limits<double>::quiet_NaN();
  long ticks_ = 0;
  int bad_windows_ = 0;
  VecR prev_force_ = VecR::Zero(), prev_gap_ = VecR::Zero(), drift_ = VecR::Zero();
};

}  // namespace rths::control
