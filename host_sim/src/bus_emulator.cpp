#include "bus_emulator.hpp"

#include <cmath>

#include "bus_loop.hpp"
#include "loop_size.hpp"

namespace rths::sim {

std::string validate(const BusLoopFaults& f) {
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!nonneg(f.latency_s)) return "bus latency_s must be finite and >= 0";
  if (!nonneg(f.jitter_s)) return "bus jitter_s must be finite and >= 0";
  if (!nonneg(f.tick_duration_s) || !nonneg(f.overrun_duration_s)) return "tick durations must be finite and >= 0";
  if (!nonneg(f.bus_off_for_s)) return "bus_off_for_s must be finite and >= 0";
  if (!std::isfinite(f.overrun_at_s) || !std::isfinite(f.bus_off_at_s)) return "fault times must be finite (< 0: off)";
  return {};
}

RigRun run_bus_mode(const std::vector<model::Story>& stories, const BusOptions& options, const BusLoopFaults& faults) {
  return bus_loop::run_sized(loop_size(stories), stories, options, faults);
}

}  // namespace rths::sim
