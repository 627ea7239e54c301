#pragma once
// One offline emulation run as the command line asks for it: paper, rig or bus mode, with a
// no-delay reference run for the error figure, and the summary a lab reads first.

#include <nlohmann/json.hpp>
#include <functional>
#include <optional>
#include <string>

#include "bus_emulator.hpp"
#include "excitation.hpp"
#include "model_file.hpp"
#include "paper_emulator.hpp"
#include "rig_emulator.hpp"

namespace rths::sim {

// paper: paper_emulator.hpp; rig: rig_emulator.hpp; bus: bus_emulator.hpp (rig mode through the
// CAN frames: ControllerNode and the actuator node over an in-process bus).
enum class EmulationMode { paper, rig, bus };

struct EmulationRequest {
  analysis::FrameModel model;
  GroundMotion ground;                 // at any step; sampled by interpolation
  EmulationMode mode = EmulationMode::paper;
  double dt_s = 0.0;                   // 0: the model's
  double delay_s = 0.0;
  std::vector<double> delays_s;       // rig and bus mode: one per actuator when they differ (empty: delay_s each)
  model::Actuator actuator;           // rig and bus mode: the actuator's dynamics (the model's [actuator], or the
                                      // option), which the controller declares too (ControllerConfig::actuator)
  control::ControllerConfig controller{};
  std::optional<limit::LimitArtifact> limit;
  ControllerScalar scalar = ControllerScalar::float64;  // bus mode: float64 only
  protocol::Scaling bus_scaling{};     // bus mode: the frames' LSBs (default: rths-controller's)
  double sample_lead_s = 0.0;          // bus mode: the node samples this long before the next tick
  hal::LogSink* can_log = nullptr;     // bus mode: the controller's frames (BusOptions::log)
  std::function<void(double)> progress;  // rig and bus mode: RigOptions::progress
  double divergence_factor = 10.0;     // diverged: |x| beyond this x the no-delay peak
  // Rig mode: the specimen as built, when it differs from the model (RigOptions::specimen;
  // empty: as modelled). The no-delay reference stays the model's.
  std::vector<model::Story> specimen_as_built;
};

struct EmulationResult {
  nlohmann::json summary;   // stable, peak_abs_disp_m, rms_error_vs_target_ratio, tripped, trip_reason, trip_time_s, ...
  std::string csv;          // time history
  std::string error;        // non-empty: could not run (the reason)
};

EmulationResult emulate(const EmulationRequest& req);

}  // namespace rths::sim
