#pragma once
// The instability detector: growth of the high-frequency part of the command-minus-target error
// (what delay compensation adds to the target), caught within a few ticks. Over-compensation
// (a high-order extrapolation of a long delay) can make the loop chatter near the Nyquist rate:
// the command alternates sign every tick and grows several-fold per tick, long before the delay
// estimate or the energy indicator can notice; this detector watches for exactly that, and
// nothing else (it does not use either of them).
//
// Per actuator and tick, e_k = command_k - target_k and its second difference
//   h_k = e_k - 2 e_{k-1} + e_{k-2}
// (gain 4 at the Nyquist rate, (omega dt)^2 at low frequency: the smooth correction of a stable
// loop barely shows). A tick counts when h changes sign and |h_k| >= growth |h_{k-1}| (growth 1:
// an alternation that does not die down); the detector trips after confirm_ticks consecutive
// counting ticks with |h_k| >= floor_m. Not decaying is enough: over the bus the quantised
// feedback keeps an over-compensated loop ringing at a steady 5-20 um until one command breaks
// the acceleration limit (hil.fault_matrix, case chatter), without clean tick-to-tick growth.
// Without compensation e is zero and the detector rests (the instability of an uncompensated
// loop is the slow one at omega_cr, which the delay interlock watches).
// Defaults, measured on the paper model at dt = 1/2048 s (docs/safety.md): in stable runs (every
// compensation mode, swept sine and El Centro, delays up to tau_cr - 1 ms) no two consecutive
// counting ticks ever reached 2.7 um; the floor sits between that and the envelope's acceleration
// limit in the same units (a_max dt^2 = 48 um at 200 m/s^2), which the chatter reaches next.
// Cost: O(R) per tick; no heap.

#include <Eigen/Core>
#include <cmath>

namespace rths::control {

struct InstabilityDetectorConfig {
  double floor_m = 1e-5;  // |h| at which consecutive growth trips
  double growth = 1.0;    // per-tick growth factor of |h| that counts (1: not decaying)
  int confirm_ticks = 2;  // consecutive growing ticks
};

// Empty when usable, else the setting that is wrong.
inline const char* check(const InstabilityDetectorConfig& c) {
  if (!(c.floor_m > 0.0)) return "instability.floor_m must be > 0";
  if (!(c.growth >= 1.0)) return "instability.growth must be >= 1";
  if (c.confirm_ticks < 1) return "instability.confirm_ticks must be >= 1";
  return nullptr;
}

template <int R>
class InstabilityDetector {
 public:
  using VecR = Eigen::Matrix<double, R, 1>;

  // Precondition: check(config) is empty.
  void configure(const InstabilityDetectorConfig& config) { cfg_ = config; }
  void reset() {
    e1_.setZero();
    e2_.setZero();
    h1_.setZero();
    samples_ = 0;
    for (int& n : growing_) n = 0;
  }

  // One tick: the command about to be sent and the target it was made from. True: trip (the
  // actuator that grew is actuator()).
  bool update(const VecR& command, const VecR& target) {
    const VecR e = command - target;
    bool trip = false;
    if (samples_ >= 2) {
      const VecR h = e - 2.0 * e1_ + e2_;
      for (int j = 0; j < R; ++j) {
        int& n = growing_[j];
        const bool grew = samples_ >= 3 && h(j) * h1_(j) < 0.0 && std::abs(h(j)) >= cfg_.growth * std::abs(h1_(j));
        n = grew ? n + 1 : 0;
        if (n >= cfg_.confirm_ticks && std::abs(h(j)) >= cfg_.floor_m && !trip) {
          trip = true;
          actuator_ = j;
        }
      }
      h1_ = h;
    }
    e2_ = e1_;
    e1_ = e;
    if (samples_ < 3) ++samples_;
    return trip;
  }
  int actuator() const { return actuator_; }

 private:
  InstabilityDetectorConfig cfg_{};
  VecR e1_ = VecR::Zero(), e2_ = VecR::Zero(), h1_ = VecR::Zero();
  int samples_ = 0;
  int growing_[R] = {};
  int actuator_ = -1;
};

}  // namespace rths::control
