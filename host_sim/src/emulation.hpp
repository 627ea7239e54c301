#pragma once
// One offline emulation run as the command line asks for it: paper or rig mode, with a
// no-delay reference run for the error figure, and the summary a lab reads first.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "excitation.hpp"
#include "model_file.hpp"
#include "paper_emulator.hpp"
#include "rig_emulator.hpp"

namespace rths::sim {

enum class EmulationMode { paper, rig };

struct EmulationRequest {
  analysis::FrameModel model;
  GroundMotion ground;                 // at any step; sampled by interpolation
  EmulationMode mode = EmulationMode::paper;
  double dt_s = 0.0;                   // 0: the model's
  double delay_s = 0.0;
  double actuator_time_constant_s = 0.0;
  control::ControllerConfig controller{};
  std::optional<limit::LimitArtifact> limit;
  ControllerScalar scalar = ControllerScalar::float64;
  double divergence_factor = 10.0;     // diverged: |x| beyond this x the no-delay peak
};

struct EmulationResult {
  nlohmann::json summary;   // stable, peak_abs_disp_m, rms_error_vs_target, tripped, trip_reason, trip_time_s, ...
  std::string csv;          // time history
  std::string error;        // non-empty: could not run (the reason)
};

EmulationResult emulate(const EmulationRequest& req);

}  // namespace rths::sim
