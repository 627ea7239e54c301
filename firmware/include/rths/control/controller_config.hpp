#pragma once
// The controller's settings (Controller::configure, controller.hpp): delay compensation, the
// monitors (tau_cr interlock, energy indicator, command envelope, instability detector, frozen
// sensor), the limits, the loop rates, the delay estimators. A header of its own so that option
// parsers (rths-analyze, rths-sim, rths-controller) fill one without the whole controller. Plain
// data; check_config() says what is wrong with one, and the controller refuses it then.

#include <cmath>

#include "rths/control/command_envelope.hpp"
#include "rths/control/command_generator.hpp"
#include "rths/control/delay_compensation.hpp"
#include "rths/control/delay_estimator.hpp"
#include "rths/control/energy_indicator.hpp"
#include "rths/control/frozen_sensor_monitor.hpp"
#include "rths/control/instability_detector.hpp"
#include "rths/model/actuator.hpp"
#include "rths/model/compensation.hpp"

namespace rths::control {

inline constexpr int kMaxSubsteps = 64;  // control ticks per integration step, at most

struct ControllerConfig {
  CompensationMode compensation = CompensationMode::none;
  int polynomial_order = 2;            // 0..3, for polynomial and adaptive compensation
  double compensated_delay_s = 0.0;    // polynomial mode: the delay to compensate
  bool interlock = true;               // tau_cr interlock and energy indicator (the rest always apply)
  double delay_confirm_s = 0.10;       // residual delay >= threshold this long -> trip
  EnergyIndicatorConfig energy{};      // energy_indicator.hpp
  CommandEnvelopeConfig envelope{};    // stroke (also of the measured displacement), velocity, acceleration
  InstabilityDetectorConfig instability{};  // instability_detector.hpp
  FrozenSensorConfig frozen_sensor{};       // frozen_sensor_monitor.hpp
  double force_limit_N = 1e4;          // |measured force|
  int stale_feedback_ticks = 8;        // consecutive ticks without fresh feedback -> trip
  int ground_underrun_ticks = 4;       // consecutive ticks without a fresh ground sample -> trip
  double deadline_s = 0.0;             // tick budget; 0: not monitored
  double ramp_time_s = 0.5;            // the ramp home takes at least this long (safe_ramp.hpp)
  double safe_position_m = 0.0;
  int substeps = 1;              // control ticks per integration step, 1..kMaxSubsteps
  int command_order = 3;         // predictor-corrector order, 1..3 (unused when substeps = 1)
  int target_latency_ticks = 0;  // 0..substeps-1: the step is spread over this + 1 ticks
  DelayEstimatorConfig actuator_estimator{};   // actuator delay (adaptive compensation)
  DelayEstimatorConfig residual_estimator{};   // residual loop delay (interlock)
  model::Actuator actuator{};  // the rig's transfer system as declared (the model's [actuator]):
                               // the limit must certify it, and its lag is taken off the estimate
};

// The compensation `c` runs, in the form the limit artifact records (model/compensation.hpp).
inline model::Compensation compensation_of(const ControllerConfig& c) {
  return model::normalised({c.compensation, c.polynomial_order, c.compensated_delay_s});
}

// Empty (nullptr) when the controller can run `c` at the control tick dt_s with delay estimators
// that keep history_capacity samples; else the setting that is wrong.
inline const char* check_config(const ControllerConfig& c, double dt_s, int history_capacity) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return "the control tick dt must be finite and > 0";
  if (c.polynomial_order < 0 || c.polynomial_order > kMaxExtrapolationOrder) return "polynomial_order must be 0..3";
  if (!(c.ramp_time_s >= 0.0) || !std::isfinite(c.ramp_time_s)) return "ramp_time_s must be finite and >= 0";
  if (!(c.delay_confirm_s >= 0.0)) return "delay_confirm_s must be >= 0";
  if (!(std::isfinite(c.compensated_delay_s) && c.compensated_delay_s >= 0.0)) return "compensated_delay_s must be finite and >= 0";
  if (const char* e = model::check(c.actuator)) return e;
  if (const char* e = check(c.energy)) return e;
  if (const char* e = check(c.envelope)) return e;
  if (!(std::abs(c.safe_position_m) <= c.envelope.stroke_m)) return "safe_position_m must lie within the stroke limit";
  if (const char* e = check(c.instability)) return e;
  if (const char* e = check(c.frozen_sensor)) return e;
  if (!(c.force_limit_N > 0.0)) return "force_limit_N must be > 0";
  if (c.stale_feedback_ticks < 1) return "stale_feedback_ticks must be >= 1";
  if (c.ground_underrun_ticks < 1) return "ground_underrun_ticks must be >= 1";
  if (c.substeps < 1 || c.substeps > kMaxSubsteps) return "substeps (ticks per integration step) must be 1..64";
  if (c.command_order < 1 || c.command_order > kMaxCommandOrder) return "command_order must be 1..3";
  if (c.target_latency_ticks < 0 || c.target_latency_ticks >= c.substeps) return "target_latency_ticks must be 0..substeps-1";
  // The estimators read their reference tau_max late: with fewer samples kept they would freeze.
  auto fits = [&](const DelayEstimatorConfig& e) { return e.tau_max_s >= 0.0 && e.tau_max_s / dt_s + 3.0 <= history_capacity; };
  if (!fits(c.actuator_estimator) || !fits(c.residual_estimator))
    return "a delay estimator's tau_max_s needs more history than the controller keeps (HistoryCapacity >= tau_max / dt + 3)";
  return nullptr;
}

}  // namespace rths::control
