#pragma once
// The bare-metal example's whole test, shared by the Cortex-M4F image (m4_main.cpp, Scalar =
// float on the FPU) and the host reference build (host_main.cpp, Scalar = double):
//   - the paper's 2-DOF model (example_model.toml): the lower story numerical (ControllerNode),
//     the upper story a 1 kg / 5 Hz / 4.4 % specimen;
//   - the controller talks to the actuator through RegisterCan, i.e. through a CAN controller's
//     registers; PeripheralModel serves those registers as the bus and the actuator node would
//     (it reads the transmit mailboxes, moves the specimen one tick late, and queues a feedback
//     frame in the receive FIFO);
//   - the ground motion is the recorded El Centro N-S accelerogram (generated el_centro_record.hpp)
//     scaled to 0.5 g, preloaded in a GroundMotionBuffer.
// It runs the test twice: the single-rate loop, armed with the limit artifact compiled in
// (example_limit.hpp), then the multi-rate loop (integration every 10 ticks, spread over 5 of them,
// commands from the order-3 predictor-corrector; issue 7), armed with its own artifact
// (example_limit_multi_rate.hpp). Each prints one line every 32 ticks:
// "tick x1_nm command_nm force_mN" (integers), then a summary.
// No heap: every object lives in static storage or on the stack, sized at compile time.

#include <cmath>
#include <cstdint>

#include "el_centro_record.hpp"
#include "example_limit.hpp"
#include "example_limit_multi_rate.hpp"
#include "register_can.hpp"
#include "rths/control/controller_node.hpp"
#include "rths/control/ground_source.hpp"

namespace rths::bare_metal {

inline constexpr double kDt = 1.0 / 2048;
// example_model.toml's stories, as the same literals: the model hash computed here must equal the
// one in the limit artifact (example_limit.hpp, generated from that file by rths-analyze).
inline constexpr double kStoryStiffness = 986.96;  // N/m
inline constexpr double kStoryDamping = 2.7646;    // N s/m
inline constexpr int kTicks = 4 * 2048;  // 4 s of the record
inline constexpr int kPrintEvery = 32;

// Writes decimal integers without the C library's formatted output (which may allocate). Each
// call appends and returns the writer, so a line reads w.text("x ").integer(1).line().
class LineWriter {
 public:
  LineWriter& integer(std::int64_t v) {
    char tmp[24];
    int n = 0;
    const bool neg = v < 0;
    std::uint64_t u = neg ? static_cast<std::uint64_t>(-(v + 1)) + 1 : static_cast<std::uint64_t>(v);
    do {
      tmp[n++] = static_cast<char>('0' + u % 10);
      u /= 10;
    } while (u != 0);
    if (neg) put('-');
    while (n > 0) put(tmp[--n]);
    return *this;
  }
  LineWriter& text(const char* s) {
    while (*s) put(*s++);
    return *this;
  }
  const char* line() {
    buf_[len_] = '\0';
    len_ = 0;
    return buf_;
  }

 private:
  void put(char c) {
    if (len_ < static_cast<int>(sizeof buf_) - 1) buf_[len_++] = c;
  }
  char buf_[160] = {};
  int len_ = 0;
};

// The CAN peripheral and everything behind it: the bus, the actuator node, the specimen.
class PeripheralModel {
 public:
  PeripheralModel(CanRegisters& regs, const protocol::Config& cfg) : r_(regs), cfg_(cfg) {}

  // One tick of the rig after the controller's tick: take the transmitted frames, move the
  // actuator to the last command over the tick (16 semi-implicit sub-steps of the specimen), and
  // queue the feedback frame.
  void tick(double ag) {
    for (CanMailbox& m : r_.tx) {
      if (m.flag == 0) continue;
      hal::CanFrame f{};
      f.id = m.id;
      f.len = static_cast<std::uint8_t>(m.length);
      for (int i = 0; i < 8; ++i) f.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(m.data[i / 4] >> (8 * (i % 4)));
      m.flag = 0;
      protocol::Command cmd;
      if (protocol::decode_command(f, cfg_, cmd) == protocol::DecodeResult::ok) target_ = cmd.displacement_m[0];
    }
    const int sub = 16;
    const double h = kDt / sub, b0 = base_, bd = (target_ - b0) / kDt;
    for (int i = 1; i <= sub; ++i) {
      const double b = b0 + (target_ - b0) * i / sub;
      v_ += h * ((-k_ * (x_ - b) - c_ * (v_ - bd)) - ag);
      x_ += h * v_;
    }
    base_ = target_;
    force_ = k_ * (x_ - base_) + c_ * (v_ - bd);
    protocol::Feedback fb;
    fb.counter = counter_;
    counter_ = static_cast<std::uint8_t>((counter_ + 1) % 16);
    fb.force_n[0] = force_;
    fb.displacement_m[0] = base_;
    hal::CanFrame out{};
    if (protocol::encode_feedback(fb, cfg_, out) != protocol::EncodeResult::ok) return;
    CanMailbox& slot = r_.rx_fifo[write_ % 3];
    if (slot.flag != 0) {
      r_.rx_overruns = r_.rx_overruns + 1;
      return;
    }
    slot.id = out.id;
    slot.length = out.len;
    std::uint32_t words[2] = {0, 0};
    for (int i = 0; i < out.len; ++i) words[i / 4] |= std::uint32_t{out.data[static_cast<std::size_t>(i)]} << (8 * (i % 4));
    slot.data[0] = words[0];
    slot.data[1] = words[1];
    slot.flag = 1;
    ++write_;
  }
  double force() const { return force_; }

 private:
  CanRegisters& r_;
  protocol::Config cfg_;
  double k_ = kStoryStiffness, c_ = kStoryDamping;
  double base_ = 0.0, target_ = 0.0, x_ = 0.0, v_ = 0.0, force_ = 0.0;
  std::uint8_t counter_ = 0;
  std::uint32_t write_ = 0;
};

inline protocol::Config bench_protocol() {
  protocol::Config cfg;
  cfg.scaling.force_lsb_n = 2e-3;  // the 1 kg bench model (tens of newtons)
  cfg.scaling.displacement_lsb_m = 2e-6;
  return cfg;
}

// Everything the example needs, in one object for static storage (a microcontroller's stack is
// small). On a board `regs` would be the CAN peripheral at its address.
template <typename Scalar>
struct ExampleStorage {
  CanRegisters regs{};
  double scaled[kElCentroSamples] = {};
  control::GroundMotionBuffer<kElCentroSamples> record;
  RegisterCan port{regs};
  control::ControllerNode<1, 1, Scalar> node{port, bench_protocol(), kDt};
};

// The loop a run uses and the limit made for it.
struct ExampleLoop {
  int substeps;
  int target_latency_ticks;
  const limit::LimitArtifact* limit;
};
inline constexpr ExampleLoop kSingleRate{1, 0, &generated::kLimitArtifact};
inline constexpr ExampleLoop kMultiRate{10, 4, &generated::kMultiRateLimitArtifact};

// Runs the test; emit(line) is called for every output line. Returns 0 when the run completed.
// One storage per run (the node's sequence counters and the rig start fresh).
template <typename Scalar, typename Emit>
int run_example(ExampleStorage<Scalar>& s, Emit emit, const ExampleLoop& loop) {
  // The record scaled to 0.5 g (m/s^2), in place.
  double pga = 0.0;
  for (int i = 0; i < kElCentroSamples; ++i) pga = std::fabs(kElCentroAccelG[i]) > pga ? std::fabs(kElCentroAccelG[i]) : pga;
  for (int i = 0; i < kElCentroSamples; ++i) s.scaled[i] = kElCentroAccelG[i] * (0.5 / pga) * 9.80665;
  LineWriter w;
  if (!s.record.load(s.scaled, kElCentroSamples, kElCentroStepS)) {
    emit("error: the record did not load");
    return 2;
  }

  const model::Story stories[2] = {
      {1.0, kStoryStiffness, kStoryDamping, model::Substructure::numerical, model::Substructure::numerical},
      {1.0, kStoryStiffness, kStoryDamping, model::Substructure::physical, model::Substructure::physical}};
  PeripheralModel rig(s.regs, bench_protocol());
  control::ControllerNode<1, 1, Scalar>& node = s.node;
  // The tau_cr interlock on, with the artifact compiled in: arming checks its integrity, the model
  // hash (SHA-256 of the stories, computed here on the board), dt and lambda.
  control::ControllerConfig cc;
  cc.substeps = loop.substeps;
  cc.target_latency_ticks = loop.target_latency_ticks;
  emit(w.text("loop: substeps ").integer(loop.substeps).text(" target_latency_ticks ").integer(loop.target_latency_ticks).line());
  if (node.controller().configure(stories, 2, kDt, 4.0, cc) != control::ConfigureStatus::ok) {
    emit("error: the controller refused the model");
    return 2;
  }
  const control::ArmStatus armed = node.controller().arm(loop.limit);
  if (armed != control::ArmStatus::ok) {
    emit(w.text("error: refused to arm: ")
             .text(control::describe(armed))
             .text(": ")
             .text(limit::describe(node.controller().last_arm_check()))
             .line());
    return 3;
  }
  emit(w.text("armed: limit artifact accepted, trip threshold ")
           .integer(std::llround(node.controller().trip_threshold_s() * 1e9))
           .text(" ns")
           .line());
  if (!node.controller().start()) {
    emit("error: the controller did not start");
    return 2;
  }
  control::PreloadedGround<kElCentroSamples> ground(s.record);
  double peak = 0.0;
  for (int t = 0; t < kTicks; ++t) {
    const double ag = s.record.at(node.controller().time_s());
    const control::TickOutput<1> out = node.tick(ground, 0.0);
    rig.tick(ag);
    const double x1 = control::as_double(node.controller().substructure().displacement()(0));
    peak = std::fabs(x1) > peak ? std::fabs(x1) : peak;
    if (t % kPrintEvery == 0) {
      emit(w.integer(t)
               .text(" ")
               .integer(std::llround(x1 * 1e9))
               .text(" ")
               .integer(std::llround(out.command_m(0) * 1e9))
               .text(" ")
               .integer(std::llround(rig.force() * 1e3))
               .line());
    }
  }
  emit(w.text("summary state ")
           .text(control::to_string(node.controller().state()))
           .text(" peak_x1_nm ")
           .integer(std::llround(peak * 1e9))
           .text(" feedback_lost ")
           .integer(node.feedback_sequence().lost_frames)
           .text(" send_failures ")
           .integer(node.counters().send_failures)
           .line());
  return node.controller().state() == control::State::running ? 0 : 1;
}

}  // namespace rths::bare_metal
