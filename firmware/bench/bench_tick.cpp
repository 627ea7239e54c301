// Cost of one controller tick (integrate + compensate + estimate delays + monitor) for 1-20
// numerical DOFs, in double, float and Q31.32 fixed point (docs/performance.md).
//   build-test/firmware/rths-bench-tick [ticks]
// Under valgrind --tool=callgrind the instruction counts per tick are repeatable.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <array>

#include "rths/control/controller.hpp"
#include "uniform_frame.hpp"
#include "rths/fixed/q_format_eigen.hpp"

namespace {

using namespace rths;

template <int N, typename Scalar>
double ns_per_tick(long ticks, const char* name) {
  const auto stories = bench::uniform_frame<N>();
  static control::Controller<N, 1, Scalar> ctl;  // static: large histories stay off the stack
  control::ControllerConfig cfg = bench::bench_config();
  if (ctl.configure(stories.data(), stories.size(), 1.0 / 2048, 4.0, cfg) != control::ConfigureStatus::ok) std::abort();
  const limit::LimitArtifact limit = bench::bench_limit<N>(stories, 1.0 / 2048, 4.0);
  if (ctl.arm(&limit) != control::ArmStatus::ok || !ctl.start()) std::abort();
  control::TickInput<1> in;
  double x = 0.0, sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < ticks; ++i) {
    in.ground_accel_mps2 = std::sin(1e-3 * static_cast<double>(i));
    in.measured_displacement_m(0) = x;
    in.measured_force_N(0) = -1e3 * x;
    const auto out = ctl.tick(in);
    x = out.command_m(0);
    sink += x;
  }
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(ticks);
  std::printf("  %-7s N=%2d  %8.1f ns/tick  (state %s)%s\n", name, N, ns, control::to_string(ctl.state()), sink == 12345.0 ? "!" : "");
  return ns;
}

template <int N>
void all_scalars(long ticks) {
  ns_per_tick<N, double>(ticks, "double");
  ns_per_tick<N, float>(ticks, "float");
  ns_per_tick<N, fixed::Q31_32>(ticks, "q31.32");
}

}  // namespace

int main(int argc, char** argv) {
  const long ticks = argc > 1 ? std::atol(argv[1]) : 200000;
  std::printf("controller tick, one actuator, adaptive compensation, %ld ticks each:\n", ticks);
  all_scalars<1>(ticks);
  all_scalars<2>(ticks);
  all_scalars<5>(ticks);
  all_scalars<10>(ticks);
  all_scalars<20>(ticks);
  return 0;
}
