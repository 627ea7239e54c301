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

// Adaptive compensation, interlock off (no limit needed; the monitors' arithmetic is the same
// either way), limits far away so that nothing trips.
inline control::ControllerConfig bench_config() {
  control::ControllerConfig cfg;
  cfg.interlock = false;
  cfg.compensation = control::CompensationMode::adaptive;
  cfg.envelope = {10.0, 1e9, 1e9};  // checked every tick all the same
  cfg.force_limit_N = 1e12;
  return cfg;
}

}  // namespace rths::bench
