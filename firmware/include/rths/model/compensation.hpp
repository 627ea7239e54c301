#pragma once
// Actuator delay compensation as a loop is set up: the mode, the extrapolation order and, for the
// polynomial mode, the delay it compensates. One type for the controller's configuration
// (control::ControllerConfig), the analysis's rig loop and the limit artifact, which records the
// compensation it certifies; the compensator itself is control::DelayCompensator.
//   none        the command is the target
//   polynomial  the target extrapolated compensated_delay_s ahead, order 0..3
//   adaptive    the same, at the actuator delay the controller estimates each tick
// Plain data; no allocation.

#include <cstdint>

namespace rths::model {

enum class CompensationMode : std::uint8_t { none = 0, polynomial = 1, adaptive = 2 };

struct Compensation {
  CompensationMode mode = CompensationMode::none;
  int order = 0;                     // 0..3 (polynomial and adaptive)
  double compensated_delay_s = 0.0;  // polynomial: tau_c >= 0
};

// The limit JSON's names: "none", "polynomial", "adaptive".
constexpr const char* to_string(CompensationMode m) {
  switch (m) {
    case CompensationMode::none: return "none";
    case CompensationMode::polynomial: return "polynomial";
    case CompensationMode::adaptive: return "adaptive";
  }
  return "?";
}

// The compensation as it acts: none has no order and no delay, adaptive no configured delay (it
// uses the estimate). Two setups that act alike normalise to equal values.
constexpr Compensation normalised(const Compensation& c) {
  switch (c.mode) {
    case CompensationMode::none: return {};
    case CompensationMode::adaptive: return {c.mode, c.order, 0.0};
    case CompensationMode::polynomial: return c;
  }
  return c;  // a byte that names no mode: kept, so that a check refuses it
}

// Exactly equal once normalised (tau_c is a chosen constant, not a measurement).
constexpr bool same_compensation(const Compensation& a, const Compensation& b) {
  const Compensation x = normalised(a), y = normalised(b);
  return x.mode == y.mode && x.order == y.order && x.compensated_delay_s == y.compensated_delay_s;
}

}  // namespace rths::model
