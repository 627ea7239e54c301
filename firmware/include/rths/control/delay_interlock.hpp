#pragma once
// The tau_cr interlock: it trips when the residual loop delay (the delay estimator's numerical
// target -> measured displacement) stays at or above the limit artifact's threshold
// (tau_cr - margin) for confirm_s. Disarmed (no artifact) it never trips.
// Cost: O(1) per tick; no heap.

#include <cmath>

namespace rths::control {

class DelayInterlock {
 public:
  // Precondition: confirm_s >= 0, dt_s > 0.
  void configure(double confirm_s, double dt_s) {
    confirm_ticks_ = static_cast<long>(std::ceil(confirm_s / dt_s - 1e-9));
    if (confirm_ticks_ < 1) confirm_ticks_ = 1;
  }
  void arm(double threshold_s) {
    threshold_s_ = threshold_s;
    armed_ = true;
  }
  void disarm() { armed_ = false; }
  void reset() { ticks_ = 0; }

  // One tick with the residual delay estimate. True: trip.
  bool update(double residual_delay_s) {
    if (!armed_ || !(residual_delay_s >= threshold_s_)) {
      ticks_ = 0;
      return false;
    }
    return ++ticks_ >= confirm_ticks_;
  }
  bool armed() const { return armed_; }
  double threshold_s() const { return armed_ ? threshold_s_ : 0.0; }

 private:
  double threshold_s_ = 0.0;
  bool armed_ = false;
  long confirm_ticks_ = 1;
  long ticks_ = 0;
};

}  // namespace rths::control
