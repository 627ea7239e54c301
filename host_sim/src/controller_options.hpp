#pragma once
// The settings of the controller's loop, as rths-controller takes them: the excitation, the tick,
// the limit and the interlock, the compensation, the declared actuator, the command envelope, the
// deadline and the multi-rate options. rths-log evaluate takes the same ones to replay a
// controller's CAN log (log_replay.hpp): one list, checked one way, so that the replayed loop is
// the loop that ran. Header-only: the programs link CLI11, the libraries do not.

#include <CLI/CLI.hpp>

#include <cmath>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "actuator_option.hpp"
#include "compensation_option.hpp"
#include "excitation_options.hpp"
#include "limit_file.hpp"
#include "model_file.hpp"
#include "rate_options.hpp"
#include "rths/control/controller_config.hpp"
#include "rths/limit/limit_artifact.hpp"
#include "value_range.hpp"

namespace rths::sim {

// The loop as configured: what Controller::configure() and arm() are given.
struct ControllerSettings {
  analysis::FrameModel model;  // integration.dt_s is the tick
  double dt = 0.0;
  double duration = 0.0;  // 0: the whole record
  control::ControllerConfig controller;
  std::optional<limit::LimitArtifact> limit;
  std::string limit_path;  // where it was read from, for the messages
  GroundMotion ground;
};

// The options' text, before they are checked.
struct ControllerOptions {
  ExcitationOptions excitation;
  std::string limit_path, interlock = "on", compensation = "none", actuator;
  double dt = 0.0, duration = 0.0, compensated_delay = 0.0, deadline = -1.0;
  control::CommandEnvelopeConfig envelope{};
  double force_limit_N = control::ControllerConfig{}.force_limit_N;
  analysis::RateOptions rates;
  // The options add_controller_options added that shape the replayed loop: all but --limit, which
  // an evaluation also reads without a replay (rths-log evaluate of a history.csv).
  std::vector<const CLI::Option*> loop_options;
};

// excitation_required: false where the options are needed only for some inputs (rths-log
// evaluate of a history.csv needs none of them); resolve_controller_options then asks for it.
inline void add_controller_options(CLI::App& app, ControllerOptions& o, bool excitation_required = true) {
  const std::size_t before = app.get_options().size();
  add_excitation_options(app, o.excitation, excitation_required);
  app.add_option("--dt", o.dt, "Tick [s] (default: the model's dt_s)");
  app.add_option("--duration-s", o.duration, "Run length [s] (default: the whole record)");
  app.add_option("--limit", o.limit_path, "Limit artifact (JSON) from rths-analyze limit; required with --interlock on");
  app.add_option("--interlock", o.interlock, "on | off")->capture_default_str();
  app.add_option("--compensation", o.compensation, "none | poly:N | adaptive")->capture_default_str();
  app.add_option("--compensated-delay-s", o.compensated_delay, "poly:N: the delay to compensate");
  app.add_option("--actuator", o.actuator,
                 "none | first:T | third:T,FN,ZETA: the actuator's dynamics the controller declares (default: the "
                 "model's [actuator]); the limit must certify it, and its lag is taken off the delay estimate");
  app.add_option("--stroke-limit-m", o.envelope.stroke_m, "Stroke limit [m]")->capture_default_str();
  app.add_option("--velocity-limit-mps", o.envelope.velocity_mps, "Command velocity limit [m/s]")->capture_default_str();
  app.add_option("--acceleration-limit-mps2", o.envelope.acceleration_mps2, "Command acceleration limit [m/s^2]")
      ->capture_default_str();
  app.add_option("--force-limit-n", o.force_limit_N, "Force limit [N]")->capture_default_str();
  app.add_option("--deadline-s", o.deadline,
                 "Tick compute budget [s]: a tick that computes longer trips deadline_overrun (default: the tick; "
                 "0: not monitored, e.g. under valgrind)");
  analysis::add_rate_options(app, o.rates);
  const std::vector<CLI::Option*> added = app.get_options();
  for (std::size_t i = before; i < added.size(); ++i)
    if (added[i]->get_name() != "--limit") o.loop_options.push_back(added[i]);
}

// The options checked and applied, for the model. Throws std::invalid_argument naming the option
// and the value (and the readers' errors for the limit and the record). `program` prefixes the
// note that an option overrides the model file.
inline ControllerSettings resolve_controller_options(const CLI::App& app, const ControllerOptions& o, analysis::FrameModel model,
                                                     const std::string& program) {
  ControllerSettings s;
  s.model = std::move(model);
  if (app.count("--excitation") == 0) throw std::invalid_argument("--excitation is required: the record the controller ran");
  // Given, a value is used or refused, never replaced by the default it resembles (--dt 0).
  s.dt = app.count("--dt") > 0 ? analysis::require_in_range("--dt", o.dt, analysis::kTimeStepRange) : s.model.integration.dt_s;
  s.model.integration.dt_s = s.dt;
  s.ground = load_excitation(app, o.excitation, s.dt);
  if (app.count("--duration-s") > 0) s.duration = analysis::require_in_range("--duration-s", o.duration, analysis::kRunTimeRange);
  if (o.interlock != "on" && o.interlock != "off") throw std::invalid_argument("--interlock must be on or off");
  s.controller.interlock = o.interlock == "on";
  // A tick that computes for longer than its period trips (--deadline-s: another budget, 0 none).
  if (o.deadline != -1.0 && (!(o.deadline >= 0.0) || !std::isfinite(o.deadline))) throw std::invalid_argument("--deadline-s must be >= 0");
  s.controller.deadline_s = o.deadline == -1.0 ? s.dt : o.deadline;
  s.controller.envelope = o.envelope;
  s.controller.force_limit_N = o.force_limit_N;
  if (const std::string e = analysis::parse_compensation(o.compensation, s.controller); !e.empty()) throw std::invalid_argument(e);
  if (app.count("--compensated-delay-s") > 0)
    analysis::require_in_range("--compensated-delay-s", o.compensated_delay, analysis::kActuatorDelayRange);
  if (s.controller.compensation == control::CompensationMode::polynomial) s.controller.compensated_delay_s = o.compensated_delay;
  if (const std::string e = analysis::actuator_from_option(program, "--actuator", app.count("--actuator") > 0, o.actuator, s.model,
                                                           s.controller.actuator);
      !e.empty())
    throw std::invalid_argument(e);
  if (const std::string e = analysis::check_rate_options(o.rates); !e.empty()) throw std::invalid_argument(e);
  analysis::apply_rate_options(o.rates, s.controller);
  if (s.controller.interlock) {
    if (o.limit_path.empty()) throw std::invalid_argument("--interlock on needs --limit FILE (from rths-analyze limit)");
    s.limit = analysis::read_limit_file(o.limit_path);
    s.limit_path = o.limit_path;
  } else if (!o.limit_path.empty()) {
    // Refused rather than ignored: nothing would check the file, and it reads as if something had.
    throw std::invalid_argument("--limit is not read with --interlock off: drop it, or turn the interlock on");
  }
  return s;
}

// The record as the run uses it: cut to --duration-s when that is shorter (a record cut to
// length). Throws std::invalid_argument for a bad sample or step.
inline std::vector<double> run_samples(const ControllerSettings& s) {
  std::vector<double> samples = s.ground.accel_mps2;
  for (const double a : samples)
    if (!std::isfinite(a)) throw std::invalid_argument("the ground motion has a bad sample or step");
  if (samples.empty() || !(s.ground.dt_s > 0.0)) throw std::invalid_argument("the ground motion has a bad sample or step");
  if (s.duration > 0.0 && s.duration < s.ground.duration_s())
    samples.resize(static_cast<std::size_t>(std::floor(s.duration / s.ground.dt_s)) + 1);
  return samples;
}

}  // namespace rths::sim
