#pragma once
// The --compensation option shared by rths-analyze, rths-sim and rths-controller: none | poly:N (N = 0..3) | adaptive.

#include <string>

#include "rths/control/controller_config.hpp"

namespace rths::analysis {

// Sets config.compensation (and polynomial_order for poly:N). Returns "" on success, else the
// error message naming the option and the text; config is then unchanged.
inline std::string parse_compensation(const std::string& text, control::ControllerConfig& config) {
  if (text == "none") {
    config.compensation = control::CompensationMode::none;
  } else if (text == "adaptive") {
    config.compensation = control::CompensationMode::adaptive;
  } else if (text.rfind("poly:", 0) == 0 && text.size() == 6 && text[5] >= '0' && text[5] <= '3') {
    config.compensation = control::CompensationMode::polynomial;
    config.polynomial_order = text[5] - '0';
  } else {
    return "--compensation must be none, poly:0..poly:3 or adaptive (got '" + text + "')";
  }
  return {};
}

}  // namespace rths::analysis
