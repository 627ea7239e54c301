#pragma once
// The command envelope: the stroke, velocity and acceleration every actuator command must stay
// within before it is sent. The controller checks each new command here; a command that breaks a
// limit is refused (never sent) and the controller trips, ramping home from the last command it
// did send (safe_ramp.hpp), so no ramp ever starts from a refused value.
//
// With c_k the new command and c_{k-1}, c_{k-2} the last two sent (both the position held before
// the run, after reset()):
//   stroke        |c_k| <= stroke_m
//   velocity      |c_k - c_{k-1}| / dt <= velocity_mps
//   acceleration  |c_k - 2 c_{k-1} + c_{k-2}| / dt^2 <= acceleration_mps2
// checked in that order (after finiteness), actuator by actuator; the verdict names the first
// limit broken and the actuator. Cost: O(R) per check; no heap.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace rths::control {

struct CommandEnvelopeConfig {
  double stroke_m = 0.1;             // |command|
  double velocity_mps = 1.0;         // |command rate|
  double acceleration_mps2 = 200.0;  // |command acceleration| (about 20 g)
};

// Empty when usable, else the setting that is wrong.
inline const char* check(const CommandEnvelopeConfig& c) {
  if (!(c.stroke_m > 0.0) || !std::isfinite(c.stroke_m)) return "the stroke limit (envelope.stroke_m) must be finite and > 0";
  if (!(c.velocity_mps > 0.0)) return "the velocity limit (envelope.velocity_mps) must be > 0";
  if (!(c.acceleration_mps2 > 0.0)) return "the acceleration limit (envelope.acceleration_mps2) must be > 0";
  return nullptr;
}

enum class EnvelopeLimit : std::uint8_t { none, not_finite, stroke, velocity, acceleration };

inline const char* to_string(EnvelopeLimit l) {
  switch (l) {
    case EnvelopeLimit::none: return "none";
    case EnvelopeLimit::not_finite: return "not_finite";
    case EnvelopeLimit::stroke: return "stroke";
    case EnvelopeLimit::velocity: return "velocity";
    case EnvelopeLimit::acceleration: return "acceleration";
  }
  return "?";
}

struct EnvelopeVerdict {
  EnvelopeLimit broken = EnvelopeLimit::none;
  int actuator = -1;  // 0-based; -1 when nothing is broken
  bool ok() const { return broken == EnvelopeLimit::none; }
};

template <int R>
class CommandEnvelope {
 public:
  using VecR = Eigen::Matrix<double, R, 1>;

  // Precondition: check(config) is empty and dt_s > 0.
  void configure(const CommandEnvelopeConfig& config, double dt_s) {
    cfg_ = config;
    dt_ = dt_s;
  }
  // The actuators hold `position` (the last two commands sent were both there).
  void reset(const VecR& position) {
    sent_ = position;
    before_ = position;
  }

  EnvelopeVerdict check(const VecR& c) const {
    for (int j = 0; j < R; ++j)
      if (!std::isfinite(c(j))) return {EnvelopeLimit::not_finite, j};
    for (int j = 0; j < R; ++j)
      if (std::abs(c(j)) > cfg_.stroke_m) return {EnvelopeLimit::stroke, j};
    for (int j = 0; j < R; ++j)
      if (std::abs(c(j) - sent_(j)) > cfg_.velocity_mps * dt_) return {EnvelopeLimit::velocity, j};
    for (int j = 0; j < R; ++j)
      if (std::abs(c(j) - 2.0 * sent_(j) + before_(j)) > cfg_.acceleration_mps2 * dt_ * dt_)
        return {EnvelopeLimit::acceleration, j};
    return {};
  }
  // Records c as sent (whether or not it passed check(): the trip ramp goes through here too).
  void record_sent(const VecR& c) {
    before_ = sent_;
    sent_ = c;
  }

  const VecR& last_sent() const { return sent_; }
  // Rate of the last command sent [m/s].
  VecR last_velocity() const { return (sent_ - before_) / dt_; }
  const CommandEnvelopeConfig& config() const { return cfg_; }

 private:
  CommandEnvelopeConfig cfg_{};
  double dt_ = 1.0;
  VecR sent_ = VecR::Zero(), before_ = VecR::Zero();
};

}  // namespace rths::control
