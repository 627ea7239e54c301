// The fault matrix (issue 6): each fault of docs/safety.md "Fault matrix", injected into the
// closed loop of the vcan HIL test (ControllerNode + ActuatorNode over the in-process bus, the
// paper's 2-DOF model at 2048 Hz under El Centro 0.5 g, 2 ms actuator delay), with the reaction
// the document promises asserted, and every frame of every run accounted for
// (test::check_every_frame_accounted plus the sequence counts of each case).

#include <algorithm>
#include <cmath>
#include <string>

#include "paths.hpp"
#include "actuator_loop.hpp"
#include "limit_command.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths;
using test::kLoopDt;
using test::Loop;
using test::LoopFaults;

namespace {

sim::ActuatorNodeConfig two_ms() {
  sim::ActuatorNodeConfig nc;
  nc.actuator.delay_s = 0.002;
  return nc;
}

limit::LimitArtifact paper_limit() {
  analysis::FrameModel m = analysis::load_model_file(rths::test::source_path("examples/paper_2dof.toml"));
  m.integration.dt_s = kLoopDt;
  return analysis::build_limit(m, kLoopDt, 0.001, 1).artifact;
}

// The same run without the fault: what the faulty runs are compared with.
std::vector<double> fault_free_x1() {
  Loop l(two_ms(), 4.0);
  l.run();
  return l.x1;
}

void check_trip(Loop& l, const char* reason, double at_s, double within_s) {
  const auto& c = l.ctl->controller();
  CHECK_TRUE(c.state() == control::State::tripped);
  STRCMP_EQUAL(reason, control::to_string(c.trip_reason()));
  DOUBLES_EQUAL(at_s, c.trip_time_s(), within_s);
  // The node saw the TRIPPED commands (the ramp home) and holds.
  CHECK_TRUE(l.node->controller_state() == protocol::ControllerState::tripped);
}

void check_drops(double rate, double max_rms) {
  sim::ActuatorNodeConfig nc = two_ms();
  nc.faults.feedback_drop_rate = rate;
  Loop l(nc, 4.0);
  l.run();
  const auto& n = l.node->counters();
  const auto& fb = l.ctl->feedback_sequence();
  // The drops happened at the rate asked for (binomial, n ~ 9400: within 30 %).
  const double expected = rate * n.commands;
  CHECK_TRUE(n.feedback_dropped > 0.7 * expected && n.feedback_dropped < 1.3 * expected);
  // Each drop is a gap in the feedback counter: lost = dropped, exactly (counting the drops after
  // the last frame received, which no later frame revealed).
  LONGS_EQUAL(n.feedback_dropped, fb.lost_frames + test::unrevealed_feedback_gap(l));
  LONGS_EQUAL(0, fb.repeated);
  test::check_every_frame_accounted(l);
  // No trip: it takes 8 consecutive drops (probability rate^8 per tick) to trip stale_feedback.
  CHECK_TRUE(l.ctl->controller().state() == control::State::completed);
  const double d = test::rms_difference(l.x1, fault_free_x1());
  CHECK_TEXT(d < max_rms, ("relative RMS difference from the fault-free run " + std::to_string(d)).c_str());
}

}  // namespace

TEST_GROUP(FaultMatrix){};

// 1, 5 and 20 % of the feedback frames lost. The loop runs on the last feedback for the lost
// ticks, which adds on average rate/(1-rate) ticks of delay. The bounds on the difference from
// the fault-free run are the measured ones (0.018 %, 0.15 %, 0.76 % RMS) with 2 x headroom.
TEST(FaultMatrix, OnePercentFeedbackDrops) { check_drops(0.01, 0.0004); }
TEST(FaultMatrix, FivePercentFeedbackDrops) { check_drops(0.05, 0.003); }
TEST(FaultMatrix, TwentyPercentFeedbackDrops) { check_drops(0.20, 0.015); }

// Node-side latency jitter of 0 to 0.6 ms: about a fifth of the answers arrive after the
// controller's next tick (2152 of about 9400 here). That tick runs on the last feedback, and the next
// one takes the newer of two frames (superseded). Nothing is lost, nothing trips. The jitter adds
// 0.3 ms to the loop delay on average: the response differs from the fault-free run by 4.7 %
// RMS (measured; bound 7 %).
TEST(FaultMatrix, DelayJitterIsAbsorbedWithoutTripOrLoss) {
  const limit::LimitArtifact lim = paper_limit();
  Loop l(two_ms(), 4.0, true, &lim);
  LoopFaults f;
  f.jitter_s = 0.0006;
  l.run(f);
  CHECK_TRUE(l.late_answers > 1000);
  const auto& fb = l.ctl->feedback_sequence();
  LONGS_EQUAL(0, fb.lost_frames);
  LONGS_EQUAL(l.node->counters().feedback_sent, fb.frames);
  CHECK_TRUE(l.ctl->counters().superseded_feedback > 0);
  test::check_every_frame_accounted(l);
  CHECK_TRUE(l.ctl->controller().state() == control::State::completed);
  const double d = test::rms_difference(l.x1, fault_free_x1());
  CHECK_TEXT(d < 0.07, ("relative RMS difference from the fault-free run " + std::to_string(d)).c_str());
}

// A delay ramp from 2 ms through the discrete tau_cr (6.2 ms) to 10 ms over 4 s, interlock on: it
// trips delay_limit after the ramp crosses tau_cr - margin, within 1 s.
TEST(FaultMatrix, DelayRampThroughTauCrTripsTheDelayLimit) {
  const limit::LimitArtifact lim = paper_limit();
  sim::ActuatorNodeConfig nc = two_ms();
  nc.actuator.ramp_start_s = 1.0;
  nc.actuator.ramp_end_s = 5.0;
  nc.actuator.ramp_end_delay_s = 0.010;
  Loop l(nc, 8.0, true, &lim);
  l.run();
  const double crossing = 1.0 + 4.0 * (lim.trip_threshold_s() - 0.002) / 0.008;
  check_trip(l, "delay_limit", crossing + 0.5, 0.5);
  LONGS_EQUAL(0, l.ctl->feedback_sequence().lost_frames);
  test::check_every_frame_accounted(l);
}

// 20 ms without a frame from the node: stale_feedback 8 ticks after the last one.
TEST(FaultMatrix, FeedbackSilenceTripsStaleFeedback) {
  sim::ActuatorNodeConfig nc = two_ms();
  nc.faults.silence_at_s = 1.0;
  nc.faults.silence_for_s = 0.020;
  Loop l(nc, 3.0);
  l.run();
  check_trip(l, "stale_feedback", 1.0 + 8 * kLoopDt, 2 * kLoopDt);
  const auto& n = l.node->counters();
  CHECK_TRUE(n.feedback_silenced >= 40);
  // The 4-bit counter sees the gap modulo 16 (docs/safety.md).
  LONGS_EQUAL(0, (n.feedback_silenced - l.ctl->feedback_sequence().lost_frames) % 16);
  test::check_every_frame_accounted(l);
}

// 5 % of the feedback frames with a flipped bit: each fails the CRC, is counted and ignored.
TEST(FaultMatrix, CorruptedCrcFramesAreCountedAndIgnored) {
  sim::ActuatorNodeConfig nc = two_ms();
  nc.faults.feedback_corrupt_rate = 0.05;
  Loop l(nc, 3.0);
  l.run();
  const auto& n = l.node->counters();
  CHECK_TRUE(n.feedback_corrupted > 0.035 * n.commands);
  LONGS_EQUAL(n.feedback_corrupted, l.ctl->counters().feedback_decode[protocol::DecodeResult::bad_crc]);
  // ... and a gap in the counter (counting those after the last frame received)
  LONGS_EQUAL(n.feedback_corrupted, l.ctl->feedback_sequence().lost_frames + test::unrevealed_feedback_gap(l));
  test::check_every_frame_accounted(l);
  CHECK_TRUE(l.ctl->controller().state() == control::State::completed);
}

// The node's counter jumps by 5 once (a wrong sequence number; no frame is missing): one gap
// event of 4 frames is counted, the frame is used, the run goes on.
TEST(FaultMatrix, AWrongSequenceNumberCountsAGapAndTheRunGoesOn) {
  sim::ActuatorNodeConfig nc = two_ms();
  nc.faults.counter_jump_at_s = 1.0;
  nc.faults.counter_jump_by = 5;
  Loop l(nc, 3.0);
  l.run();
  const auto& fb = l.ctl->feedback_sequence();
  LONGS_EQUAL(1, fb.lost_events);
  LONGS_EQUAL(4, fb.lost_frames);
  LONGS_EQUAL(l.node->counters().feedback_sent, fb.frames);  // every frame was received and used
  test::check_every_frame_accounted(l);
  CHECK_TRUE(l.ctl->controller().state() == control::State::completed);
}

// 5 % of the feedback frames sent twice: each copy repeats its counter and is not used, so the
// run is the fault-free run, bit for bit.
TEST(FaultMatrix, RepeatedSequenceNumbersAreIgnored) {
  sim::ActuatorNodeConfig nc = two_ms();
  nc.faults.feedback_duplicate_rate = 0.05;
  Loop l(nc, 4.0);
  l.run();
  const auto& n = l.node->counters();
  CHECK_TRUE(n.feedback_duplicated > 0.035 * n.commands);
  LONGS_EQUAL(n.feedback_duplicated, l.ctl->feedback_sequence().repeated);
  LONGS_EQUAL(n.feedback_duplicated, l.ctl->counters().repeated_ignored);
  LONGS_EQUAL(0, l.ctl->counters().superseded_feedback);
  test::check_every_frame_accounted(l);
  CHECK_TRUE(l.ctl->controller().state() == control::State::completed);
  const std::vector<double> ref = fault_free_x1();
  LONGS_EQUAL(ref.size(), l.x1.size());
  for (std::size_t k = 0; k < l.x1.size(); ++k) CHECK_TRUE(l.x1[k] == ref[k]);
}

// A node whose counter stops advancing (its data may change, its counter does not): the frames
// are not new, and 8 ticks later the run trips stale_feedback.
TEST(FaultMatrix, AFrozenSequenceCounterTripsStaleFeedback) {
  sim::ActuatorNodeConfig nc = two_ms();
  nc.faults.counter_frozen_at_s = 1.0;
  Loop l(nc, 3.0);
  l.run();
  check_trip(l, "stale_feedback", 1.0 + 9 * kLoopDt, 2 * kLoopDt);
  CHECK_TRUE(l.ctl->counters().repeated_ignored >= 8);
  LONGS_EQUAL(l.ctl->counters().repeated_ignored, l.ctl->feedback_sequence().repeated);
  test::check_every_frame_accounted(l);
}

// The controller's CAN port goes bus-off for 50 ms: it trips bus_off on the first tick that sees
// it. The node gets no commands, times out and holds; once the bus is back it gets the TRIPPED
// commands of the ramp home. The commands not sent are counted, and the node sees them as a gap.
TEST(FaultMatrix, BusOffTripsAtOnceAndTheNodeHolds) {
  Loop l(two_ms(), 3.0);
  LoopFaults f;
  f.bus_off_at_s = 1.0;
  f.bus_off_for_s = 0.050;
  l.run(f);
  check_trip(l, "bus_off", 1.0, kLoopDt);
  const auto& cc = l.ctl->counters();
  const long off_ticks = std::lround(0.050 / kLoopDt);
  CHECK_TRUE(std::labs(static_cast<long>(cc.bus_off_ticks) - off_ticks) <= 1);
  CHECK_TRUE(cc.send_failures >= cc.bus_off_ticks);  // every command of those ticks, and more
  LONGS_EQUAL(1, l.bus.controller_side().counters().bus_off_events);
  const auto& n = l.node->counters();
  LONGS_EQUAL(1, n.command_timeouts);
  LONGS_EQUAL(0, (cc.bus_off_ticks - l.node->command_sequence().lost_frames) % 16);
  test::check_every_frame_accounted(l);
}

// The node restarts at 1 s (50 ms without answers): stale_feedback; its counters start over.
TEST(FaultMatrix, AnActuatorNodeRestartTripsStaleFeedback) {
  sim::ActuatorNodeConfig nc = two_ms();
  nc.faults.restart_at_s = 1.0;
  Loop l(nc, 2.0);
  l.run();
  check_trip(l, "stale_feedback", 1.0 + 8 * kLoopDt, 2 * kLoopDt);
  const auto& n = l.node->counters();
  LONGS_EQUAL(1, n.restarts);
  CHECK_TRUE(n.ignored_while_restarting >= 100);  // 50 ms of commands
  test::check_every_frame_accounted(l);
}

// The force sensor reads NaN from 1 s: the node latches a force-sensor fault, goes to FAULT and
// sends 0 with the fault flag (NaN has no code on the bus); the controller trips node_fault on
// the first such frame, and never integrates the 0.
TEST(FaultMatrix, ANaNForceTripsNodeFault) {
  sim::ActuatorNodeConfig nc = two_ms();
  nc.faults.force_nan_at_s = 1.0;
  Loop l(nc, 3.0);
  l.run();
  check_trip(l, "node_fault", 1.0 + kLoopDt, 2 * kLoopDt);
  CHECK_TRUE(l.node->state() == protocol::NodeState::fault);
  CHECK_TRUE(l.node->counters().sensor_faults > 0);
  CHECK_TRUE(l.ctl->counters().node_fault_frames > 0);
  test::check_every_frame_accounted(l);
}

// The force reads 100 N too much from 1 s (the bench scale carries +-65.5 N): the node clips it
// to the field's edge, and the controller trips force_limit on the first frame at the edge,
// although the clipped value is far below its own 10 kN force limit.
TEST(FaultMatrix, AnOutOfRangeForceTripsForceLimit) {
  sim::ActuatorNodeConfig nc = two_ms();
  nc.faults.force_offset_at_s = 1.0;
  nc.faults.force_offset_N = 100.0;
  Loop l(nc, 3.0);
  l.run();
  check_trip(l, "force_limit", 1.0 + kLoopDt, 2 * kLoopDt);
  CHECK_TRUE(l.node->counters().feedback_clipped > 0);
  CHECK_TRUE(l.ctl->counters().range_edge_frames > 0);
  test::check_every_frame_accounted(l);
}

// One tick at 1 s takes 1.5 ticks (deadline = one tick, as rths-controller sets it): that tick
// trips deadline_overrun. Ticks of 0.99 of the period all along do not.
TEST(FaultMatrix, ADeadlineOverrunTripsAndTicksWithinItDoNot) {
  Loop l(two_ms(), 3.0);
  LoopFaults f;
  f.overrun_at_s = 1.0;
  f.overrun_duration_s = 1.5 * kLoopDt;
  l.run(f);
  check_trip(l, "deadline_overrun", 1.0, kLoopDt);
  test::check_every_frame_accounted(l);

  Loop ok(two_ms(), 2.0);
  LoopFaults close;
  close.tick_duration_s = 0.99 * kLoopDt;
  ok.run(close);
  CHECK_TRUE(ok.ctl->controller().state() == control::State::completed);
  test::check_every_frame_accounted(ok);
}

// Frozen measured values (a stuck sensor, frames and counters fine): the frozen-sensor monitor
// trips once the displacement has held one value for its window (0.1 s) while the command
// travelled 1 mm (docs/safety.md).
TEST(FaultMatrix, StuckValuesTripFrozenSensor) {
  sim::ActuatorNodeConfig nc = two_ms();
  nc.faults.stuck_at_s = 0.5;
  Loop l(nc, 3.0);
  l.run();
  const auto& c = l.ctl->controller();
  CHECK_TRUE(c.state() == control::State::tripped);
  STRCMP_EQUAL("frozen_sensor", control::to_string(c.trip_reason()));
  CHECK_TRUE(c.trip_time_s() >= 0.5 + 0.1 && c.trip_time_s() < 0.5 + 0.3);
  test::check_every_frame_accounted(l);
}

namespace {

// Every command the loop sent stayed within the controller's envelope (stroke, rate, acceleration).
void check_commands_inside(const Loop& l, const control::CommandEnvelopeConfig& e) {
  const std::vector<double>& c = l.command;
  for (std::size_t i = 0; i < c.size(); ++i) {
    CHECK_TRUE(std::abs(c[i]) <= e.stroke_m);
    if (i >= 1) CHECK_TRUE(std::abs(c[i] - c[i - 1]) <= e.velocity_mps * kLoopDt * (1 + 1e-9));
    if (i >= 2) CHECK_TRUE(std::abs(c[i] - 2 * c[i - 1] + c[i - 2]) <= e.acceleration_mps2 * kLoopDt * kLoopDt * (1 + 1e-6));
  }
}

}  // namespace

// Over-compensation: an 8 ms actuator compensated by a cubic extrapolation rings at the Nyquist
// rate within a few hundredths of a second; the instability detector trips before any command
// leaves the envelope, and the largest command stays a fraction of a millimetre.
TEST(FaultMatrix, OverCompensationTripsInstabilityInsideTheEnvelope) {
  sim::ActuatorNodeConfig nc;
  nc.actuator.delay_s = 0.008;
  Loop l(nc, 1.0, false, nullptr, [](control::ControllerConfig& c) {
    c.compensation = control::CompensationMode::polynomial;
    c.polynomial_order = 3;
    c.compensated_delay_s = 0.008;
  });
  l.run();
  check_trip(l, "instability", 0.015, 0.015);  // measured 0.0107 s
  const double peak = std::abs(*std::max_element(l.command.begin(), l.command.end(), [](double a, double b) { return std::abs(a) < std::abs(b); }));
  CHECK_TRUE(peak < 1e-3);
  check_commands_inside(l, control::ControllerConfig{}.envelope);
  test::check_every_frame_accounted(l);
}

// A velocity limit below the run's rates (El Centro drives the command at up to 0.5 m/s): the
// first command faster than 0.3 m/s, the one the fault-free run sends at that tick, is not sent;
// the controller trips velocity_limit on it and ramps home from the command before it, inside
// the envelope; the node sees TRIPPED.
TEST(FaultMatrix, ACommandFasterThanTheVelocityLimitIsNotSentAndTrips) {
  Loop free_run(two_ms(), 4.0);
  free_run.run();
  std::size_t first = 1;
  while (first < free_run.command.size() && std::abs(free_run.command[first] - free_run.command[first - 1]) <= 0.3 * kLoopDt) ++first;
  CHECK_TRUE(first < free_run.command.size());
  Loop l(two_ms(), 4.0, false, nullptr, [](control::ControllerConfig& c) { c.envelope.velocity_mps = 0.3; });
  l.run();
  // Row k is the tick at k dt; trip_time_s() is the time that tick computes for, (k + 1) dt.
  check_trip(l, "velocity_limit", static_cast<double>(first + 1) * kLoopDt, 0.5 * kLoopDt);  // 2.307 s
  control::CommandEnvelopeConfig e;
  e.velocity_mps = 0.3;
  check_commands_inside(l, e);
  test::check_every_frame_accounted(l);
}

TEST(FaultMatrix, ACommandAcceleratingBeyondTheLimitIsNotSentAndTrips) {
  // The whole run, the ramp home after the record included, stays inside the default envelope.
  Loop free_run(two_ms(), 4.0);
  free_run.run();
  check_commands_inside(free_run, control::CommandEnvelopeConfig{});
  const auto accel = [&](std::size_t k) {
    return std::abs(free_run.command[k] - 2.0 * free_run.command[k - 1] + free_run.command[k - 2]) / (kLoopDt * kLoopDt);
  };
  const double limit = 2.0;  // m/s^2: El Centro's commands exceed it from 1.25 s on
  std::size_t first = 2;
  while (first < free_run.command.size() && accel(first) <= limit) ++first;
  CHECK_TRUE(first < free_run.command.size());
  Loop l(two_ms(), 4.0, false, nullptr, [](control::ControllerConfig& c) { c.envelope.acceleration_mps2 = 2.0; });
  l.run();
  check_trip(l, "acceleration_limit", static_cast<double>(first + 1) * kLoopDt, 0.5 * kLoopDt);  // 1.248 s
  control::CommandEnvelopeConfig e;
  e.acceleration_mps2 = limit;
  check_commands_inside(l, e);
  test::check_every_frame_accounted(l);
}
