#pragma once
// --delay-s as rths-sim and rths-actuator take it: one delay [s] for every actuator, or one per
// actuator, T1,T2,..., in the order of the model's interface stories (ServoActuator's delays_s).
// Header-only, as the other option helpers.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "model_file.hpp"
#include "number_list.hpp"
#include "rths/model/partition.hpp"
#include "value_range.hpp"

namespace rths::sim {

// The delays of the text, each in analysis::kActuatorDelayRange; a list must have one delay per
// interface story of `model`. Throws std::invalid_argument naming --delay-s.
inline std::vector<double> parse_delay_list(const std::string& text, const analysis::FrameModel& model) {
  const std::optional<std::vector<double>> given = analysis::number_list(text);
  if (!given) throw std::invalid_argument("--delay-s must be a delay [s] or one per actuator, T1,T2 (got '" + text + "')");
  std::vector<double> delays;
  for (const double v : *given) delays.push_back(analysis::require_in_range("--delay-s", v, analysis::kActuatorDelayRange));
  if (delays.size() > 1) {
    const int actuators = static_cast<int>(model::interface_count(model.stories.data(), model.stories.size()));
    if (static_cast<int>(delays.size()) != actuators)
      throw std::invalid_argument(std::string("--delay-s has ") + std::to_string(delays.size()) + " delays, the model has " +
                                  std::to_string(actuators) + " actuator" + (actuators == 1 ? "" : "s") + " (one per interface story)");
  }
  return delays;
}

}  // namespace rths::sim
