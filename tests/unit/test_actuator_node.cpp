// The actuator node (rths-actuator's core) on the in-process loopback bus against ControllerNode:
// the same loop as the vcan HIL test, in simulated time (tests/unit/actuator_loop.hpp). It must
// reproduce the offline rig-mode emulation. Its reactions to faults are the FaultMatrix group.

#include <string>

#include "actuator_loop.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths;
using test::Loop;
using test::LoopFaults;

TEST_GROUP(ActuatorNode){};

TEST(ActuatorNode, OverTheBusTheLoopIsTheRigModeEmulation) {
  const sim::RigRun ref = test::rig_reference(0.002, 10.0);
  CHECK_TRUE(ref.error.empty());
  const std::vector<double> ref_x1 = test::numerical_floor(ref);
  sim::ActuatorNodeConfig nc;
  nc.actuator.delay_s = 0.002;
  {
    Loop exact(nc, 10.0);
    LoopFaults no_latency;
    no_latency.latency_s = 0.0;
    exact.run(no_latency);  // the same loop, tick for tick, but through 16-bit frames
    const double d = test::rms_difference(exact.x1, ref_x1);
    CHECK_TEXT(d < 1e-3, ("relative RMS difference without latency " + std::to_string(d)).c_str());
  }
  // As on a real bus: 20 us latency each way, and the node samples 50 us before the controller's
  // next tick so that its answer is there in time. The loop's delay grows by those 50 us (2.5 %
  // of the 2 ms); the bar for the vcan HIL run is 2 % RMS.
  nc.sample_lead_s = 50e-6;
  Loop loop(nc, 10.0);
  loop.run();
  const double rms_rel = test::rms_difference(loop.x1, ref_x1);
  CHECK_TEXT(rms_rel < 0.02, ("relative RMS difference " + std::to_string(rms_rel)).c_str());
  CHECK_TRUE(loop.ctl->controller().state() == control::State::completed);
  // Every command reached the node, every feedback frame the controller.
  LONGS_EQUAL(loop.x1.size(), loop.node->command_sequence().frames);
  LONGS_EQUAL(0, loop.node->command_sequence().lost_frames);
  LONGS_EQUAL(loop.node->counters().feedback_sent, loop.ctl->feedback_sequence().frames);
  LONGS_EQUAL(0, loop.ctl->feedback_sequence().lost_frames);
  test::check_every_frame_accounted(loop);
  CHECK_TRUE(loop.node->state() == protocol::NodeState::hold);  // the controller completed
}
