#include "servo_actuator.hpp"

#include <algorithm>
#include <cmath>

namespace rths::sim {

std::string validate(const ActuatorModel& m) {
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!finite_nonneg(m.delay_s)) return "actuator delay_s must be finite and >= 0";
  for (const double d : m.delays_s)
    if (!finite_nonneg(d)) return "actuator delays_s: each actuator's delay must be finite and >= 0";
  if (!finite_nonneg(m.jitter_s)) return "actuator jitter_s must be finite and >= 0";
  if (!std::isfinite(m.ramp_start_s) || !std::isfinite(m.ramp_end_s) || !finite_nonneg(m.ramp_end_delay_s))
    return "actuator delay ramp: times must be finite and the end delay >= 0";
  if (m.ramp_end_s > m.ramp_start_s && (m.ramp_end_delay_s - m.delay_s) / (m.ramp_end_s - m.ramp_start_s) >= 1.0)
    return "actuator delay ramp: the delay may not grow faster than 1 s/s (time would run backwards)";
  if (const char* e = model::check(m)) return e;
  return {};
}

ServoActuator::ServoActuator(int count, double dt_s, const ActuatorModel& model)
    : n_(count), dt_(dt_s), model_(model), rng_(model.seed),
      y_(Eigen::VectorXd::Zero(count)), v_(Eigen::VectorXd::Zero(count)), dy_(Eigen::VectorXd::Zero(count)) {
  points_.push_back({0.0, Eigen::VectorXd::Zero(count)});  // at rest until the first command is due
}

double ServoActuator::delay_at(double t) const {
  const ActuatorModel& m = model_;
  if (!(m.ramp_end_s > m.ramp_start_s) || t <= m.ramp_start_s) return m.delay_s;
  if (t >= m.ramp_end_s) return m.ramp_end_delay_s;
  return m.delay_s + (m.ramp_end_delay_s - m.delay_s) * (t - m.ramp_start_s) / (m.ramp_end_s - m.ramp_start_s);
}

double ServoActuator::delay_at(double t, int j) const {
  const double base = delay_at(t);
  return model_.delays_s.empty() ? base : base + (model_.delays_s[static_cast<std::size_t>(j)] - model_.delay_s);
}

void ServoActuator::command(double t_s, const Eigen::VectorXd& c) {
  double due = t_s + dt_;
  if (model_.jitter_s > 0.0) due += std::abs(jitter_(rng_)) * model_.jitter_s;
  due = std::max(due, points_.back().t);  // jitter never reorders breakpoints
  points_.push_back({due, c});
}

void ServoActuator::reference(double t_s, Eigen::VectorXd& r, Eigen::VectorXd& dr) const {
  if (model_.delays_s.empty()) {
    trajectory(t_s - delay_at(t_s), r, dr);
    return;
  }
  // Each actuator at its own delay: its component of the trajectory at its own time.
  r.resize(n_);
  dr.resize(n_);
  for (int j = 0; j < n_; ++j) {
    trajectory(t_s - delay_at(t_s, j), rj_, drj_);
    r(j) = rj_(j);
    dr(j) = drj_(j);
  }
}

void ServoActuator::trajectory(double s, Eigen::VectorXd& r, Eigen::VectorXd& dr) const {
  // The segment that ends at or after s: at a breakpoint itself the slope is the one arriving
  // there, so that no delay and a tiny one give the same rate (with no delay every tick's sample
  // falls on the newest breakpoint, and a zero slope there would drop the specimen's damping force).
  auto it = std::lower_bound(points_.begin(), points_.end(), s, [](const Breakpoint& b, double v) { return b.t < v; });
  // A time an ulp past the newest breakpoint (t + dt rounded the other way) is at it.
  if (it == points_.end() && points_.size() >= 2 && s - points_.back().t <= 1e-9 * dt_) --it;
  if (it == points_.begin()) {
    r = points_.front().c;
    dr = Eigen::VectorXd::Zero(n_);
    return;
  }
  if (it == points_.end()) {  // past the newest command: it is held
    r = points_.back().c;
    dr = Eigen::VectorXd::Zero(n_);
    return;
  }
  const Breakpoint& b = *it;
  const Breakpoint& a = *(it - 1);
  const double span = b.t - a.t;
  if (!(span > 0.0)) {
    r = b.c;
    dr = Eigen::VectorXd::Zero(n_);
    return;
  }
  dr = (b.c - a.c) / span;
  r = a.c + (s - a.t) * dr;
}

void ServoActuator::position(double t_s, Eigen::VectorXd& u, Eigen::VectorXd& du) const {
  switch (model_.dynamics) {
    case ActuatorDynamics::none: reference(t_s, u, du); return;
    case ActuatorDynamics::first_order:
      reference(t_s, r_, dr_);
      u = y_;
      du = (r_ - y_) / model_.time_constant_s;
      return;
    case ActuatorDynamics::third_order:
      u = y_;
      du = dy_;
      return;
  }
}

void ServoActuator::advance(double t_s, double h) {
  if (model_.dynamics == ActuatorDynamics::none) return;
  const Eigen::VectorXd& r = r_;
  reference(t_s + h / 2, r_, dr_);  // explicit midpoint in the reference
  const double T = model_.time_constant_s;
  if (model_.dynamics == ActuatorDynamics::first_order) {
    y_ += h * (r - y_) / T;
    return;
  }
  // Third order, RK4 on (valve v, position y, rate dy) with the reference held at the midpoint.
  const double wn = 2.0 * M_PI * model_.natural_frequency_hz, z = model_.damping_ratio;
  auto f = [&](const Eigen::VectorXd& v, const Eigen::VectorXd& y, const Eigen::VectorXd& dy, Eigen::VectorXd& fv,
               Eigen::VectorXd& fy, Eigen::VectorXd& fdy) {
    fv = (r - v) / T;
    fy = dy;
    fdy = wn * wn * (v - y) - 2.0 * z * wn * dy;
  };
  Stages& s = stages_;
  auto stage_state = [&](double w, const Eigen::VectorXd& kv, const Eigen::VectorXd& ky, const Eigen::VectorXd& kdy) {
    s.v = v_ + w * kv;
    s.y = y_ + w * ky;
    s.dy = dy_ + w * kdy;
  };
  f(v_, y_, dy_, s.a1, s.b1, s.c1);
  stage_state(h / 2, s.a1, s.b1, s.c1);
  f(s.v, s.y, s.dy, s.a2, s.b2, s.c2);
  stage_state(h / 2, s.a2, s.b2, s.c2);
  f(s.v, s.y, s.dy, s.a3, s.b3, s.c3);
  stage_state(h, s.a3, s.b3, s.c3);
  f(s.v, s.y, s.dy, s.a4, s.b4, s.c4);
  v_ += h / 6 * (s.a1 + 2 * s.a2 + 2 * s.a3 + s.a4);
  y_ += h / 6 * (s.b1 + 2 * s.b2 + 2 * s.b3 + s.b4);
  dy_ += h / 6 * (s.c1 + 2 * s.c2 + 2 * s.c3 + s.c4);
}

void ServoActuator::forget_before(double t_s) {
  // Keep the breakpoint at or before the earliest reference time still needed, and all after it.
  double spread = 0.0;  // the largest per-actuator offset
  for (const double d : model_.delays_s) spread = std::max(spread, d - model_.delay_s);
  const double max_delay = std::max({model_.delay_s, model_.ramp_end_delay_s}) + spread + 10.0 * model_.jitter_s + dt_;
  const double keep_from = t_s - max_delay;
  while (points_.size() > 2 && points_[1].t <= keep_from) points_.pop_front();
}

}  // namespace rths::sim
