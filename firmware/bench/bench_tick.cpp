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
#include "rths/fixed/q_format_eigen.hpp"

namespace {

using namespace rths;

// N numerical stories under one physical story: a uniform frame, fixed size like the firmware's.
template <int N>
std::array<model::Story, N + 1> uniform() {
  std::array<model::Story, N + 1> s{};
  const double m = 1000.0, k = m * std::pow(2 * M_PI * 5.0, 2), c = 2 * 0.05 * std::sqrt(k * m);
  for (int i = 0; i < N; ++i) s[static_cast<std::size_t>(i)] = {m, k, c, model::Substructure::numerical, model::Substructure::numerical};
  s[N] = {m, k, c, model::Substructure::physical, model::Substructure::physical};
  return s;
}

template <int N, typename Scalar>
double ns_per_tick(long ticks, const char* name) {
  const auto stories = uniform<N>();
  static control::Controller<N, 1, Scalar> ctl;  // static: large histories stay off the stack
  control::ControllerConfig cfg;
  cfg.interlock = false;  // no limit needed; the monitors' arithmetic is the same either way
  cfg.compensation = control::CompensationMode::adaptive;
  cfg.stroke_limit_m = 10.0;
  cfg.force_limit_N = 1e12;
  if (ctl.configure(stories.data(), stories.size(), 1.0 / 2048, 4.0, cfg) != control::ConfigureStatus::ok) std::abort();
  if (ctl.arm(nullptr) != control::ArmStatus::ok || !ctl.start()) std::abort();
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
