#pragma once
// The actuator-dynamics option shared by rths-analyze (--actuator), rths-sim (--actuator) and
// rths-actuator (--dynamics): none | first:T | third:T,FN,ZETA, the model file's [actuator] table
// on the command line (model::Actuator; the same value ranges). An option given overrides the
// model's table, and the programs say so (override_note).

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "model_file.hpp"
#include "rths/model/actuator.hpp"
#include "value_range.hpp"

namespace rths::analysis {

// Parses `text` for the option `name` into `out`. "" on success, else the error naming the option;
// out is then unchanged.
inline std::string parse_actuator_option(const std::string& name, const std::string& text, model::Actuator& out) {
  auto numbers = [](const std::string& list, std::vector<double>& v) {
    std::size_t pos = 0;
    while (pos <= list.size()) {
      const std::size_t comma = list.find(',', pos);
      const std::string item = list.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      char* end = nullptr;
      const double x = std::strtod(item.c_str(), &end);
      if (item.empty() || end != item.c_str() + item.size()) return false;
      v.push_back(x);
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    return true;
  };
  model::Actuator a;
  std::vector<double> v;
  if (text == "none") {
    out = a;
    return {};
  }
  if (text.rfind("first:", 0) == 0) {
    if (!numbers(text.substr(6), v) || v.size() != 1) return name + " first:T takes one number, the time constant in s (got '" + text + "')";
    a.dynamics = model::ActuatorDynamics::first_order;
    a.time_constant_s = v[0];
  } else if (text.rfind("third:", 0) == 0) {
    if (!numbers(text.substr(6), v) || v.size() != 3)
      return name + " third:T,FN,ZETA takes three numbers: the valve's time constant in s, the natural frequency in Hz, the damping ratio (got '" + text + "')";
    a.dynamics = model::ActuatorDynamics::third_order;
    a.time_constant_s = v[0];
    a.natural_frequency_hz = v[1];
    a.damping_ratio = v[2];
  } else {
    return name + " must be none, first:T or third:T,FN,ZETA (got '" + text + "')";
  }
  if (std::string e = range_error(name + " T", a.time_constant_s, kServoTimeConstantRange); !e.empty()) return e;
  if (a.dynamics == model::ActuatorDynamics::third_order) {
    if (std::string e = range_error(name + " FN", a.natural_frequency_hz, kOilColumnFrequencyRange); !e.empty()) return e;
    if (std::string e = range_error(name + " ZETA", a.damping_ratio, kOilColumnDampingRange); !e.empty()) return e;
  }
  out = a;
  return {};
}

// The note a program prints (stderr) when an option replaces the model file's [actuator] table.
inline std::string override_note(const std::string& program, const std::string& name, const std::string& text) {
  return program + ": " + name + " " + text + " overrides the model file's [actuator] table\n";
}

// The actuator a program runs: the model's [actuator], or, when the option `name` was given, its
// `text` parsed, with override_note on stderr if the model had a table. "" on success, else the
// error naming the option (out is then the model's).
inline std::string actuator_from_option(const std::string& program, const std::string& name, bool given, const std::string& text,
                                        const FrameModel& model, model::Actuator& out) {
  out = model.actuator;
  if (!given) return {};
  if (std::string e = parse_actuator_option(name, text, out); !e.empty()) return e;
  if (model.actuator_given) std::cerr << override_note(program, name, text);
  return {};
}

}  // namespace rths::analysis
