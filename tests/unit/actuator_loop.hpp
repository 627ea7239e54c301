#pragma once
// The closed loop of the vcan HIL test, in process and in simulated time: ControllerNode (the
// paper's numerical lower storey) and sim::ActuatorNode (the physical upper storey on a servo
// actuator) over a LoopbackCan. Used by the ActuatorNode and FaultMatrix groups.
//
// Time line of one tick k (t_k = k dt): the controller ticks (reads the feedback that has arrived,
// sends the command), then the node handles that command `latency_s` (+ jitter) later and answers
// at once. A node that is late past t_{k+1} answers after the controller's next tick (jitter).

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "paths.hpp"
#include "actuator_node.hpp"
#include "excitation.hpp"
#include "model_file.hpp"
#include "rig_emulator.hpp"
#include "rths/control/controller_node.hpp"
#include "rths/hal/loopback_can.hpp"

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

// What the harness itself does to the loop (the node's own faults are in ActuatorNodeConfig).
struct LoopFaults {
  double latency_s = 20e-6;      // bus latency, command to node
  double jitter_s = 0.0;         // extra latency per command, uniform in [0, jitter_s]
  std::uint32_t jitter_seed = 3;
  double tick_duration_s = 0.3 * kLoopDt;  // what the HAL reports for each tick ...
  double overrun_at_s = -1.0;              // ... except the tick at this time, which took
  double overrun_duration_s = 0.0;         // this long
  double bus_off_at_s = -1.0;    // the controller's port is bus-off from this time ...
  double bus_off_for_s = 0.0;    // ... for this long, then recovers
};

struct Loop {
  using Bus = hal::LoopbackCan<64>;
  std::vector<model::Story> stories = paper_stories();
  Bus bus;
  protocol::Config cfg = bench_scale();
  sim::GroundMotion ground = el_centro_half_g();
  std::unique_ptr<control::ControllerNode<1, 1, double>> ctl;
  std::unique_ptr<sim::ActuatorNode> node;
  std::vector<double> x1;       // the numerical floor, per tick
  std::vector<double> command;  // the command sent, per tick
  double duration_s;
  long late_answers = 0;        // node answers that came after the controller's next tick

  // The controller is configured as rths-controller does it: deadline = one tick.
  Loop(const sim::ActuatorNodeConfig& nc, double duration, bool interlock = false, const limit::LimitArtifact* lim = nullptr)
      : duration_s(duration) {
    ctl = std::make_unique<control::ControllerNode<1, 1, double>>(bus.controller_side(), cfg, kLoopDt);
    control::ControllerConfig cc;
    cc.interlock = interlock;
    cc.deadline_s = kLoopDt;
    CHECK_TRUE(ctl->controller().configure(stories.data(), stories.size(), kLoopDt, 4.0, cc) == control::ConfigureStatus::ok);
    CHECK_TRUE(ctl->controller().arm(lim) == control::ArmStatus::ok);
    CHECK_TRUE(ctl->controller().start());
    sim::ActuatorNodeConfig ncfg = nc;
    ncfg.protocol = cfg;
    CHECK_EQUAL(std::string(), sim::validate(ncfg, stories));
    node = std::make_unique<sim::ActuatorNode>(bus.node_side(), stories, ncfg, [this](double t) { return sim::accel_at(ground, t); });
  }

  // The run, then 1200 ticks (0.59 s) for the ramp home; a last controller tick reads the node's
  // last answer.
  void run(const LoopFaults& f = LoopFaults{}) {
    std::mt19937 rng(f.jitter_seed);
    std::uniform_real_distribution<double> jitter(0.0, f.jitter_s);
    std::deque<double> polls;  // node poll times still to come (CAN keeps the order: monotonic)
    double last_poll = 0.0;
    const long ticks = std::lround(duration_s / kLoopDt);
    for (long k = 0; k <= ticks + 1200; ++k) {
      const double t = static_cast<double>(k) * kLoopDt;
      while (!polls.empty() && polls.front() < t) {  // answers due before this tick
        node->poll(polls.front());
        polls.pop_front();
      }
      auto& c = ctl->controller();
      if (k == ticks) c.finish();
      bus.controller_side().set_bus_off(f.bus_off_at_s >= 0.0 && t >= f.bus_off_at_s && t < f.bus_off_at_s + f.bus_off_for_s);
      const bool overrun = f.overrun_at_s >= 0.0 && std::abs(t - f.overrun_at_s) < 0.5 * kLoopDt;
      const control::TickOutput<1> out =
          ctl->tick(sim::accel_at(ground, c.time_s()), overrun ? f.overrun_duration_s : f.tick_duration_s);
      x1.push_back(control::as_double(c.substructure().displacement()(0)));
      command.push_back(control::as_double(out.command_m(0)));
      const double p = std::max(last_poll, t + f.latency_s + (f.jitter_s > 0.0 ? jitter(rng) : 0.0));
      if (p >= t + kLoopDt) ++late_answers;
      polls.push_back(p);
      last_poll = p;
    }
    for (double p : polls) node->poll(p);
    bus.controller_side().set_bus_off(false);
    ctl->tick(0.0, f.tick_duration_s);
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
    se += d * d, sr += ref[k] * ref[k];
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
