#pragma once
// Online estimate of the delay between a reference signal and its measured copy:
// measured(t) ~ reference(t - tau). Used twice by the controller: commanded vs measured actuator
// displacement (the actuator's delay, for adaptive compensation) and numerical target vs measured
// displacement (the residual loop delay, for the tau_cr interlock).
//
// Each tick, with e = measured - reference(t - tau_hat) and s the reference's slope there, a
// first-order expansion gives e ~ -s (tau - tau_hat). The estimate takes a normalised
// least-squares (LMS) step, tau_hat += gain e s / <s^2>, where <s^2> is a running mean of the
// squared slope: samples where the reference moves fast count most, which removes the bias a
// plain -e/s step has near the turning points. The step is rate-limited, the estimate clamped to
// [tau_min, tau_max], and frozen while |s| or sqrt(<s^2>) is below min_slope (the motion is too
// small or too slow to tell the delay from noise).
// Cost: O(1) per tick. Capacity: the samples of reference history kept (the longest delay it can
// estimate is Capacity ticks). It computes in double whatever the controller's Scalar: the estimate
// is a supervisory quantity, in floating point also in the fixed-point controller.

#include <algorithm>
#include <cmath>

#include "rths/control/history.hpp"

namespace rths::control {

struct DelayEstimatorConfig {
  double dt_s = 1.0 / 2048.0;
  double tau_min_s = 0.0;
  double tau_max_s = 0.060;
  double initial_s = 0.0;
  double gain = 0.05;               // fraction of the Newton step taken per tick
  double max_rate_s_per_s = 0.05;   // largest change of the estimate per second of test
  double min_slope = 1e-3;          // [signal units / s]: freeze below this
};

template <int Capacity>
class DelayEstimator {
 public:
  void configure(const DelayEstimatorConfig& c) {
    cfg_ = c;
    reset();
  }
  // Where reset() starts the estimate from now on (clamped to [tau_min, tau_max]); resets.
  void start_from(double tau_s) {
    cfg_.initial_s = tau_s;
    reset();
  }
  void reset() {
    ref_.clear();
    tau_ = std::clamp(cfg_.initial_s, cfg_.tau_min_s, cfg_.tau_max_s);
    mean_slope2_ = 0.0;
    frozen_ = true;
  }

  // One tick: the reference value at this tick and the measured value at this tick.
  void update(double reference, double measured) {
    ref_.push(reference);
    const double lag = tau_ / cfg_.dt_s;  // in samples
    if (ref_.size() < 4 || lag + 2.0 > ref_.size() - 1) {
      frozen_ = true;
      return;
    }
    const double r = ref_.interpolate(lag);
    const double h = lag >= 1.0 ? 1.0 : 0.0;  // central difference where the history allows
    const double slope = (ref_.interpolate(lag - h) - ref_.interpolate(lag + 1.0)) / ((1.0 + h) * cfg_.dt_s);
    if (!std::isfinite(measured) || !std::isfinite(slope)) {
      frozen_ = true;
      return;
    }
    mean_slope2_ += kSlopeAveraging * (slope * slope - mean_slope2_);
    if (!(std::abs(slope) >= cfg_.min_slope) || !(mean_slope2_ >= cfg_.min_slope * cfg_.min_slope)) {
      frozen_ = true;
      return;
    }
    frozen_ = false;
    const double step = -cfg_.gain * (measured - r) * slope / mean_slope2_;
    const double max_step = cfg_.max_rate_s_per_s * cfg_.dt_s;
    tau_ = std::clamp(tau_ + std::clamp(step, -max_step, max_step), cfg_.tau_min_s, cfg_.tau_max_s);
  }

  double estimate_s() const { return tau_; }
  bool frozen() const { return frozen_; }

 private:
  DelayEstimatorConfig cfg_{};
  History<double, Capacity> ref_;
  static constexpr double kSlopeAveraging = 0.002;  // per tick: ~0.25 s memory at 2048 Hz
  double tau_ = 0.0;
  double mean_slope2_ = 0.0;
  bool frozen_ = true;
};

}  // namespace rths::control
