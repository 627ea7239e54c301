#pragma once
// Inverse problem: the value of one story parameter that gives a target critical delay, e.g.
// the numerical mass that sets tau_cr of an experiment (the paper's cases C-1..C-10).

#include <optional>
#include <string>
#include <utility>

#include "critical_delay.hpp"
#include "model_file.hpp"
#include "value_range.hpp"

namespace rths::analysis {

enum class DesignParameter {
  mass,           // m; the story's frequency and damping ratio are kept (k, c follow)
  stiffness,      // k; m and the damping ratio are kept
  damping_ratio,  // zeta; m and k are kept
};
DesignParameter parse_design_parameter(const std::string& name);  // throws std::invalid_argument
const char* to_string(DesignParameter p);

struct DesignRequest {
  int story = 1;  // 1-based
  DesignParameter parameter = DesignParameter::mass;
  double target_tau_s = 0.0;
  DelayModel method;           // the method whose tau_cr is matched
  // Search range [lo, hi]; none: value/100 .. value*100, within the parameter's range.
  std::optional<std::pair<double, double>> range;
};

struct DesignResult {
  double value = 0.0;          // the parameter that meets the target
  CriticalDelayResult result;  // at that value (critical mode named)
  FrameModel model;            // the model with that value
};

class DesignError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Brackets the target on a log grid of the range, then bisects to 1e-10 relative in tau.
// Throws std::invalid_argument (ValueRangeError) for a target outside kDesignTargetTauRange or a
// range outside the parameter's (parameter_range) or with lo >= hi, and DesignError when the
// target is not reached in the range (naming the range it covers).
DesignResult design(const FrameModel& model, const DesignRequest& req);

// The model with one story parameter changed (see DesignParameter for what is kept).
FrameModel with_parameter(const FrameModel& model, int story, DesignParameter p, double value);
double parameter_value(const FrameModel& model, int story, DesignParameter p);
// The values a model file may give the parameter (value_range.hpp): the design searches no wider.
const ValueRange& parameter_range(DesignParameter p);

}  // namespace rths::analysis
