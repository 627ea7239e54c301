#pragma once
// Builds the limit artifact for a model: the smaller of the discrete-pade and discrete-exact
// critical delays at the controller's time step.

#include <nlohmann/json.hpp>

#include "critical_delay.hpp"
#include "model_file.hpp"
#include "rths/limit/limit_artifact.hpp"

namespace rths::analysis {

struct LimitBuild {
  limit::LimitArtifact artifact{};          // sealed
  std::vector<CriticalDelayResult> results;  // both discrete methods
  nlohmann::json provenance;
};

class LimitBuildError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Preconditions: dt_s > 0. Throws LimitBuildError when no critical delay exists (the loop is
// stable for every delay, or unstable without delay); std::invalid_argument when margin_s is
// not in [0, tau_cr).
LimitBuild build_limit(const FrameModel& model, double dt_s, double margin_s, int pade_order);

}  // namespace rths::analysis
