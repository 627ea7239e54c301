#pragma once
// The actuator (or shaking table) that moves the specimen: it follows the command trajectory late
// by a pure delay, optionally through first- or third-order dynamics. Shared by the offline
// rig-mode emulation and rths-actuator.
//
// Reference. Command k, issued at time t_k, is to be reached at t_k + dt (one control tick later:
// the controller's targets are for the next tick). The command trajectory P(t) interpolates these
// breakpoints linearly; the actuator's reference is r(t) = P(t - tau(t)):
//   tau(t) = delay_s, or along a linear ramp from delay_s (at ramp_start_s) to ramp_end_delay_s
//   (at ramp_end_s) and held there; delay jitter moves each breakpoint later by a random amount
//   (|N(0, jitter_s)|, kept in time order). Before the first breakpoint the reference is at rest.
// Dynamics (the reference is what the servo loop tracks): model::Actuator
// (rths/model/actuator.hpp), the one actuator model of the model file and the analysis.
// Costs: command() amortised O(1) (one allocation, the breakpoint); reference() O(log n) in the
// breakpoints kept; position() and advance() O(1) per actuator, without allocating after the first
// call. forget_before() bounds the memory of a long run, and n.

#include <Eigen/Dense>
#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "rths/model/actuator.hpp"

namespace rths::sim {

using model::ActuatorDynamics;

// The dynamics (model::Actuator) plus what only an emulated run has: the delay, its ramp, jitter.
struct ActuatorModel : model::Actuator {
  double delay_s = 0.0;  // pure delay, >= 0
  // One delay per actuator when they differ (size: the actuator count); empty: delay_s for each.
  // The ramp and the jitter move every actuator's delay alike (by the ramp's change of delay_s).
  std::vector<double> delays_s;
  double ramp_start_s = 0.0, ramp_end_s = 0.0, ramp_end_delay_s = 0.0;  // delay ramp; off when end <= start
  double jitter_s = 0.0;             // standard deviation of the extra delay of each breakpoint
  std::uint32_t seed = 1;            // of the jitter
};

// Empty when the model is usable, else what is wrong (names the field).
std::string validate(const ActuatorModel& model);

class ServoActuator {
 public:
  // Precondition: validate(model) is empty, count >= 1, dt_s > 0, model.delays_s empty or of size count.
  ServoActuator(int count, double dt_s, const ActuatorModel& model);

  // Command c issued at t_s (to be reached at t_s + dt). Issue times must not decrease.
  void command(double t_s, const Eigen::VectorXd& c);
  // The delayed reference r(t) and its slope.
  void reference(double t_s, Eigen::VectorXd& r, Eigen::VectorXd& dr) const;
  // The actuators' positions and rates at t_s (between advance() calls: the state of the last one).
  void position(double t_s, Eigen::VectorXd& u, Eigen::VectorXd& du) const;
  // Advances the dynamics over [t_s, t_s + h] (nothing to do for a pure delay).
  void advance(double t_s, double h);
  // The delay in effect at t_s (the ramp; jitter not included): actuator 1's, and the table's.
  double delay_at(double t_s) const;
  // Actuator j's (0-based): delay_at() plus its offset from delay_s.
  double delay_at(double t_s, int j) const;
  // Moves the delay ramp (given in run time) onto this actuator's time axis: run time 0 is t_s.
  void start_ramp_at(double t_s) {
    model_.ramp_start_s += t_s;
    model_.ramp_end_s += t_s;
  }
  // Drops breakpoints no longer needed for references at times >= t_s.
  void forget_before(double t_s);
  std::size_t breakpoints() const { return points_.size(); }
  bool dynamic() const { return model_.dynamics != ActuatorDynamics::none; }

 private:
  // The interpolated command trajectory at time s (all actuators).
  void trajectory(double s, Eigen::VectorXd& r, Eigen::VectorXd& dr) const;
  struct Breakpoint {
    double t;
    Eigen::VectorXd c;
  };
  int n_;
  double dt_;
  ActuatorModel model_;
  std::deque<Breakpoint> points_;
  std::mt19937 rng_;
  std::normal_distribution<double> jitter_{0.0, 1.0};
  Eigen::VectorXd y_, v_, dy_;  // first order: y_; third order: valve v_, position y_, rate dy_
  // Scratch, sized on first use and reused, so that position() and advance() do not allocate
  // (they run in every sub-step of the specimen). Not state: one thread uses an actuator.
  mutable Eigen::VectorXd r_, dr_, rj_, drj_;
  struct Stages {
    Eigen::VectorXd v, y, dy, a1, b1, c1, a2, b2, c2, a3, b3, c3, a4, b4, c4;
  } stages_;
};

}  // namespace rths::sim
