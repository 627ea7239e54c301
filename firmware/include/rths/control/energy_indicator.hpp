#pragma once
// The energy indicator (independent of the delay estimate; docs/safety.md): the spurious energy
// the interface injects, against what the numerical substructure's damping dissipates.
//   injected:    sum_j s_j f_j (dx_measured,j - dx_target,j) per tick: the work the interface
//                forces do on the numerical side plus the work the actuator does on the
//                specimen; s_j is the sign of c_j . U_j (-1 for a specimen standing on a numerical
//                floor).
//   dissipated:  dt v C v of the numerical velocity, per integration step (added by the caller,
//                who knows when a step ends: damping_power()).
// Per window of window_s, a window is bad when the injection exceeded ratio_limit x the
// dissipation while the mechanical energy was above floor_J. Forced resonance also injects energy
// for a while (the specimen's own damping, which the controller cannot see, absorbs it); an
// instability keeps injecting while the response grows. So the indicator trips after
// confirm_windows consecutive bad windows over which the mechanical energy also grew growth_limit
// times. Cost: O(N^2) per tick (the mechanical energy); no heap.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace rths::control {

struct EnergyIndicatorConfig {
  double window_s = 0.25;    // indicator window
  double ratio_limit = 3.0;  // injected / numerically dissipated energy per window
  int confirm_windows = 12;  // consecutive windows over the limit (and growing) -> trip
  double growth_limit = 4.0; // ... while the mechanical energy grew by this factor over them
  double floor_J = 1e-9;     // below this mechanical energy the indicator rests
};

inline constexpr int kEnergyHistory = 16;  // windows of mechanical energy kept

// Empty when usable, else the setting that is wrong.
inline const char* check(const EnergyIndicatorConfig& c) {
  if (!(c.window_s > 0.0)) return "energy.window_s must be > 0";
  if (!(c.ratio_limit > 0.0)) return "energy.ratio_limit must be > 0";
  if (c.confirm_windows < 1 || c.confirm_windows >= kEnergyHistory) return "energy.confirm_windows must be 1..15";
  if (!(c.growth_limit > 0.0)) return "energy.growth_limit must be > 0";
  if (!(c.floor_J >= 0.0)) return "energy.floor_J must be >= 0";
  return nullptr;
}

template <int N, int R>
class EnergyIndicator {
 public:
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  using VecR = Eigen::Matrix<double, R, 1>;

  // Precondition: check(config) is empty, dt_s > 0; mass, stiffness, damping are the numerical
  // substructure's; interface_sign(j) = s_j.
  void configure(const EnergyIndicatorConfig& config, double dt_s, const MatN& mass, const MatN& stiffness,
                 const MatN& damping, const VecR& interface_sign) {
    cfg_ = config;
    window_ticks_ = std::max(1, static_cast<int>(std::lround(config.window_s / dt_s)));
    mass_ = mass;
    stiffness_ = stiffness;
    damping_ = damping;
    sign_ = interface_sign;
  }
  void reset(const VecR& target) {
    injected_ = dissipated_ = 0.0;
    window_injected_ = window_dissipated_ = 0.0;
    window_max_mech_ = 0.0;
    window_ticks_done_ = bad_windows_ = 0;
    windows_ = 0;
    for (double& e : window_mech_) e = 0.0;
    prev_measured_.setZero();
    prev_target_ = target;
  }

  // Every running tick: the measured displacement and force, and the target meant for now.
  void add_interface_work(const VecR& measured, const VecR& force, const VecR& target) {
    injected_ += (sign_.array() * force.array() * ((measured - prev_measured_) - (target - prev_target_)).array()).sum();
    prev_measured_ = measured;
    prev_target_ = target;
  }
  // v C v: the power the numerical damping dissipates at velocity v.
  double damping_power(const VecN& v) const { return v.dot(damping_ * v); }
  double damping_power_row(int i, const VecN& v) const { return v(i) * damping_.row(i).dot(v); }
  void add_dissipated(double joules) { dissipated_ += joules; }

  // Every running tick with the interlock on: the numerical state. True: trip.
  bool update(const VecN& d, const VecN& v) {
    const double mech = 0.5 * v.dot(mass_ * v) + 0.5 * d.dot(stiffness_ * d);
    window_max_mech_ = std::max(window_max_mech_, mech);
    if (++window_ticks_done_ < window_ticks_) return false;
    const double injected = injected_ - window_injected_;
    const double dissipated = dissipated_ - window_dissipated_;
    window_injected_ = injected_;
    window_dissipated_ = dissipated_;
    const bool bad = window_max_mech_ > cfg_.floor_J && injected > cfg_.ratio_limit * dissipated;
    bad_windows_ = bad ? bad_windows_ + 1 : 0;
    const int k = cfg_.confirm_windows;
    const double before = window_mech_[(windows_ + kEnergyHistory - k) % kEnergyHistory];
    window_mech_[windows_ % kEnergyHistory] = window_max_mech_;
    ++windows_;
    const bool growing = windows_ > k && window_max_mech_ >= cfg_.growth_limit * before;
    window_max_mech_ = 0.0;
    window_ticks_done_ = 0;
    return bad_windows_ >= k && growing;
  }
  double injected_J() const { return injected_; }

 private:
  EnergyIndicatorConfig cfg_{};
  int window_ticks_ = 1;
  MatN mass_ = MatN::Zero(), stiffness_ = MatN::Zero(), damping_ = MatN::Zero();
  VecR sign_ = VecR::Ones();
  double injected_ = 0.0, dissipated_ = 0.0, window_injected_ = 0.0, window_dissipated_ = 0.0;
  double window_max_mech_ = 0.0;
  int window_ticks_done_ = 0, bad_windows_ = 0;
  long windows_ = 0;
  double window_mech_[kEnergyHistory] = {};
  VecR prev_measured_ = VecR::Zero(), prev_target_ = VecR::Zero();
};

}  // namespace rths::control
