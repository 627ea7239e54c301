#pragma once
// The controller's states, and why a test stopped (the ramp home is safe_ramp.hpp).

#include <cmath>
#include <cstdint>

namespace rths::control {

enum class State : std::uint8_t { idle, armed, running, completed, tripped };

enum class TripReason : std::uint8_t {
  none = 0,
  delay_limit,      // the residual loop delay stayed at or above tau_cr - margin
  energy_injection, // the interface kept injecting energy
  stroke_limit,     // the next command or a measured displacement beyond the stroke limit
  force_limit,      // a measured force beyond the force limit
  not_finite,       // NaN / infinity / saturated arithmetic in the loop
  stale_feedback,   // no fresh feedback frame for too many ticks
  deadline_overrun, // a tick took longer than its budget
  operator_stop,    // stop() while running
  ground_motion_underrun,  // the streamed ground motion ran dry for too many ticks
  node_fault,       // the actuator node flagged a fault in its feedback (sensor, limit, ...)
  bus_off,          // the controller's CAN port went bus-off: no command reaches the node
  velocity_limit,      // the next command moved faster than the envelope's velocity limit
  acceleration_limit,  // the next command broke the envelope's acceleration limit
  instability,      // the command-minus-target error grew at high frequency (chatter)
  frozen_sensor,    // a measured displacement stayed frozen while its command moved
};

inline const char* to_string(State s) {
  switch (s) {
    case State::idle: return "IDLE";
    case State::armed: return "ARMED";
    case State::running: return "RUNNING";
    case State::completed: return "COMPLETED";
    case State::tripped: return "TRIPPED";
  }
  return "?";
}

inline const char* to_string(TripReason r) {
  switch (r) {
    case TripReason::none: return "none";
    case TripReason::delay_limit: return "delay_limit";
    case TripReason::energy_injection: return "energy_injection";
    case TripReason::stroke_limit: return "stroke_limit";
    case TripReason::force_limit: return "force_limit";
    case TripReason::not_finite: return "not_finite";
    case TripReason::stale_feedback: return "stale_feedback";
    case TripReason::deadline_overrun: return "deadline_overrun";
    case TripReason::operator_stop: return "operator_stop";
    case TripReason::ground_motion_underrun: return "ground_motion_underrun";
    case TripReason::node_fault: return "node_fault";
    case TripReason::bus_off: return "bus_off";
    case TripReason::velocity_limit: return "velocity_limit";
    case TripReason::acceleration_limit: return "acceleration_limit";
    case TripReason::instability: return "instability";
    case TripReason::frozen_sensor: return "frozen_sensor";
  }
  return "?";
}

}  // namespace rths::control
