#pragma once
// The controller's settings (Controller::configure, controller.hpp): delay compensation, the
// interlock and energy indicator, the limits, the loop rates, the delay estimators. A header of its
// own so that option parsers (rths-analyze, rths-sim, rths-controller) fill one without the whole
// controller. Plain data: the controller validates it when it configures.

#include "rths/control/command_generator.hpp"
#include "rths/control/delay_compensation.hpp"
#include "rths/control/delay_estimator.hpp"

namespace rths::control {

inline constexpr int kMaxSubsteps = 64;  // control ticks per integration step, at most

struct ControllerConfig {
  CompensationMode compensation = CompensationMode::none;
  int polynomial_order = 2;            // 0..3, for polynomial and adaptive compensation
  double compensated_delay_s = 0.0;    // polynomial mode: the delay to compensate
  bool interlock = true;               // tau_cr interlock and energy indicator (limits always apply)
  double delay_confirm_s = 0.10;       // residual delay >= threshold this long -> trip
  double energy_window_s = 0.25;       // energy indicator window
  double energy_ratio_limit = 3.0;     // injected / numerically dissipated energy per window
  int energy_confirm_windows = 12;     // consecutive windows over the limit (and growing) -> trip
  double energy_growth_limit = 4.0;    // ... while the mechanical energy grew by this factor over them
  double energy_floor_J = 1e-9;        // below this mechanical energy the indicator rests
  double stroke_limit_m = 0.1;         // |command| and |measured displacement|
  double force_limit_N = 1e4;          // |measured force|
  int stale_feedback_ticks = 8;        // consecutive ticks without fresh feedback -> trip
  int ground_underrun_ticks = 4;       // consecutive ticks without a fresh ground sample -> trip
  double deadline_s = 0.0;             // tick budget; 0: not monitored
  double ramp_time_s = 0.5;
  double safe_position_m = 0.0;
  int substeps = 1;              // control ticks per integration step, 1..kMaxSubsteps
  int command_order = 3;         // predictor-corrector order, 1..3 (unused when substeps = 1)
  int target_latency_ticks = 0;  // 0..substeps-1: the step is spread over this + 1 ticks
  DelayEstimatorConfig actuator_estimator{};   // actuator delay (adaptive compensation)
  DelayEstimatorConfig residual_estimator{};   // residual loop delay (interlock)
};

}  // namespace rths::control
