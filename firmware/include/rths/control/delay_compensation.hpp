#pragma once
// Actuator delay compensation: the command sent now is the target extrapolated tau_c ahead, so
// that the actuator, tau late, reaches the target on time (Horiuchi's polynomial extrapolation).
//
// Order p uses the last p + 1 targets t_n, t_{n-1}, ... (equally spaced) and the Lagrange weights
//   w_j(s) = prod_{m != j} (s + m) / (m - j),   s = tau_c / dt,
// so x(t_n + tau_c) ~ sum_j w_j x_{n-j}. Order 0 is no compensation beyond holding.
// Modes: none; polynomial with a configured tau_c; adaptive, where tau_c follows the online
// estimate of the actuator delay (DelayEstimator) each tick.
// Cost: O(p R) per tick, weights recomputed in O(p^2) when tau_c changes. No heap.

#include <Eigen/Core>
#include <array>

#include "rths/control/history.hpp"
#include "rths/model/compensation.hpp"

namespace rths::control {

using model::CompensationMode;  // none, polynomial, adaptive (rths/model/compensation.hpp)

inline constexpr int kMaxExtrapolationOrder = 3;

// Lagrange extrapolation weights for order p (0..3) at s samples ahead.
inline std::array<double, kMaxExtrapolationOrder + 1> extrapolation_weights(int order, double s) {
  std::array<double, kMaxExtrapolationOrder + 1> w{};
  for (int j = 0; j <= order; ++j) {
    double v = 1.0;
    for (int m = 0; m <= order; ++m)
      if (m != j) v *= (s + m) / static_cast<double>(m - j);
    w[static_cast<std::size_t>(j)] = v;
  }
  return w;
}

template <int R, typename Scalar>
class DelayCompensator {
 public:
  using VecR = Eigen::Matrix<Scalar, R, 1>;

  // Preconditions: 0 <= order <= 3, dt > 0, tau_c >= 0.
  void configure(CompensationMode mode, int order, double dt_s, double tau_c_s) {
    mode_ = mode;
    order_ = mode == CompensationMode::none ? 0 : order;
    dt_ = dt_s;
    set_delay(mode == CompensationMode::none ? 0.0 : tau_c_s);
    targets_.clear();
  }

  // Adaptive mode: the delay to compensate, from the estimator (ignored in other modes).
  void track_delay(double tau_s) {
    if (mode_ == CompensationMode::adaptive && tau_s != tau_c_) set_delay(tau_s);
  }

  // The command for this tick from the newest target.
  VecR command(const VecR& target) {
    targets_.push(target);
    if (order_ == 0 || targets_.size() <= order_) return target;  // not enough history yet
    VecR out = VecR::Zero();
    for (int j = 0; j <= order_; ++j) out += targets_.at(j) * Scalar(weights_[static_cast<std::size_t>(j)]);
    return out;
  }

  double compensated_delay_s() const { return tau_c_; }
  CompensationMode mode() const { return mode_; }
  int order() const { return order_; }

 private:
  void set_delay(double tau_s) {
    tau_c_ = tau_s;
    weights_ = extrapolation_weights(order_, tau_s / dt_);
  }

  CompensationMode mode_ = CompensationMode::none;
  int order_ = 0;
  double dt_ = 1.0;
  double tau_c_ = 0.0;
  std::array<double, kMaxExtrapolationOrder + 1> weights_{};
  History<VecR, kMaxExtrapolationOrder + 1> targets_;
};

}  // namespace rths::control
