// Cost of the multi-rate controller per control tick (issue 7, docs/performance.md): for 2, 10 and
// 50 numerical DOFs at N = 1, 5 and 10 substeps, the integration either whole in the block's first
// tick (target_latency_ticks 0) or spread over the block (N - 1: the arrangement a microcontroller
// uses, where the step runs as a low-priority task beside the command tick).
//   build-test/firmware/rths-bench-multi-rate [blocks]
// Each tick is timed on its own (steady_clock); per tick of the block the median over the blocks
// is kept, and the worst tick of the block is the largest of those medians: the cost a tick must
// budget for, without the shared machine's interrupts. Under valgrind --tool=callgrind the
// instruction counts are repeatable (run_case's inclusive count / ticks).

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "rths/control/controller.hpp"
#include "uniform_frame.hpp"

namespace {

using namespace rths;

constexpr long kMaxBlocks = 50000;

struct Cost {
  double worst_ns = 0.0, mean_ns = 0.0;
};

template <int N, typename Scalar>
Cost run_case(int substeps, int latency, long blocks) {
  const auto stories = bench::uniform_frame<N>();
  static control::Controller<N, 1, Scalar> ctl;  // static: large matrices stay off the stack
  control::ControllerConfig cfg = bench::bench_config();
  cfg.substeps = substeps;
  cfg.target_latency_ticks = latency;
  if (ctl.configure(stories.data(), stories.size(), 1.0 / 2048, 4.0, cfg) != control::ConfigureStatus::ok) std::abort();
  const limit::LimitArtifact limit = bench::bench_limit<N>(stories, 1.0 / 2048, 4.0, substeps, cfg.command_order, latency);
  if (ctl.arm(&limit) != control::ArmStatus::ok || !ctl.start()) std::abort();
  control::TickInput<1> in;
  double x = 0.0, sink = 0.0;
  // Fixed storage, like the firmware's (no heap in this tree): tick j of block b at times[j][b].
  static std::array<std::array<double, kMaxBlocks>, 10> times;
  if (substeps > static_cast<int>(times.size())) std::abort();
  double total = 0.0;
  for (long b = 0; b < blocks; ++b) {
    for (int j = 0; j < substeps; ++j) {
      const double i = static_cast<double>(b * substeps + j);
      in.ground_accel_mps2 = std::sin(1e-3 * i);
      in.measured_displacement_m(0) = x;
      in.measured_force_N(0) = -1e3 * x;
      const auto t0 = std::chrono::steady_clock::now();
      const auto out = ctl.tick(in);
      const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
      times[static_cast<std::size_t>(j)][static_cast<std::size_t>(b)] = ns;
      total += ns;
      x = out.command_m(0);
      sink += x;
    }
  }
  if (ctl.state() != control::State::running || sink == 12345.0) std::abort();
  ctl.stop();  // TRIPPED(operator_stop): the next case may configure it again
  Cost c;
  for (int j = 0; j < substeps; ++j) {
    double* v = times[static_cast<std::size_t>(j)].data();
    std::nth_element(v, v + blocks / 2, v + blocks);
    c.worst_ns = std::max(c.worst_ns, v[blocks / 2]);
    if (std::getenv("RTHS_BENCH_VERBOSE")) std::fprintf(stderr, "N=%d L=%d tick %d median %.0f\n", N, latency, j, v[blocks / 2]);
  }
  c.mean_ns = total / static_cast<double>(blocks * substeps);
  return c;
}

template <int N, typename Scalar>
void row(const char* scalar, long blocks) {
  std::printf("| %2d | %-6s |", N, scalar);
  for (int substeps : {1, 5, 10}) {
    const Cost whole = run_case<N, Scalar>(substeps, 0, blocks);
    if (substeps == 1) {
      std::printf(" %8.0f |", whole.worst_ns);
      continue;
    }
    const Cost spread = run_case<N, Scalar>(substeps, substeps - 1, blocks);
    std::printf(" %8.0f / %6.0f / %6.0f |", whole.worst_ns, spread.worst_ns, spread.mean_ns);
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const long blocks = std::clamp(argc > 1 ? std::atol(argv[1]) : 20000L, 1L, kMaxBlocks);
  std::printf("multi-rate controller tick, one actuator, adaptive compensation, %ld blocks per case\n", blocks);
  std::printf("worst tick of the block [ns] (median over blocks); N > 1: whole step / spread step / spread mean\n");
  std::printf("| DOFs | scalar | N = 1 | N = 5 | N = 10 |\n|---|---|---|---|---|\n");
  row<2, double>("double", blocks);
  row<2, float>("float", blocks);
  row<10, double>("double", blocks);
  row<10, float>("float", blocks);
  row<50, double>("double", blocks);
  row<50, float>("float", blocks);
  return 0;
}
