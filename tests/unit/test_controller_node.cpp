// The controller on a bus: ControllerNode ticking over the in-process loopback CAN with the
// rths protocol, against a simulated actuator node carrying the paper's upper story.

#include <cmath>
#include <vector>

#include "limit_command.hpp"
#include "rths/control/controller_node.hpp"
#include "rths/control/ground_source.hpp"
#include "rths/hal/loopback_can.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths;

namespace {

constexpr double kDt = 1.0 / 2048;

std::vector<model::Story> paper_2dof() {
  const double k = std::pow(2.0 * M_PI * 5.0, 2.0), c = 2.0 * 0.044 * std::sqrt(k);
  return {{1.0, k, c, model::Substructure::numerical, model::Substructure::numerical},
          {1.0, k, c, model::Substructure::physical, model::Substructure::physical}};
}

// The actuator node: follows each decoded command (one tick late), carries a 1 kg / 5 Hz
// specimen, and answers with a feedback frame per tick.
struct ActuatorNode {
  ActuatorNode(hal::CanPort& bus_port, const protocol::Config& config) : port(bus_port), cfg(config) {}
  hal::CanPort& port;
  protocol::Config cfg;
  double base = 0.0, x = 0.0, v = 0.0, k = std::pow(2.0 * M_PI * 5.0, 2.0);
  double c = 2.0 * 0.044 * std::sqrt(std::pow(2.0 * M_PI * 5.0, 2.0));
  std::uint8_t counter = 0;
  bool repeat_counter = false;
  protocol::SequenceTracker commands;
  protocol::ControllerStatus last_status{};
  int statuses = 0, heartbeats = 0;

  void step(double ag) {
    hal::ReceivedFrame rx;
    double target = base;
    while (port.receive(rx) == hal::CanStatus::ok) {
      protocol::Command cmd;
      protocol::ControllerStatus st;
      if (protocol::decode_command(rx.frame, cfg, cmd) == protocol::DecodeResult::ok) {
        commands.update(cmd.counter);
        target = cmd.displacement_m[0];
      } else if (protocol::decode_controller_status(rx.frame, cfg.id_offset, st) == protocol::DecodeResult::ok) {
        last_status = st;
        ++statuses;
      } else {
        ++heartbeats;
      }
    }
    const int sub = 16;
    const double h = kDt / sub, b0 = base, bd = (target - b0) / kDt;
    for (int i = 1; i <= sub; ++i) {
      const double b = b0 + (target - b0) * i / sub;
      v += h * ((-k * (x - b) - c * (v - bd)) - ag);
      x += h * v;
    }
    base = target;
    protocol::Feedback fb;
    fb.counter = counter;
    if (!repeat_counter) counter = static_cast<std::uint8_t>((counter + 1) % 16);
    fb.force_n[0] = k * (x - base) + c * (v - bd);
    fb.displacement_m[0] = base;
    protocol::CanFrame f{};
    CHECK_TRUE(protocol::encode_feedback(fb, cfg, f) == protocol::EncodeResult::ok);
    port.send(f);
  }
};

struct Rig {
  hal::LoopbackCan<32> bus;
  protocol::Config cfg{};
  std::vector<model::Story> stories = paper_2dof();
  control::ControllerNode<1, 1, double>* node = nullptr;
  ActuatorNode* actuator = nullptr;
  rths::limit::LimitArtifact limit{};

  Rig() {
    node = new control::ControllerNode<1, 1, double>(bus.controller_side(), cfg, kDt);
    actuator = new ActuatorNode(bus.node_side(), cfg);
    analysis::FrameModel m;
    m.stories = stories;
    m.integration.dt_s = kDt;
    limit = analysis::build_limit(m, kDt, 0.0005, 1).artifact;
    control::ControllerConfig cc;
    CHECK_TRUE(node->controller().configure(stories.data(), stories.size(), kDt, 4.0, cc) == control::ConfigureStatus::ok);
    CHECK_TRUE(node->controller().arm(&limit) == control::ArmStatus::ok);
    CHECK_TRUE(node->controller().start());
  }
  ~Rig() {
    delete node;
    delete actuator;
  }
  // Ticks the node with a ground source; the specimen feels ag(t) (the same function of time).
  template <typename AccelOfTime>
  void run_with(control::GroundSource& ground, int ticks, AccelOfTime ag) {
    for (int i = 0; i < ticks; ++i) {
      const double a = ag(node->controller().time_s());
      node->tick(ground, 0.0);
      actuator->step(a);
    }
  }
  void run(int ticks) {
    for (int i = 0; i < ticks; ++i) {
      const double ag = 0.5 * std::sin(2 * M_PI * 2.0 * node->controller().time_s());
      node->tick(ag, 0.0);
      actuator->step(ag);
    }
  }
};

}  // namespace

TEST_GROUP(ControllerNode) {
  Rig* rig = nullptr;
  void setup() override { rig = new Rig; }
  void teardown() override { delete rig; }
};

TEST(ControllerNode, RunsOverTheBusWithEveryFrameAccountedFor) {
  rig->run(2 * 2048);
  CHECK_TRUE(rig->node->controller().state() == control::State::running);
  const auto& fb = rig->node->feedback_sequence();
  LONGS_EQUAL(2 * 2048 - 1, fb.frames);  // the first tick has no feedback yet
  LONGS_EQUAL(fb.frames - 1, fb.in_order);
  LONGS_EQUAL(0, fb.lost_frames);
  LONGS_EQUAL(0, fb.repeated);
  const auto& cmd = rig->actuator->commands.counts();
  LONGS_EQUAL(2 * 2048, cmd.frames);
  LONGS_EQUAL(cmd.frames - 1, cmd.in_order);
  CHECK_TRUE(rig->actuator->statuses >= 2 * 20 - 1);   // 20 Hz status
  CHECK_TRUE(rig->actuator->heartbeats >= 2 * 10 - 1); // 10 Hz heartbeat
  LONGS_EQUAL(0, rig->node->counters().send_failures);
  // The loop is closed: the controller sees the specimen's force and a small residual delay.
  CHECK_TRUE(std::abs(rig->node->controller().residual_delay_s()) < 1e-3);
}

TEST(ControllerNode, CorruptedFramesAreCountedAndIgnored) {
  rig->run(1000);
  rig->bus.node_side().corrupt_next(3);
  rig->run(1000);
  LONGS_EQUAL(3, rig->node->counters().feedback_decode[protocol::DecodeResult::bad_crc]);
  LONGS_EQUAL(3, rig->node->feedback_sequence().lost_frames);  // the counter shows the gap
  CHECK_TRUE(rig->node->controller().state() == control::State::running);
}

TEST(ControllerNode, RepeatedCountersAreCounted) {
  rig->run(500);
  rig->actuator->repeat_counter = true;
  rig->run(5);
  rig->actuator->repeat_counter = false;
  rig->run(500);
  CHECK_TRUE(rig->node->feedback_sequence().repeated >= 4);
}

TEST(ControllerNode, SilenceTripsAndTheStatusFrameSaysWhy) {
  rig->run(1000);
  rig->bus.node_side().drop_next(20);  // 9.8 ms of silence
  rig->run(40);
  CHECK_TRUE(rig->node->controller().state() == control::State::tripped);
  STRCMP_EQUAL("stale_feedback", control::to_string(rig->node->controller().trip_reason()));
  rig->run(200);  // a status frame goes out every 0.05 s
  CHECK_TRUE(rig->actuator->last_status.state == protocol::ControllerState::tripped);
  CHECK_TRUE(rig->actuator->last_status.trip_reason == protocol::TripReason::feedback_stale);
}

namespace {
// A 1 s record at 100 Hz: 0.5 sin(2 pi 2 t) m/s^2.
control::GroundMotionBuffer<128> g_record;
bool load_record() {
  double samples[101];
  for (int i = 0; i <= 100; ++i) samples[i] = 0.5 * std::sin(2 * M_PI * 2.0 * 0.01 * i);
  return g_record.load(samples, 101, 0.01);
}
}  // namespace

TEST(ControllerNode, PreloadedRecordDrivesTheRunAndEndsIt) {
  CHECK_TRUE(load_record());
  control::PreloadedGround<128> ground(g_record);
  Rig reference;  // the same run with the caller passing record.at(t) every tick
  std::vector<double> got, want;
  for (int k = 0; k < 2048; ++k) {
    const double t = rig->node->controller().time_s();
    DOUBLES_EQUAL(k * kDt, t, 1e-12);
    got.push_back(rig->node->tick(ground, 0.0).command_m(0));
    rig->actuator->step(g_record.at(t));
    want.push_back(reference.node->tick(g_record.at(t), 0.0).command_m(0));
    reference.actuator->step(g_record.at(t));
    CHECK_TRUE(rig->node->controller().state() == control::State::running);
  }
  for (std::size_t i = 0; i < got.size(); ++i) DOUBLES_EQUAL(want[i], got[i], 0.0);
  CHECK_TRUE(std::abs(got.back()) > 1e-4);  // the record really moved the structure
  // t = 1 s is the record's last sample: the run is complete, and the command ramps home.
  rig->node->tick(ground, 0.0);
  CHECK_TRUE(rig->node->controller().state() == control::State::completed);
  STRCMP_EQUAL("none", control::to_string(rig->node->controller().trip_reason()));
}

TEST(ControllerNode, StreamedGroundUnderrunsTripAndTheStatusFrameSaysWhy) {
  static control::StreamedGroundMotion<64> ring;
  ring.clear();
  control::StreamedGround<64> ground(ring);
  for (int i = 0; i < 40; ++i) CHECK_TRUE(ring.push(0.01 * i));
  rig->run_with(ground, 40, [](double t) { return 0.01 * std::lround(t / kDt); });
  LONGS_EQUAL(0, ring.underruns());
  // The host falls behind: three ticks without a sample are held, the fourth trips.
  rig->run_with(ground, 3, [](double) { return 0.39; });
  CHECK_TRUE(rig->node->controller().state() == control::State::running);
  rig->run_with(ground, 1, [](double) { return 0.39; });
  CHECK_TRUE(rig->node->controller().state() == control::State::tripped);
  STRCMP_EQUAL("ground_motion_underrun", control::to_string(rig->node->controller().trip_reason()));
  LONGS_EQUAL(4, ring.underruns());
  rig->run(200);  // a status frame goes out every 0.05 s
  CHECK_TRUE(rig->actuator->last_status.trip_reason == protocol::TripReason::ground_motion);
}

TEST(ControllerNode, StreamedGroundClosedByTheHostCompletesTheRun) {
  static control::StreamedGroundMotion<64> ring;
  ring.clear();
  control::StreamedGround<64> ground(ring);
  for (int i = 0; i < 30; ++i) CHECK_TRUE(ring.push(0.2));
  ground.close();
  rig->run_with(ground, 30, [](double) { return 0.2; });
  CHECK_TRUE(rig->node->controller().state() == control::State::running);
  rig->run_with(ground, 1, [](double) { return 0.0; });
  CHECK_TRUE(rig->node->controller().state() == control::State::completed);
  LONGS_EQUAL(0, ring.underruns());
}
