// Instantiates the controller as the firmware targets use it, so that every build compiles the
// header-only control code with the firmware flags (no exceptions, no RTTI, EIGEN_NO_MALLOC) in
// the rths_firmware_freestanding_check object library, for float and for Q31.32 fixed point.

#include "rths/control/command_generator.hpp"
#include "rths/control/controller.hpp"
#include "rths/control/controller_node.hpp"
#include "rths/control/ground_motion_buffer.hpp"
#include "rths/control/ground_source.hpp"
#include "rths/fixed/q_format_eigen.hpp"
#include "rths/hal/loopback_can.hpp"

namespace rths::control::detail {

// Namespace-scope storage (not function-local statics, which would need __cxa_guard_* on bare
// metal): a controller lives for the whole program and is configured once.
template <typename Scalar>
Controller<2, 1, Scalar> controller;
GroundMotionBuffer<64> record;

// substeps > 1: the multi-rate loop, with the step spread over target_latency_ticks + 1 ticks.
template <typename Scalar>
double run_for_build_check(const model::Story* stories, std::size_t count, int substeps) {
  Controller<2, 1, Scalar>& ctl = controller<Scalar>;
  const double samples[4] = {0.0, 0.1, -0.1, 0.0};
  if (!record.load(samples, 4, 0.01)) return -1.0;
  ControllerConfig cfg;
  cfg.interlock = false;
  cfg.compensation = CompensationMode::adaptive;
  cfg.substeps = substeps;
  cfg.target_latency_ticks = substeps / 2;
  if (ctl.configure(stories, count, 1.0 / 2048, 4.0, cfg) != ConfigureStatus::ok) return -1.0;
  if (ctl.arm(nullptr) != ArmStatus::ok || !ctl.start()) return -1.0;
  TickInput<1> in;
  in.ground_accel_mps2 = record.at(0.015);
  double sum = 0.0;
  for (int i = 0; i < substeps; ++i) sum += ctl.tick(in).command_m(0);
  return sum;
}

hal::LoopbackCan<8> bus;
ControllerNode<2, 1, float> node(bus.controller_side(), protocol::Config{}, 1.0 / 2048);
PreloadedGround<64> preloaded(record);
StreamedGroundMotion<16> ring;
StreamedGround<16> streamed(ring);

CommandGenerator<1, float> generator;
CommandGenerator<1, fixed::Q31_32> generator_q;

template <typename G>
double generate_for_build_check(G& g) {
  if (!g.configure(10, 3)) return -1.0;
  g.reset(G::VecR::Zero());
  g.set_target(G::VecR::Constant(typename G::VecR::Scalar(0.001)));
  return static_cast<double>(g.next()(0));
}

double instantiate_controller_for_build_check(const model::Story* stories, std::size_t count) {
  return run_for_build_check<float>(stories, count, 1) + run_for_build_check<fixed::Q31_32>(stories, count, 1) +
         run_for_build_check<float>(stories, count, 10) + run_for_build_check<fixed::Q31_32>(stories, count, 10) +
         node.tick(0.0, 0.0).command_m(0) + node.tick(preloaded, 0.0).command_m(0) + node.tick(streamed, 0.0).command_m(0) +
         generate_for_build_check(generator) + generate_for_build_check(generator_q);
}

}  // namespace rths::control::detail
