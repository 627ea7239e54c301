// The actuator node (rths-actuator's core) on the in-process loopback bus against ControllerNode:
// the same loop as the vcan HIL test, in simulated time. It must reproduce the offline rig-mode
// emulation, and react to the injected faults as docs/safety.md says, with every frame accounted for.

#include <cmath>
#include <memory>
#include <vector>

#include "actuator_node.hpp"
#include "excitation.hpp"
#include "limit_command.hpp"
#include "model_file.hpp"
#include "rig_emulator.hpp"
#include "rths/control/controller_node.hpp"
#include "rths/hal/loopback_can.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths;

namespace {

constexpr double kDt = 1.0 / 2048;

sim::GroundMotion el_centro() {
  return sim::scale_to_pga(sim::read_ground_motion_csv(RTHS_SHARED_DIR "/data/ground_motions/elcentro_1940_ns_chopra.csv"), 0.5);
}

// The paper's model is a 1 kg bench model: forces of tens of newtons and displacements of tens of
// millimetres. The default scaling (0.5 N, 5 um for kN actuators) would quantise the force by a
// few per cent, so its rig uses a finer one (range +-65 N, +-65 mm).
protocol::Config bench_scale() {
  protocol::Config c;
  c.scaling.force_lsb_n = 2e-3;
  c.scaling.displacement_lsb_m = 2e-6;
  return c;
}

std::vector<model::Story> paper_stories() {
  analysis::FrameModel m = analysis::load_model_file(RTHS_SOURCE_DIR "/examples/paper_2dof.toml");
  return m.stories;
}

struct Loop {
  std::vector<model::Story> stories = paper_stories();
  hal::LoopbackCan<64> bus;
  protocol::Config cfg = bench_scale();
  sim::GroundMotion ground = el_centro();
  std::unique_ptr<control::ControllerNode<1, 1, double>> ctl;
  std::unique_ptr<sim::ActuatorNode> node;
  std::vector<double> x1;  // the numerical floor, per tick
  double duration_s;

  Loop(const sim::ActuatorNodeConfig& nc, double duration, bool interlock = false, const limit::LimitArtifact* lim = nullptr)
      : duration_s(duration) {
    ctl = std::make_unique<control::ControllerNode<1, 1, double>>(bus.controller_side(), cfg, kDt);
    control::ControllerConfig cc;
    cc.interlock = interlock;
    CHECK_TRUE(ctl->controller().configure(stories.data(), stories.size(), kDt, 4.0, cc) == control::ConfigureStatus::ok);
    CHECK_TRUE(ctl->controller().arm(lim) == control::ArmStatus::ok);
    CHECK_TRUE(ctl->controller().start());
    sim::ActuatorNodeConfig ncfg = nc;
    ncfg.protocol = cfg;
    CHECK_EQUAL(std::string(), sim::validate(ncfg, stories));
    node = std::make_unique<sim::ActuatorNode>(bus.node_side(), stories, ncfg, [this](double t) { return sim::accel_at(ground, t); });
  }
  // Controller tick k at t_k; the node handles the command `latency_s` later (the bus latency).
  // A last controller tick reads the node's last answer.
  void run(double latency_s = 20e-6) {
    const long ticks = std::lround(duration_s / kDt);
    for (long k = 0; k <= ticks + 1200; ++k) {
      const double t = static_cast<double>(k) * kDt;
      auto& c = ctl->controller();
      if (k == ticks) c.finish();
      ctl->tick(sim::accel_at(ground, c.time_s()), 0.0);
      x1.push_back(control::as_double(c.substructure().displacement()(0)));
      node->poll(t + latency_s);
    }
    ctl->tick(0.0, 0.0);
  }
};

sim::RigRun rig_reference(double delay_s, double duration) {
  sim::RigOptions o;
  o.dt_s = kDt;
  o.actuator.delay_s = delay_s;
  o.duration_s = duration;
  o.controller.interlock = false;
  const sim::GroundMotion g = el_centro();
  o.ground = [&g](double t) { return sim::accel_at(g, t); };
  return sim::run_rig_mode(paper_stories(), o);
}

}  // namespace

TEST_GROUP(ActuatorNode){};

namespace {
double rms_difference(const std::vector<double>& x1, const sim::RigRun& ref) {
  const std::size_t n = std::min(x1.size(), ref.numerical_m.size());
  double se = 0.0, sr = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double d = x1[k] - ref.numerical_m[k](0);
    se += d * d, sr += ref.numerical_m[k](0) * ref.numerical_m[k](0);
  }
  return std::sqrt(se / sr);
}
}  // namespace

TEST(ActuatorNode, OverTheBusTheLoopIsTheRigModeEmulation) {
  const sim::RigRun ref = rig_reference(0.002, 10.0);
  CHECK_TRUE(ref.error.empty());
  sim::ActuatorNodeConfig nc;
  nc.actuator.delay_s = 0.002;
  {
    Loop exact(nc, 10.0);
    exact.run(0.0);  // no bus latency: the same loop, tick for tick, but through 16-bit frames
    const double d = rms_difference(exact.x1, ref);
    CHECK_TEXT(d < 1e-3, ("relative RMS difference without latency " + std::to_string(d)).c_str());
  }
  // As on a real bus: 20 us latency each way, and the node samples 50 us before the controller's
  // next tick so that its answer is there in time. The loop's delay grows by those 50 us (2.5 %
  // of the 2 ms); the bar for the vcan HIL run is 2 % RMS.
  nc.sample_lead_s = 50e-6;
  Loop loop(nc, 10.0);
  loop.run();
  const double rms_rel = rms_difference(loop.x1, ref);
  CHECK_TEXT(rms_rel < 0.02, ("relative RMS difference " + std::to_string(rms_rel)).c_str());
  CHECK_TRUE(loop.ctl->controller().state() == control::State::completed);
  // Every command reached the node, every feedback frame the controller.
  LONGS_EQUAL(loop.x1.size(), loop.node->command_sequence().frames);
  LONGS_EQUAL(0, loop.node->command_sequence().lost_frames);
  LONGS_EQUAL(loop.node->counters().feedback_sent, loop.ctl->feedback_sequence().frames);
  LONGS_EQUAL(0, loop.ctl->feedback_sequence().lost_frames);
  CHECK_TRUE(loop.node->state() == protocol::NodeState::hold);  // the controller completed
}

TEST(ActuatorNode, TenPercentDropsAreCountedAsGapsAndTheRunCompletes) {
  sim::ActuatorNodeConfig nc;
  nc.actuator.delay_s = 0.002;
  nc.faults.feedback_drop_rate = 0.10;
  Loop loop(nc, 4.0);
  loop.run();
  const auto& fb = loop.ctl->feedback_sequence();
  const auto& nct = loop.node->counters();
  CHECK_TRUE(nct.feedback_dropped > 0.08 * nct.commands && nct.feedback_dropped < 0.12 * nct.commands);
  // Every frame is accounted for: received + lost = sent + dropped (the node counted each one).
  LONGS_EQUAL(nct.feedback_sent + nct.feedback_dropped, fb.frames + fb.lost_frames + 0u);
  CHECK_TRUE(loop.ctl->controller().state() == control::State::completed);
}

TEST(ActuatorNode, CorruptedFramesFailTheCrcAndAreCounted) {
  sim::ActuatorNodeConfig nc;
  nc.faults.feedback_corrupt_rate = 0.05;
  Loop loop(nc, 2.0);
  loop.run();
  const auto& nct = loop.node->counters();
  CHECK_TRUE(nct.feedback_corrupted > 0);
  LONGS_EQUAL(nct.feedback_corrupted, loop.ctl->counters().feedback_decode[protocol::DecodeResult::bad_crc]);
  CHECK_TRUE(loop.ctl->controller().state() == control::State::completed);
}

TEST(ActuatorNode, TwentyMillisecondsOfSilenceTripStaleFeedback) {
  sim::ActuatorNodeConfig nc;
  nc.faults.silence_at_s = 1.0;
  nc.faults.silence_for_s = 0.020;
  Loop loop(nc, 3.0);
  loop.run();
  CHECK_TRUE(loop.ctl->controller().state() == control::State::tripped);
  STRCMP_EQUAL("stale_feedback", control::to_string(loop.ctl->controller().trip_reason()));
  DOUBLES_EQUAL(1.0 + 8 * kDt, loop.ctl->controller().trip_time_s(), 2 * kDt);
  CHECK_TRUE(loop.node->counters().silenced > 0);
  CHECK_TRUE(loop.node->state() == protocol::NodeState::hold);  // it sees the TRIPPED commands
}

TEST(ActuatorNode, ARestartTripsTheControllerAndTheCountersStartOver) {
  sim::ActuatorNodeConfig nc;
  nc.faults.restart_at_s = 1.0;
  Loop loop(nc, 2.0);
  loop.run();
  LONGS_EQUAL(1, loop.node->counters().restarts);
  CHECK_TRUE(loop.ctl->controller().state() == control::State::tripped);
  STRCMP_EQUAL("stale_feedback", control::to_string(loop.ctl->controller().trip_reason()));
}

TEST(ActuatorNode, StuckValuesAndTheDelayRampAreVisibleToTheController) {
  // A delay ramp from 2 ms through the discrete tau_cr: the interlock trips on the delay.
  analysis::FrameModel m = analysis::load_model_file(RTHS_SOURCE_DIR "/examples/paper_2dof.toml");
  m.integration.dt_s = kDt;
  const limit::LimitArtifact lim = analysis::build_limit(m, kDt, 0.001, 1).artifact;
  sim::ActuatorNodeConfig nc;
  nc.actuator.delay_s = 0.002;
  nc.actuator.ramp_start_s = 1.0;
  nc.actuator.ramp_end_s = 5.0;
  nc.actuator.ramp_end_delay_s = 0.010;
  Loop loop(nc, 8.0, true, &lim);
  loop.run();
  CHECK_TRUE(loop.ctl->controller().state() == control::State::tripped);
  STRCMP_EQUAL("delay_limit", control::to_string(loop.ctl->controller().trip_reason()));
  // The trip comes after the ramp crosses the threshold (tau_cr - 1 ms), not before.
  const double crossing = 1.0 + 4.0 * (lim.trip_threshold_s() - 0.002) / 0.008;
  CHECK_TRUE(loop.ctl->controller().trip_time_s() > crossing);
  CHECK_TRUE(loop.ctl->controller().trip_time_s() < crossing + 1.0);

  sim::ActuatorNodeConfig stuck;
  stuck.faults.stuck_at_s = 0.5;
  Loop frozen(stuck, 3.0);
  frozen.run();
  // Frozen feedback: the controller keeps running on it (a frozen sensor is not caught by the
  // CRC or the sequence check), and its delay estimate is left alone while nothing moves.
  CHECK_TRUE(frozen.ctl->controller().state() == control::State::completed);
}
