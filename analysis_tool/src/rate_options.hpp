#pragma once
// The multi-rate options shared by rths-analyze, rths-sim and rths-controller:
//   --substeps N              control ticks per integration step (1: single rate)
//   --command-order P         predictor-corrector order 1..3 (with N > 1)
//   --target-latency-ticks L  the integration is spread over L + 1 ticks; its target reaches the
//                             command generator at tick L of the block (0..N-1)
// Header-only: only the programs' main files, which link CLI11, include it.

#include <CLI/CLI.hpp>
#include <string>

#include "rths/control/command_generator.hpp"
#include "rths/control/controller_config.hpp"

namespace rths::analysis {

struct RateOptions {
  int substeps = 1;
  int command_order = 3;
  int target_latency_ticks = 0;
};

inline void add_rate_options(CLI::App& app, RateOptions& o) {
  app.add_option("--substeps", o.substeps, "Control ticks per integration step (multi-rate loop; 1: single rate)")
      ->capture_default_str();
  app.add_option("--command-order", o.command_order, "Predictor-corrector order 1..3 between integration targets")
      ->capture_default_str();
  app.add_option("--target-latency-ticks", o.target_latency_ticks,
                 "Ticks the integration is spread over, minus one: its target reaches the generator then (0..N-1)")
      ->capture_default_str();
}

// "" when the options are usable, else the error naming the option and the value.
inline std::string check_rate_options(const RateOptions& o) {
  if (o.substeps < 1 || o.substeps > control::kMaxSubsteps)
    return "--substeps must be 1.." + std::to_string(control::kMaxSubsteps) + " (got " + std::to_string(o.substeps) + ")";
  if (o.command_order < 1 || o.command_order > control::kMaxCommandOrder)
    return "--command-order must be 1..3 (got " + std::to_string(o.command_order) + ")";
  if (o.target_latency_ticks < 0 || o.target_latency_ticks >= o.substeps)
    return "--target-latency-ticks must be 0.." + std::to_string(o.substeps - 1) + " for --substeps " +
           std::to_string(o.substeps) + " (got " + std::to_string(o.target_latency_ticks) + ")";
  return {};
}

inline void apply_rate_options(const RateOptions& o, control::ControllerConfig& cfg) {
  cfg.substeps = o.substeps;
  cfg.command_order = o.command_order;
  cfg.target_latency_ticks = o.target_latency_ticks;
}

}  // namespace rths::analysis
