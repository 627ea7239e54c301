// Benchmark of rths-analyze's computations (docs/performance.md). Single-threaded; each figure is
// "median (min)" of repeated runs of the same computation: the machine is shared, the minimum is
// the cost without interference, the median what a user sees.
//   build/analysis_tool/rths-bench-analysis [--quick]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <vector>

#include "frame_matrices.hpp"
#include "generated_models.hpp"
#include "lifted_loop.hpp"
#include "methods.hpp"
#include "partitions.hpp"
#include "stable_delays.hpp"
#include "sweep.hpp"

using namespace rths::analysis;

namespace {

struct Timing {
  double median_ms, min_ms;
};

Timing time_ms(int reps, const std::function<void()>& fn) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto a = std::chrono::steady_clock::now();
    fn();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return {t[t.size() / 2], t.front()};
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int reps = quick ? 3 : 15;
  volatile double sink = 0.0;

  // 1. One model, all four methods (critical mode traced, as `critical-delay` does).
  {
    TwoDofSplit p;  // the paper's 2-DOF: 5 Hz stories, 4.4 %, equal masses
    p.dt_s = 10.0 / 2048;
    const FrameModel m = make_two_dof(p);
    const auto methods = select_methods(std::nullopt, 1, p.dt_s);
    const Timing all = time_ms(reps * 20, [&] { sink = sink + run_methods(m, methods).front().tau_cr_s; });
    std::printf("paper 2-DOF, all four methods (modes traced): %.3f (%.3f) ms\n", all.median_ms, all.min_ms);
    for (const DelayModel& d : methods) {
      const Timing t = time_ms(reps * 20, [&] { sink = sink + run_methods(m, {d}).front().tau_cr_s; });
      std::printf("  %-17s %.3f (%.3f) ms\n", d.method_name().c_str(), t.median_ms, t.min_ms);
    }
  }

  // 2. The whole Fig. 20 + 21 study: 4 A x 3 zeta x 150 w_n x (2 continuous + 3 dt x 2 discrete).
  {
    SweepOptions opt;  // defaults are the study's grid
    std::size_t n = 0;
    const Timing t = time_ms(quick ? 1 : 7, [&] { n = run_sweep(opt).size(); });
    std::printf("Fig. 20+21 study: %zu critical delays in %.1f (%.1f) ms, %.1f us each\n", n, t.median_ms, t.min_ms,
                1e3 * t.median_ms / static_cast<double>(n));
    opt.trace_modes = true;
    const Timing tt = time_ms(quick ? 1 : 3, [&] { n = run_sweep(opt).size(); });
    std::printf("  with every critical mode traced: %.1f (%.1f) ms\n", tt.median_ms, tt.min_ms);
  }

  // 3. Scaling: discrete tau_cr of uniform frames (top story physical), dt = 1/2048 s.
  std::printf("uniform frames, discrete-pade tau_cr at dt = 1/2048 s:\n");
  std::printf("  %7s %12s %22s %22s\n", "stories", "tau_cr [ms]", "tau_cr only [ms]", "+ mode trace [ms]");
  for (int n : {5, 10, 20, 50, 100}) {
    const FrameModel m = make_uniform_frame(n, 1);
    const FrameMatrices f = assemble_frame(m.stories);
    const DelayModel d{Domain::discrete, DelayKind::pade, 1, 1.0 / 2048};
    CriticalDelayOptions plain;
    plain.trace_mode = false;
    CriticalDelayResult r;
    const int rr = n >= 100 ? std::max(3, reps / 3) : reps;
    const Timing t0 = time_ms(rr, [&] { r = critical_delay(f, d, 4.0, plain); });
    const Timing t1 = time_ms(rr, [&] { r = critical_delay(f, d, 4.0); });
    std::printf("  %7d %12.4f %14.2f (%6.2f) %14.2f (%6.2f)  mode %d\n", n, r.tau_cr_s * 1e3, t0.median_ms, t0.min_ms,
                t1.median_ms, t1.min_ms, r.critical_mode);
  }

  // 4. The rig-loop method (issue 17): the stable actuator delays of the paper model at 1/2048 s,
  // as critical-delay searches them (to tau_c + 3 x discrete-exact tau_cr = 18.66 ms uncompensated),
  // and further; and one order's (tau_c, tau_a) chart.
  {
    TwoDofSplit p;
    p.dt_s = 1.0 / 2048;
    const FrameModel m = make_two_dof(p);
    RigLoop none;
    none.rates.tick_s = p.dt_s;
    RigLoop poly1 = none;
    poly1.compensation = {rths::control::CompensationMode::polynomial, 1, 0.008};
    std::printf("rig loop, paper 2-DOF at dt = 1/2048 s (stable actuator delays):\n");
    struct Case {
      const char* what;
      const RigLoop& loop;
      double tau_max;
    };
    for (const Case& c : {Case{"no compensation, to 18.66 ms", none, 0.01866}, Case{"no compensation, to 10 ms", none, 0.010},
                          Case{"no compensation, to 50 ms", none, 0.050}, Case{"poly:1 at 8 ms, to 26.66 ms", poly1, 0.02666}}) {
      StableDelaySet set;
      const Timing t = time_ms(c.tau_max > 0.03 ? 1 : std::max(3, reps / 3), [&] { set = rig_loop_stable_delays(m.stories, c.loop, c.tau_max); });
      std::printf("  %-30s %9.1f (%9.1f) ms  %d maps, %zu interval(s)\n", c.what, t.median_ms, t.min_ms, set.evaluations,
                  set.intervals.size());
    }
    const int points = quick ? 30 : 100;
    const Timing chart = time_ms(1, [&] {
      for (int ic = 0; ic < points; ++ic)
        for (int ia = 0; ia < points; ++ia) {
          RigLoop l = poly1;
          l.compensation.compensated_delay_s = 0.01866 * ic / (points - 1);
          sink = sink + LiftedLoop(m.stories, l, 0.01866 * ia / (points - 1)).spectral_radius();
        }
    });
    std::printf("  poly:1 chart, %d x %d points to 18.66 ms: %.1f ms\n", points, points, chart.median_ms);
  }
  // 5. Where to cut (issue 20): every top block and single tested column of a 50-storey uniform
  // frame (99 partitions), all four methods with the critical modes traced, as `partition` runs.
  {
    const FrameModel m = make_uniform_frame(50, 1);
    const auto methods = select_methods(std::nullopt, 1, 1.0 / 2048);
    const std::vector<Partition> parts = runnable_partitions(m.stories.size(), 0);
    std::vector<PartitionResult> rows;
    const Timing t = time_ms(quick ? 1 : 3, [&] { rows = analyse_partitions(m, parts, methods); });
    std::printf("partition, 50-storey uniform frame: %zu partitions x %zu methods in %.1f (%.1f) ms\n", parts.size(), methods.size(),
                t.median_ms, t.min_ms);
    sink = sink + rows.front().ranking_tau_s;
  }
  return sink > 0.0 ? 0 : 1;
}
