#pragma once
// The delay interlocks: each trips when its condition holds for confirm_s. Disarmed (no limit
// artifact) neither trips.
//   DelayInterlock      the residual loop delay (the delay estimator's numerical target ->
//                       measured displacement) at or above the limit's threshold (tau_cr - margin)
//   DelayBandInterlock  the actuator's pure delay, as estimated (command -> measured, less the
//                       dynamics' low-frequency lag: model::low_frequency_lag_s), outside every
//                       stable interval of the limit, with the margin inside each edge
//                       (limit::interval_holding). With compensation the residual stays near zero
//                       whatever the actuator does; this one sees the delay the analysis scanned.
// With a limit that holds a threshold per actuator (limit::LimitArtifact::per_actuator()), each
// actuator's estimates are checked against its own: the residual against trip_threshold_s(j), the
// pure delay below actuator_tau_s[j] less the margin.
// Both report a trip as TripReason::delay_limit. Cost: O(1) and O(intervals) per tick and actuator;
// no heap.

#include <array>
#include <cmath>

#include "rths/limit/limit_artifact.hpp"

namespace rths::control {

// A condition that must hold on confirm consecutive ticks.
class SustainedCondition {
 public:
  // Precondition: confirm_s >= 0, dt_s > 0.
  void configure(double confirm_s, double dt_s) {
    confirm_ticks_ = static_cast<long>(std::ceil(confirm_s / dt_s - 1e-9));
    if (confirm_ticks_ < 1) confirm_ticks_ = 1;
  }
  void reset() { ticks_ = 0; }
  // One tick. True once the condition has held confirm ticks in a row.
  bool update(bool holds) {
    if (!holds) {
      ticks_ = 0;
      return false;
    }
    return ++ticks_ >= confirm_ticks_;
  }

 private:
  long confirm_ticks_ = 1;
  long ticks_ = 0;
};

class DelayInterlock {
 public:
  // Precondition: confirm_s >= 0, dt_s > 0.
  void configure(double confirm_s, double dt_s) { sustained_.configure(confirm_s, dt_s); }
  // One threshold for every actuator.
  void arm(double threshold_s) {
    threshold_s_ = threshold_s;
    thresholds_.fill(threshold_s);
    armed_ = true;
  }
  // The limit's thresholds, one per actuator when it holds them (trip_threshold_s(j)).
  // Precondition: check_for_arming(limit, ...) == ArmCheck::ok.
  void arm(const limit::LimitArtifact& limit) {
    threshold_s_ = limit.trip_threshold_s();
    for (int j = 0; j < limit::kMaxActuators; ++j) thresholds_[static_cast<std::size_t>(j)] = limit.trip_threshold_s(j);
    armed_ = true;
  }
  void disarm() { armed_ = false; }
  void reset() { sustained_.reset(); }

  // Whether actuator j's residual estimate is at or above its threshold. False when disarmed.
  // Precondition: 0 <= j < limit::kMaxActuators.
  bool exceeded(int j, double residual_delay_s) const {
    return armed_ && residual_delay_s >= thresholds_[static_cast<std::size_t>(j)];
  }
  // One tick with the residual delay estimate against the one threshold. True: trip.
  bool update(double residual_delay_s) { return sustained_.update(armed_ && residual_delay_s >= threshold_s_); }
  // One tick: whether any actuator's estimate was exceeded(). True: trip.
  bool update_any(bool any_exceeded) { return sustained_.update(armed_ && any_exceeded); }
  bool armed() const { return armed_; }
  // The smallest threshold (the one threshold without per-actuator ones); 0 when disarmed.
  double threshold_s() const { return armed_ ? threshold_s_ : 0.0; }
  // Precondition: 0 <= j < limit::kMaxActuators.
  double threshold_s(int j) const { return armed_ ? thresholds_[static_cast<std::size_t>(j)] : 0.0; }

 private:
  double threshold_s_ = 0.0;
  std::array<double, limit::kMaxActuators> thresholds_{};
  bool armed_ = false;
  SustainedCondition sustained_;
};

class DelayBandInterlock {
 public:
  // Precondition: confirm_s >= 0, dt_s > 0.
  void configure(double confirm_s, double dt_s) { sustained_.configure(confirm_s, dt_s); }
  // Copies the limit's intervals and margin. lag_s: the actuator dynamics' low-frequency lag,
  // taken off every estimate. Precondition: check_for_arming(limit, ...) == ArmCheck::ok.
  void arm(const limit::LimitArtifact& limit, double lag_s) {
    intervals_ = limit.stable_intervals;
    count_ = limit.interval_count;
    margin_s_ = limit.margin_s;
    lag_s_ = lag_s;
    per_actuator_ = limit.per_actuator();
    actuator_tau_s_ = limit.actuator_tau_s;
    armed_ = true;
  }
  void disarm() { armed_ = false; }
  void reset() { sustained_.reset(); }

  // Whether an actuator delay estimate (command -> measured) lies in a stable interval. True
  // when disarmed.
  bool holds(double actuator_delay_estimate_s) const {
    return !armed_ || limit::interval_holding(intervals_.data(), count_, margin_s_, actuator_delay_estimate_s - lag_s_) >= 0;
  }
  // Actuator j's estimate: below its own edge less the margin with per-actuator thresholds, else
  // holds(). Precondition: 0 <= j < limit::kMaxActuators.
  bool holds(int j, double actuator_delay_estimate_s) const {
    if (!armed_ || !per_actuator_) return holds(actuator_delay_estimate_s);
    return actuator_delay_estimate_s - lag_s_ < actuator_tau_s_[static_cast<std::size_t>(j)] - margin_s_;
  }
  // One tick: whether every actuator's estimate held (holds()). True: trip.
  bool update(bool all_hold) { return sustained_.update(armed_ && !all_hold); }
  bool armed() const { return armed_; }

 private:
  std::array<limit::DelayInterval, limit::kMaxStableIntervals> intervals_{};
  int count_ = 0;
  double margin_s_ = 0.0, lag_s_ = 0.0;
  bool per_actuator_ = false;
  std::array<double, limit::kMaxActuators> actuator_tau_s_{};
  bool armed_ = false;
  SustainedCondition sustained_;
};

}  // namespace rths::control
