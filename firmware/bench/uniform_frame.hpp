#pragma once
// The benchmarks' frame: N numerical stories under one physical story, uniform (1 t, 5 Hz, 5 %),
// as a fixed-size array like the firmware's models; and the controller settings they run with.

#include <array>
#include <cmath>

#include "rths/control/controller.hpp"
#include "rths/model/story.hpp"

namespace rths::bench {

template <int N>
std::array<model::Story, N + 1> uniform_frame() {
  std::array<model::Story, N + 1> s{};
  const double m = 1000.0, k = m * std::pow(2 * M_PI * 5.0, 2), c = 2 * 0.05 * std::sqrt(k * m);
  for (int i = 0; i < N; ++i) s[static_cast<std::size_t>(i)] = {m, k, c, model::Substructure::numerical, model::Substructure::numerical};
  s[N] = {m, k, c, model::Substructure::physical, model::Substructure::physical};
  return s;
}

// Adaptive compensation, the interlock on (armed with bench_limit()), limits far away so that
// nothing trips: every monitor runs every tick.
inline control::ControllerConfig bench_config() {
  control::ControllerConfig cfg;
  cfg.compensation = control::CompensationMode::adaptive;
  cfg.envelope = {10.0, 1e9, 1e9};  // checked every tick all the same
  cfg.force_limit_N = 1e12;
  return cfg;
}

// A limit artifact for the frame, made up for the benchmarks (not computed), for the loop of
// bench_config(): the rig-loop method with adaptive compensation, one stable interval [0, 50 ms)
// that no estimate leaves (the feedback is the command itself; the estimators stop at 60 ms), and
// the energy indicator's band at 50 rad/s (the frame's modes are 5-30 Hz; the band's cost does
// not depend on where it is).
template <int N>
limit::LimitArtifact bench_limit(const std::array<model::Story, N + 1>& stories, double dt_s, double lambda,
                                 int substeps = 1, int command_order = 3, int target_latency_ticks = 0) {
  limit::LimitArtifact a{};
  a.format_version = limit::kFormatVersion;
  a.tool_version = {{'b', 'e', 'n', 'c', 'h'}};
  a.method = limit::Method::rig_loop;
  a.critical_mode = 1;
  a.story_count = N + 1;
  a.tau_cr_s = 0.05;
  a.omega_cr_rad_s = 50.0;
  a.dt_s = dt_s;
  a.lambda = lambda;
  const limit::LoopRates r = limit::loop_rates(substeps, command_order, target_latency_ticks);
  a.substeps = r.substeps;
  a.command_order = r.command_order;
  a.target_latency_ticks = r.target_latency_ticks;
  a.compensation = control::compensation_of(bench_config());
  a.interval_count = 1;
  a.stable_intervals[0] = {0.0, a.tau_cr_s};
  a.model_sha256 = model::model_hash(stories.data(), stories.size());
  limit::seal(a);
  return a;
}

}  // namespace rths::bench
