// rths-actuator: the actuator / shaking-table node on a CAN bus, carrying the physical substructure
// of MODEL.toml (sim::ActuatorNode over a SocketCAN port).
//   rths-actuator MODEL.toml --can IFACE --excitation sine-sweep|RECORD [--scale-g G] --delay-s T
//                 [--dt S] [--dynamics none|first:T|third:T,FN,ZETA] [--sample-lead-s L]
//                 [--noise-m S] [--noise-n S] [--jitter-s S] [--ramp DELAY_END,T0,T1]
//                 [--drop-rate P] [--corrupt-rate P] [--silence S[,FOR]] [--stuck-at S] [--restart-at S]
//                 [--force-lsb-n X] [--displacement-lsb-m X] [--log FILE] [--json FILE]
//                 [--idle-exit-s S] [--max-run-s S]
// It answers every command at once (actuator_node.hpp) and exits when the controller has
// finished (COMPLETED / TRIPPED) and sent nothing for --idle-exit-s, on SIGINT/SIGTERM, or after
// --max-run-s. Exit codes: 0 done, 1 internal error, 2 bad input, 3 the summary not written, 4 the
// bus could not be opened or failed.

#include <CLI/CLI.hpp>
#include <poll.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <tuple>
#include <fstream>
#include <new>
#include <nlohmann/json.hpp>

#include "actuator_node.hpp"
#include "actuator_option.hpp"
#include "candump_sidecar.hpp"
#include "delay_list.hpp"
#include "excitation_options.hpp"
#include "model_file.hpp"
#include "model_options.hpp"
#include "specimen.hpp"
#include "rths/hal/linux/candump_log_writer.hpp"
#include "rths/hal/linux/linux_monotonic_clock.hpp"
#include "rths/hal/linux/socketcan_port.hpp"
#include "rths/version.hpp"
#include "value_range.hpp"

namespace {

using namespace rths;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<double> numbers(const std::string& text, const char* option) {
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string part = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    try {
      std::size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw BadInput(std::string(option) + ": '" + part + "' is not a number");
    }
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return v;
}

std::string numbers_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

int run(int argc, char** argv) {
  CLI::App app{"rths-actuator " + std::string(kVersion) + ": the actuator node with the physical substructure, on CAN"};
  app.set_version_flag("--version", std::string("rths-actuator ") + kVersion);
  app.footer("Exit codes: 0 done, 1 internal error, 2 bad input, 3 the summary (--json) not written, 4 the bus could not "
             "be opened or failed. See docs/cli.md.");
  sim::ExcitationOptions excitation;
  analysis::ModelArgument model_arg;
  std::string iface = "vcan0", dynamics, ramp, silence, log_path, json_path;
  double delay = 0.0, dt = 0.0, lead = 100e-6, noise_m = 0.0, noise_n = 0.0, jitter = 0.0, drop = 0.0,
         corrupt = 0.0, stuck = -1.0, restart = -1.0, force_lsb = 0.0, disp_lsb = 0.0, idle_exit = 1.0, max_run = 3600.0;
  analysis::add_model_argument(app, model_arg, "Model file (TOML): the physical stories are simulated here");
  app.add_option("--can", iface, "CAN interface")->capture_default_str();
  sim::add_excitation_options(app, excitation);  // the shaking table's ground motion
  std::string delay_text;
  app.add_option("--delay-s", delay_text, "Actuator pure delay [s]; T1,T2,...: one per actuator, in the order of the interface stories")
      ->required();
  app.add_option("--dt", dt, "Controller tick [s] (default: the model's dt_s)");
  app.add_option("--dynamics", dynamics, "none | first:T | third:T,FN,ZETA (default: the model's [actuator], else none)");
  int rk4_steps = 4;
  double cfg_stroke = 0.15, cfg_force = 2e4;
  // --substeps: the old spelling, kept as an alias (rths-controller's --substeps is the multi-rate loop).
  app.add_option("--rk4-steps,--substeps", rk4_steps, "RK4 steps of the specimen per tick (4 at 2048 Hz: h = 122 us; --substeps: the old name)")
      ->capture_default_str();
  app.add_option("--sample-lead-s", lead, "Feedback sampled this long before the controller's next tick")->capture_default_str();
  app.add_option("--noise-m", noise_m, "Displacement sensor noise, standard deviation [m]");
  app.add_option("--noise-n", noise_n, "Force sensor noise, standard deviation [N]");
  app.add_option("--jitter-s", jitter, "Delay jitter, standard deviation [s]");
  app.add_option("--ramp", ramp, "Delay ramp END_DELAY_S,T0,T1 (run time)");
  app.add_option("--drop-rate", drop, "Feedback frames dropped [0..1]");
  app.add_option("--corrupt-rate", corrupt, "Feedback frames sent with a bad CRC [0..1]");
  app.add_option("--silence", silence, "Send nothing from run time S (for FOR s; default for good): S[,FOR]");
  app.add_option("--stuck-at", stuck, "Measured values freeze from this run time [s]");
  app.add_option("--restart-at", restart, "The node restarts at this run time [s] (50 ms without answers)");
  double duplicate = 0.0, frozen = -1.0, force_nan = -1.0;
  std::string counter_jump, force_offset;
  app.add_option("--duplicate-rate", duplicate, "Feedback frames sent twice, same counter [0..1]");
  app.add_option("--counter-jump-at", counter_jump, "The feedback counter skips BY values (default 5) once at run time S: S[,BY]");
  app.add_option("--counter-frozen-at", frozen, "The feedback counter stops advancing from this run time [s]");
  app.add_option("--force-nan-at", force_nan, "The force sensor reads NaN from this run time [s] (sensor fault)");
  app.add_option("--force-offset", force_offset, "The force reads N newtons more from run time S: S,N");
  app.add_option("--force-lsb-n", force_lsb, "Protocol force LSB [N] (default 0.5; both nodes must agree)");
  app.add_option("--displacement-lsb-m", disp_lsb, "Protocol displacement LSB [m] (default 5e-6)");
  app.add_option("--stroke-limit-m", cfg_stroke, "Node stroke limit [m] (LIMIT_ACTIVE, FAULT)")->capture_default_str();
  app.add_option("--force-limit-n", cfg_force, "Node force limit [N]")->capture_default_str();
  app.add_option("--log", log_path, "Log every frame sent and received (candump -L format)");
  app.add_option("--json", json_path, "Write the node's summary (JSON)");
  app.add_option("--idle-exit-s", idle_exit, "Exit this long after the controller finished and went quiet")->capture_default_str();
  app.add_option("--max-run-s", max_run, "Exit after this long in any case")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  const analysis::FrameModel model = analysis::load_model_file(model_arg.path, model_arg.settings);
  sim::ActuatorNodeConfig cfg;
  // Given, a value is used or refused, never replaced by the default it resembles (--dt 0).
  cfg.dt_s = app.count("--dt") > 0 ? analysis::require_in_range("--dt", dt, analysis::kTimeStepRange) : model.integration.dt_s;
  // Each option in its range, by name (the node's own validate() below speaks of its fields).
  using analysis::require_in_range;
  const auto given = [&](const char* name) { return app.count(name) > 0; };
  const std::tuple<const char*, double, analysis::ValueRange> ranged[] = {
        {"--jitter-s", jitter, analysis::kActuatorDelayRange},
        {"--noise-m", noise_m, analysis::kDisplacementNoiseRange}, {"--noise-n", noise_n, analysis::kForceNoiseRange},
        {"--drop-rate", drop, analysis::kFrameRateRange}, {"--corrupt-rate", corrupt, analysis::kFrameRateRange},
        {"--duplicate-rate", duplicate, analysis::kFrameRateRange}, {"--stuck-at", stuck, analysis::kRunTimeRange},
        {"--restart-at", restart, analysis::kRunTimeRange}, {"--counter-frozen-at", frozen, analysis::kRunTimeRange},
        {"--force-nan-at", force_nan, analysis::kRunTimeRange}, {"--idle-exit-s", idle_exit, analysis::kRunTimeRange},
        {"--max-run-s", max_run, analysis::kRunTimeRange}};
  for (const auto& [name, value, range] : ranged)
    if (given(name)) require_in_range(name, value, range);
  if (given("--sample-lead-s") && !(lead >= 0.0 && lead < cfg.dt_s))
    throw BadInput("--sample-lead-s must be in [0, dt) = [0, " + std::to_string(cfg.dt_s) + ") s (got " + std::to_string(lead) + ")");
  const std::vector<double> delays = sim::parse_delay_list(delay_text, model);
  delay = delays.front();
  cfg.actuator.delay_s = delay;
  if (delays.size() > 1) cfg.actuator.delays_s = delays;
  if (const std::string e = analysis::actuator_from_option("rths-actuator", "--dynamics", given("--dynamics"), dynamics, model, cfg.actuator);
      !e.empty())
    throw BadInput(e);
  cfg.actuator.jitter_s = jitter;
  if (!ramp.empty()) {
    const auto v = numbers(ramp, "--ramp");
    if (v.size() != 3) throw BadInput("--ramp takes END_DELAY_S,T0,T1");
    require_in_range("--ramp END_DELAY_S", v[0], analysis::kActuatorDelayRange);
    require_in_range("--ramp T0", v[1], analysis::kRunTimeRange);
    require_in_range("--ramp T1", v[2], analysis::kRunTimeRange);
    if (!(v[2] > v[1])) throw BadInput("--ramp: T1 must be after T0 (got T0 = " + numbers_text(v[1]) + " s, T1 = " + numbers_text(v[2]) + " s)");
    cfg.actuator.ramp_end_delay_s = v[0], cfg.actuator.ramp_start_s = v[1], cfg.actuator.ramp_end_s = v[2];
  }
  cfg.sample_lead_s = lead;
  cfg.specimen_rk4_steps = rk4_steps;
  cfg.stroke_limit_m = cfg_stroke;
  cfg.force_limit_N = cfg_force;
  cfg.displacement_noise_m = noise_m;
  cfg.force_noise_N = noise_n;
  cfg.faults.feedback_drop_rate = drop;
  cfg.faults.feedback_corrupt_rate = corrupt;
  if (!silence.empty()) {
    const auto v = numbers(silence, "--silence");
    if (v.empty() || v.size() > 2) throw BadInput("--silence takes S or S,FOR");
    cfg.faults.silence_at_s = require_in_range("--silence S", v[0], analysis::kRunTimeRange);
    if (v.size() == 2) cfg.faults.silence_for_s = require_in_range("--silence FOR", v[1], analysis::kRunTimeRange);
  }
  cfg.faults.stuck_at_s = stuck;
  cfg.faults.restart_at_s = restart;
  cfg.faults.feedback_duplicate_rate = duplicate;
  if (!counter_jump.empty()) {
    const auto v = numbers(counter_jump, "--counter-jump-at");
    if (v.empty() || v.size() > 2) throw BadInput("--counter-jump-at takes S or S,BY");
    cfg.faults.counter_jump_at_s = require_in_range("--counter-jump-at S", v[0], analysis::kRunTimeRange);
    if (v.size() == 2) {
      if (v[1] != std::floor(v[1])) throw BadInput("--counter-jump-at: BY must be a whole number 1..15");
      cfg.faults.counter_jump_by = static_cast<int>(v[1]);
    }
  }
  cfg.faults.counter_frozen_at_s = frozen;
  cfg.faults.force_nan_at_s = force_nan;
  if (!force_offset.empty()) {
    const auto v = numbers(force_offset, "--force-offset");
    if (v.size() != 2) throw BadInput("--force-offset takes S,N");
    cfg.faults.force_offset_at_s = require_in_range("--force-offset S", v[0], analysis::kRunTimeRange);
    cfg.faults.force_offset_N = v[1];
  }
  if (app.count("--force-lsb-n") > 0)
    cfg.protocol.scaling.force_lsb_n = analysis::require_in_range("--force-lsb-n", force_lsb, analysis::kForceLsbRange);
  if (app.count("--displacement-lsb-m") > 0)
    cfg.protocol.scaling.displacement_lsb_m =
        analysis::require_in_range("--displacement-lsb-m", disp_lsb, analysis::kDisplacementLsbRange);
  cfg.protocol.actuator_count = static_cast<std::uint8_t>(sim::Specimen(model.stories).interface_stories());
  if (const std::string e = sim::validate(cfg, model.stories); !e.empty())
    throw BadInput("the node's configuration (options and " + model_arg.path + "): " + e);

  const sim::GroundMotion ground = sim::load_excitation(app, excitation, cfg.dt_s);

  hal::LinuxMonotonicClock clock;
  hal::SocketCanPort port(clock);
  if (port.open(iface.c_str()) != hal::SocketCanOpenStatus::ok) {
    std::fprintf(stderr, "rths-actuator: %s\n", port.last_error());
    return 4;
  }
  sim::CandumpLogFiles logs;
  hal::CandumpLogWriter& log = logs.writer();
  if (!log_path.empty()) {
    const std::string e =
        logs.open(log_path, sim::open_candump_sidecar(log_path, "rths-actuator", analysis::model_sha256_hex(model), iface, cfg.protocol));
    if (!e.empty()) {
      std::fprintf(stderr, "rths-actuator: %s\n", e.c_str());
      return 4;
    }
    port.set_log_sink(&log);
  }
  sim::ActuatorNode node(port, model.stories, cfg, [&ground](double t) { return sim::accel_at(ground, t); });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const double t0 = static_cast<double>(clock.now_ns()) * 1e-9;
  double finished_at = -1.0;
  std::uint32_t commands_seen = 0;
  double last_change = t0;
  bool bus_off = false;
  pollfd pfd{port.native_handle(), POLLIN, 0};
  while (!g_stop.load()) {
    ::poll(&pfd, 1, 1);  // wake on a frame, or every millisecond for the timers
    const double now = static_cast<double>(clock.now_ns()) * 1e-9;
    node.poll(now);
    if (node.counters().commands != commands_seen) commands_seen = node.counters().commands, last_change = now;
    const auto cs = node.controller_state();
    const bool done = cs == protocol::ControllerState::completed || cs == protocol::ControllerState::tripped;
    if (done && finished_at < 0.0) finished_at = now;
    if (finished_at >= 0.0 && now - last_change > idle_exit) break;
    if (now - t0 > max_run) break;
    // Bus-off: the node keeps running, like a drive whose CAN controller left the bus: its sends
    // fail (counted), the missing commands time it out and it holds; it goes on once the bus is back.
    const bool off = port.bus_state() == hal::BusState::bus_off;
    if (off != bus_off) std::fprintf(stderr, "rths-actuator: %s %s\n", iface.c_str(), off ? "is bus-off" : "is back on the bus");
    bus_off = off;
  }
  port.set_log_sink(nullptr);
  const std::string log_error = logs.close();
  if (!log_error.empty()) std::fprintf(stderr, "rths-actuator: %s\n", log_error.c_str());

  const auto& c = node.counters();
  nlohmann::json j = analysis::provenance_json("rths-actuator", &model);
  j["interface"] = iface;
  j["delay_s"] = delay;
  if (delays.size() > 1) j["delays_s"] = delays;
  j["sample_lead_s"] = lead;
  j["controller_state"] = static_cast<int>(node.controller_state());
  j["node_state"] = static_cast<int>(node.state());
  j["commands"] = c.commands;
  j["command_errors"] = c.command_errors;
  j["command_lost_frames"] = node.command_sequence().lost_frames;
  j["command_timeouts"] = c.command_timeouts;
  j["feedback_sent"] = c.feedback_sent;
  j["feedback_dropped"] = c.feedback_dropped;
  j["feedback_corrupted"] = c.feedback_corrupted;
  j["silenced"] = c.silenced;
  j["feedback_silenced"] = c.feedback_silenced;
  j["send_failures"] = c.send_failures;
  j["restarts"] = c.restarts;
  j["next_feedback_counter"] = node.next_feedback_counter();
  j["ignored_while_restarting"] = c.ignored_while_restarting;
  j["feedback_duplicated"] = c.feedback_duplicated;
  j["feedback_clipped"] = c.feedback_clipped;
  j["sensor_faults"] = c.sensor_faults;
  std::vector<double> peak(node.peak_abs_displacement().data(), node.peak_abs_displacement().data() + node.peak_abs_displacement().size());
  j["peak_abs_physical_disp_m"] = peak;
  j["can"] = {{"sent", port.counters().sent}, {"received", port.counters().received},
              {"receive_dropped", port.counters().receive_dropped}, {"send_would_block", port.counters().send_would_block},
              {"send_no_buffer", port.counters().send_no_buffer}, {"bus_off_events", port.counters().bus_off_events}};
  if (!log_path.empty())
    j["log"] = {{"path", log_path}, {"sidecar", sim::candump_sidecar_path(log_path)}, {"written", log.written()},
                {"dropped", log.dropped()}, {"failed", !log_error.empty()}};
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << j.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "rths-actuator: could not write %s\n", json_path.c_str());
      return 3;
    }
  }
  std::printf("rths-actuator: %u commands, %u feedback frames sent (%u dropped, %u corrupted by request)\n", c.commands,
              c.feedback_sent, c.feedback_dropped, c.feedback_corrupted);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "rths-actuator: out of memory before the run started; check the option values against their "
                         "ranges (docs/cli.md)\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rths-actuator: %s\n", e.what());
    return 2;
  }
}
