#pragma once
// Helpers of the ActuatorNode and FaultMatrix groups: the closed loop of the vcan HIL test in
// process and in simulated time, which is host_sim's bus loop (bus_loop.hpp: ControllerNode,
// the paper's numerical lower storey, and sim::ActuatorNode, the physical upper storey on a
// servo actuator, over a LoopbackCan), set up as the HIL test runs it: the paper's model at
// 2048 Hz under El Centro 0.5 g, the bench scaling, the controller's deadline one tick.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "paths.hpp"
#include "actuator_node.hpp"
#include "bus_loop.hpp"
#include "excitation.hpp"
#include "model_file.hpp"
#include "rig_emulator.hpp"

#include <CppUTest/TestHarness.h>

namespace rths::test {

constexpr double kLoopDt = 1.0 / 2048;

inline sim::GroundMotion el_centro_half_g() {
  return sim::scale_to_pga(sim::read_ground_motion_csv(rths::test::data_path("ground_motions/elcentro_1940_ns_chopra.csv")), 0.5);
}

// The paper's model is a 1 kg bench model: forces of tens of newtons and displacements of tens of
// millimetres. The default scaling (0.5 N, 5 um for kN actuators) would quantise the force by a
// few per cent, so its rig uses a finer one (range +-65 N, +-65 mm).
inline protocol::Config bench_scale() {
  protocol::Config c;
  c.scaling.force_lsb_n = 2e-3;
  c.scaling.displacement_lsb_m = 2e-6;
  return c;
}

inline std::vector<model::Story> paper_stories() {
  return analysis::load_model_file(rths::test::source_path("examples/paper_2dof.toml")).stories;
}

// The harness's faults as the HIL test has them: each tick reports 30 % of its period as its
// compute time (the controller's deadline is one tick).
struct LoopFaults : sim::BusLoopFaults {
  LoopFaults() { tick_duration_s = 0.3 * kLoopDt; }
};

struct Loop {
  using Bus = sim::BusLoop<1, 1>::Bus;
  sim::GroundMotion ground = el_centro_half_g();
  sim::BusLoop<1, 1> loop;
  Bus& bus;
  control::ControllerNode<1, 1, double>* ctl = nullptr;
  sim::ActuatorNode* node = nullptr;
  std::vector<double> x1;       // the numerical floor, per tick
  std::vector<double> command;  // the command sent, per tick
  long late_answers = 0;        // commands delivered at or after the controller's next tick

  // The node's settings and faults; its actuator and specimen_rk4_steps are the loop's. `tune`, when given,
  // changes the controller's settings after the defaults below (compensation, the envelope).
  Loop(const sim::ActuatorNodeConfig& nc, double duration, bool interlock = false, const limit::LimitArtifact* lim = nullptr,
       void (*tune)(control::ControllerConfig&) = nullptr)
      : loop(paper_stories(), options(nc, duration, interlock, lim, tune)), bus(loop.bus()) {
    CHECK_EQUAL(std::string(), loop.error());
    ctl = &loop.controller_node();
    node = &loop.actuator_node();
  }

  // The run, then the ramp home (rig mode's record length).
  void run(const LoopFaults& f = LoopFaults{}) {
    const sim::RigRun r = loop.run(f);
    CHECK_EQUAL(std::string(), r.error);
    for (const auto& v : r.numerical_m) x1.push_back(v(0));
    for (const auto& v : r.command_m) command.push_back(v(0));
    late_answers = loop.late_answers();
  }

 private:
  // The controller as rths-controller configures it: deadline = one tick.
  sim::BusOptions options(const sim::ActuatorNodeConfig& nc, double duration, bool interlock, const limit::LimitArtifact* lim,
                          void (*tune)(control::ControllerConfig&)) {
    sim::BusOptions o;
    o.rig.dt_s = kLoopDt;
    o.rig.lambda = 4.0;
    o.rig.actuator = nc.actuator;
    o.rig.specimen_rk4_steps = nc.specimen_rk4_steps;
    o.rig.duration_s = duration;
    o.rig.controller.interlock = interlock;
    o.rig.controller.actuator = nc.actuator;  // as rths-controller declares the model's [actuator]
    o.rig.controller.deadline_s = kLoopDt;
    o.rig.limit = lim;
    if (tune != nullptr) tune(o.rig.controller);
    o.rig.ground = [this](double t) { return sim::accel_at(ground, t); };
    o.protocol = bench_scale();
    o.node = nc;
    return o;
  }
};

inline sim::RigRun rig_reference(double delay_s, double duration) {
  sim::RigOptions o;
  o.dt_s = kLoopDt;
  o.actuator.delay_s = delay_s;
  o.duration_s = duration;
  o.controller.interlock = false;
  const sim::GroundMotion g = el_centro_half_g();
  o.ground = [&g](double t) { return sim::accel_at(g, t); };
  return sim::run_rig_mode(paper_stories(), o);
}

// RMS of (x1 - reference) over RMS of the reference, over the common length.
inline double rms_difference(const std::vector<double>& x1, const std::vector<double>& ref) {
  const std::size_t n = std::min(x1.size(), ref.size());
  double se = 0.0, sr = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double d = x1[k] - ref[k];
    se += d * d;
    sr += ref[k] * ref[k];
  }
  return std::sqrt(se / sr);
}

inline std::vector<double> numerical_floor(const sim::RigRun& r) {
  std::vector<double> x;
  x.reserve(r.numerical_m.size());
  for (const auto& v : r.numerical_m) x.push_back(v(0));
  return x;
}

}  // namespace rths::test

namespace rths::test {

// Every frame on the in-process bus is accounted for by a counter (docs/safety.md, "Fault matrix"):
//   each way: frames sent = frames received + dropped at the receiver + still queued;
//   controller: every frame it received decoded to some result, or was another message;
//   node: every frame it received was a command that decoded, a bad command, or another message;
//   feedback: the frames that decoded are the node's frames and duplicates minus those it
//             corrupted, and the corrupted ones are exactly the controller's bad-CRC count (when
//             nothing was dropped at the controller's receiver); each valid frame went through
//             the sequence check once.
// Feedback frames the node meant to send after the last one the controller received: a gap that
// no later frame has revealed to the sequence check yet (the run ended first).
inline std::uint32_t unrevealed_feedback_gap(Loop& l) {
  const std::uint8_t last_sent = static_cast<std::uint8_t>((l.node->next_feedback_counter() + 15) % 16);
  return static_cast<std::uint32_t>((last_sent - l.ctl->feedback_sequence_tracker().previous() + 16) % 16);
}

inline void check_every_frame_accounted(Loop& l) {
  auto& cs = l.bus.controller_side();
  auto& ns = l.bus.node_side();
  LONGS_EQUAL(cs.counters().sent, ns.counters().received + ns.counters().receive_dropped + static_cast<unsigned>(ns.pending()));
  LONGS_EQUAL(ns.counters().sent, cs.counters().received + cs.counters().receive_dropped + static_cast<unsigned>(cs.pending()));
  const auto& cc = l.ctl->counters();
  std::uint32_t decoded = 0;
  for (std::uint32_t n : cc.feedback_decode.by_result) decoded += n;
  LONGS_EQUAL(cs.counters().received, decoded + cc.foreign_frames);
  const auto& nc = l.node->counters();
  LONGS_EQUAL(ns.counters().received, nc.commands + nc.command_errors + nc.foreign_frames + nc.ignored_while_restarting);
  LONGS_EQUAL(0, nc.command_errors);
  const std::uint32_t ok = cc.feedback_decode[protocol::DecodeResult::ok];
  LONGS_EQUAL(ok, l.ctl->feedback_sequence().frames);
  if (cs.counters().receive_dropped == 0) {
    LONGS_EQUAL(nc.feedback_corrupted, cc.feedback_decode[protocol::DecodeResult::bad_crc]);
    LONGS_EQUAL(nc.feedback_sent + nc.feedback_duplicated - nc.feedback_corrupted, ok);
  }
}

}  // namespace rths::test
