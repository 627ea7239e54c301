#pragma once
// The transfer system's dynamics: how the actuator (or shaking table) follows its delayed
// reference. One type for every program: the model file's [actuator] table, the analysis's rig
// loop, the emulators' servo (host_sim ServoActuator) and the limit artifact.
//
//   none          u = r                     (a pure delay: the reference is the position)
//   first_order   T u' + u = r
//   third_order   a servo valve T v' + v = r driving a second-order oil column
//                 u'' + 2 zeta wn u' + wn^2 u = wn^2 v   (wn = 2 pi natural_frequency_hz; unit gain)
// r(t) = P(t - tau): the command trajectory P, late by the pure delay tau, which is not part of
// this type (the analysis scans it; the emulators take it as an option).
// Plain data; check() says what is wrong with one. No allocation.

#include <cmath>
#include <cstdint>

namespace rths::model {

enum class ActuatorDynamics : std::uint8_t { none = 0, first_order = 1, third_order = 2 };

struct Actuator {
  ActuatorDynamics dynamics = ActuatorDynamics::none;
  double time_constant_s = 0.0;       // first order: T; third order: the valve's T
  double natural_frequency_hz = 0.0;  // third order: the oil column's natural frequency
  double damping_ratio = 0.7;         // third order: the oil column's damping ratio
};

// The model file's names: "none", "first-order", "third-order".
inline const char* to_string(ActuatorDynamics d) {
  switch (d) {
    case ActuatorDynamics::none: return "none";
    case ActuatorDynamics::first_order: return "first-order";
    case ActuatorDynamics::third_order: return "third-order";
  }
  return "?";
}

// nullptr when the model is usable, else the field that is wrong and why. The fields a dynamics
// does not use are not checked.
inline const char* check(const Actuator& a) {
  if (a.dynamics == ActuatorDynamics::none) return nullptr;
  if (!(std::isfinite(a.time_constant_s) && a.time_constant_s > 0.0))
    return "actuator time_constant_s must be finite and > 0 with first- or third-order dynamics";
  if (a.dynamics != ActuatorDynamics::third_order) return nullptr;
  if (!(std::isfinite(a.natural_frequency_hz) && a.natural_frequency_hz > 0.0))
    return "actuator natural_frequency_hz must be finite and > 0 with third-order dynamics";
  if (!(std::isfinite(a.damping_ratio) && a.damping_ratio > 0.0))
    return "actuator damping_ratio must be finite and > 0 with third-order dynamics";
  return nullptr;
}

// The same transfer system: equal dynamics and, exactly, the fields that dynamics uses (the
// model's values are chosen constants, as the limit artifact records them).
inline bool same_dynamics(const Actuator& a, const Actuator& b) {
  if (a.dynamics != b.dynamics) return false;
  if (a.dynamics == ActuatorDynamics::none) return true;
  if (a.time_constant_s != b.time_constant_s) return false;
  if (a.dynamics != ActuatorDynamics::third_order) return true;
  return a.natural_frequency_hz == b.natural_frequency_hz && a.damping_ratio == b.damping_ratio;
}

// The dynamics' delay at low frequency, -d(phase)/d(omega) at omega = 0 [s]: T for first order,
// T + 2 zeta / wn for third order, 0 for none. A delay estimator that compares the command with
// the measured displacement (control::DelayEstimator) reads the pure delay plus this, to within
// O((omega T)^2) at the motion's frequency omega. The controller subtracts it before comparing
// the estimate with the limit's intervals of pure delay, and the analysis adds it to the pure
// delay where adaptive compensation converges (tau_c = the estimate).
// Precondition: check(a) == nullptr.
inline double low_frequency_lag_s(const Actuator& a) {
  constexpr double kTwoPi = 6.283185307179586;
  switch (a.dynamics) {
    case ActuatorDynamics::none: return 0.0;
    case ActuatorDynamics::first_order: return a.time_constant_s;
    case ActuatorDynamics::third_order:
      return a.time_constant_s + 2.0 * a.damping_ratio / (kTwoPi * a.natural_frequency_hz);
  }
  return 0.0;
}

}  // namespace rths::model
