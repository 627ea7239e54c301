#pragma once
// Sensor plausibility: a displacement sensor that freezes while the command moves. A stuck value
// passes the CRC and the sequence checks (the node keeps sending it), so the controller watches
// the signal itself: when an actuator's measured displacement has stayed within tolerance_m of
// one value for at least window_s while its command travelled travel_m or more (max - min), the
// sensor, its conditioning or the actuator is not doing what it reports.
// window_s must exceed the actuator's delay (a healthy actuator starts moving that late), and
// travel_m the command's motion over that delay at the start of a run.
// Cost: O(R) per tick; no heap.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace rths::control {

struct FrozenSensorConfig {
  double window_s = 0.1;    // frozen at least this long ...
  double travel_m = 1e-3;   // ... while the command moved this far
  double tolerance_m = 0.0; // "frozen": within this of one value (0: the very same value)
};

// Empty when usable, else the setting that is wrong.
inline const char* check(const FrozenSensorConfig& c) {
  if (!(c.window_s > 0.0)) return "frozen_sensor.window_s must be > 0";
  if (!(c.travel_m > 0.0)) return "frozen_sensor.travel_m must be > 0";
  if (!(c.tolerance_m >= 0.0)) return "frozen_sensor.tolerance_m must be >= 0";
  return nullptr;
}

template <int R>
class FrozenSensorMonitor {
 public:
  using VecR = Eigen::Matrix<double, R, 1>;

  // Precondition: check(config) is empty, dt_s > 0.
  void configure(const FrozenSensorConfig& config, double dt_s) {
    cfg_ = config;
    window_ticks_ = std::max(1L, std::lround(config.window_s / dt_s));
  }
  void reset() { started_ = false; }

  // One tick: the measured displacement and the command sent last tick. True: trip (actuator()).
  bool update(const VecR& measured, const VecR& command) {
    if (!started_) {
      for (int j = 0; j < R; ++j) restart(j, measured(j), command(j));
      started_ = true;
      return false;
    }
    bool trip = false;
    for (int j = 0; j < R; ++j) {
      Track& s = track_[j];
      if (!(std::abs(measured(j) - s.value) <= cfg_.tolerance_m)) {
        restart(j, measured(j), command(j));
        continue;
      }
      ++s.ticks;
      s.command_min = std::min(s.command_min, command(j));
      s.command_max = std::max(s.command_max, command(j));
      if (s.ticks >= window_ticks_ && s.command_max - s.command_min >= cfg_.travel_m && !trip) {
        trip = true;
        actuator_ = j;
      }
    }
    return trip;
  }
  int actuator() const { return actuator_; }

 private:
  struct Track {
    double value = 0.0;  // the value the sensor has held since `ticks` ticks
    long ticks = 0;
    double command_min = 0.0, command_max = 0.0;
  };
  void restart(int j, double value, double command) { track_[j] = {value, 0, command, command}; }

  FrozenSensorConfig cfg_{};
  long window_ticks_ = 1;
  Track track_[R] = {};
  bool started_ = false;
  int actuator_ = -1;
};

}  // namespace rths::control
