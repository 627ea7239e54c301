#pragma once
// What one tick of the controller on the bus (control::ControllerNode) gives the evaluation
// (run_evaluation.hpp): the same samples whether the tick ran on the rig (rths-controller) or in
// the replay of its CAN log (log_replay.hpp). Host code: the vectors are reserved up front, so a
// real-time loop that records no more than `expected_ticks` does not allocate.

#include <cstddef>
#include <limits>
#include <vector>

#include "rths/control/controller_node.hpp"
#include "rths/control/scalar.hpp"
#include "rths/model/story.hpp"
#include "run_evaluation.hpp"

namespace rths::sim {

class ControllerRecorder {
 public:
  // The floors of `stories` (numerical ones from the controller's substructure; a physical floor
  // is not on the bus and stays NaN), `actuators` series of target, command and measured.
  ControllerRecorder(const std::vector<model::Story>& stories, int actuators, std::size_t expected_ticks, double dt_s)
      : dt_(dt_s) {
    run_.interfaces = imposed_floors(stories);
    for (std::size_t i = 0; i < stories.size(); ++i)
      if (stories[i].mass_from == model::Substructure::numerical) numerical_.push_back(i);
    run_.floors_m.assign(stories.size(), {});
    run_.actuators.assign(static_cast<std::size_t>(actuators), {});
    for (auto& f : run_.floors_m) f.reserve(expected_ticks);
    for (auto& a : run_.actuators)
      for (auto* v : {&a.target_m, &a.command_m, &a.measured_m, &a.delay_estimate_s}) v->reserve(expected_ticks);
    for (auto* v : {&run_.time_s, &run_.ground_accel_mps2, &run_.energy_injected_J, &run_.energy_window_ratio})
      v->reserve(expected_ticks);
  }

  // After a tick: the time is the tick's index since the first recorded one times dt (the rig
  // emulation's). `command_m` is what was sent.
  template <class Node, int R>
  void record(Node& node, const Eigen::Matrix<double, R, 1>& command_m) {
    auto& ctl = node.controller();
    run_.time_s.push_back(static_cast<double>(run_.time_s.size()) * dt_);
    run_.ground_accel_mps2.push_back(node.last_input().ground_accel_mps2);
    for (std::size_t f = 0; f < run_.floors_m.size(); ++f) run_.floors_m[f].push_back(kNaN);
    for (std::size_t i = 0; i < numerical_.size(); ++i)
      run_.floors_m[numerical_[i]].back() = control::as_double(ctl.substructure().displacement()(static_cast<Eigen::Index>(i)));
    const Eigen::Matrix<double, R, 1> target = ctl.last_target();
    for (int j = 0; j < R; ++j) {
      RunRecord::Actuator& a = run_.actuators[static_cast<std::size_t>(j)];
      a.target_m.push_back(target(j));
      a.command_m.push_back(command_m(j));
      a.measured_m.push_back(node.last_input().measured_displacement_m(j));
      a.delay_estimate_s.push_back(ctl.actuator_delay_s(j));
    }
    run_.energy_injected_J.push_back(ctl.energy_indicator().injected_J());
    run_.energy_window_ratio.push_back(ctl.energy_indicator().last_window_ratio());
  }

  std::size_t samples() const { return run_.time_s.size(); }
  // The record so far; the caller sets the trip and the reference (set_reference).
  RunRecord& run() { return run_; }

 private:
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double dt_;
  std::vector<std::size_t> numerical_;  // the floors the substructure's DOFs are, in order
  RunRecord run_;
};

}  // namespace rths::sim
