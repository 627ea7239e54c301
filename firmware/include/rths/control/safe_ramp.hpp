#pragma once
// The ramp that takes one actuator home (to the safe position) after a trip or at the end of a
// run, inside the command envelope's velocity and acceleration limits (command_envelope.hpp):
//   1. brake: from the start rate v0 to rest at the acceleration limit a, over |v0| / a, moving
//      v0 |v0| / (2 a) on (at most v_max^2 / (2 a): 2.5 mm at the defaults);
//   2. half cosine from where it stopped to the safe position over
//        T = max(ramp_time, pi |d| / (2 v_max), pi sqrt(|d| / (2 a)))
//      so that its peak rate pi |d| / (2 T) and peak acceleration pi^2 |d| / (2 T^2) stay within the
//      limits. Neither phase steps in position or rate.
// Cost: O(1) per sample (one cosine); no heap.

#include <algorithm>
#include <cmath>

namespace rths::control {

class SafeRamp {
 public:
  // Precondition: velocity_limit > 0 and acceleration_limit > 0 (either may be infinite),
  // ramp_time_s >= 0.
  void begin(double start, double start_velocity, double safe, double ramp_time_s, double velocity_limit,
             double acceleration_limit) {
    start_ = start;
    v0_ = start_velocity;
    a_ = acceleration_limit;
    brake_s_ = std::isfinite(a_) ? std::abs(v0_) / a_ : 0.0;
    stop_ = position_braking(brake_s_);
    safe_ = safe;
    const double d = std::abs(safe_ - stop_);
    cosine_s_ = std::max({ramp_time_s, kPi * d / (2.0 * velocity_limit), kPi * std::sqrt(d / (2.0 * a_))});
  }

  // The command `elapsed` seconds after the ramp began (begin's start at 0).
  double at(double elapsed) const {
    if (elapsed <= 0.0) return start_;
    if (elapsed < brake_s_) return position_braking(elapsed);
    const double t = elapsed - brake_s_;
    if (!(cosine_s_ > 0.0) || t >= cosine_s_) return safe_;
    return stop_ + (safe_ - stop_) * 0.5 * (1.0 - std::cos(kPi * t / cosine_s_));
  }
  double duration_s() const { return brake_s_ + cosine_s_; }

 private:
  static constexpr double kPi = 3.14159265358979323846;
  double position_braking(double t) const {
    const double a = v0_ > 0.0 ? -a_ : a_;
    return start_ + v0_ * t + (t > 0.0 ? 0.5 * a * t * t : 0.0);
  }
  double start_ = 0.0, v0_ = 0.0, a_ = 1.0, brake_s_ = 0.0, stop_ = 0.0, safe_ = 0.0, cosine_s_ = 0.0;
};

}  // namespace rths::control
