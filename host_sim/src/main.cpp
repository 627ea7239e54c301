// rths-sim: offline emulation of whole hybrid tests (no CAN hardware; bus mode runs the protocol
// over an in-process bus).
//   rths-sim emulate MODEL.toml --excitation sine-sweep|RECORD [--scale-g G] --delay-s T
//            [--dt S] [--mode paper|rig|bus] [--compensation none|poly:N|adaptive] [--interlock on|off]
//            [--limit FILE] [--force-lsb-n X] [--displacement-lsb-m X] [--sample-lead-s S]
//            --out DIR [--json]
// Exit codes: 0 ran (whatever the outcome: read the summary), 1 internal error, 2 bad input,
// 3 output not written.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <new>
#include <vector>

#include "actuator_option.hpp"
#include "candump_sidecar.hpp"
#include "compensation_option.hpp"
#include "emulation.hpp"
#include "delay_list.hpp"
#include "excitation_options.hpp"
#include "limit_file.hpp"
#include "model_options.hpp"
#include "output_dir.hpp"
#include "plot.hpp"
#include "progress.hpp"
#include "rate_options.hpp"
#include "specimen.hpp"
#include "rths/version.hpp"
#include "value_range.hpp"

namespace {

// "delay 2 ms", or "delays 1, 3 ms" with one per actuator.
std::string delays_label(const rths::sim::EmulationRequest& req) {
  if (req.delays_s.empty()) return std::string("delay ") + rths::analysis::gp_number(req.delay_s * 1e3, 4) + " ms";
  std::string t = "delays ";
  for (std::size_t j = 0; j < req.delays_s.size(); ++j) t += std::string(j ? ", " : "") + rths::analysis::gp_number(req.delays_s[j] * 1e3, 4);
  return t + " ms";
}

using namespace rths;

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// An output that could not be written (exit 3); the files of the run are a set: none changed.
struct WriteFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// displacement.png and .svg: every floor with its no-delay reference (dashed, same colour), and
// in rig and bus mode a second panel with each actuator's target, command and measured
// displacement; the trip or the divergence marked, and the time axis cut 2 s after it (a run that
// tripped at 0.25 s would otherwise be 30 s of flat lines). Columns as history.csv writes them.
std::string plot_script(const sim::EmulationRequest& req, const nlohmann::json& summary) {
  const auto& stories = req.model.stories;
  const std::size_t floors = stories.size();
  const bool rig = req.mode != sim::EmulationMode::paper;
  const int actuators = rig ? sim::Specimen(stories).interface_stories() : 0;
  const std::size_t ref_col = 3 + floors + (rig ? 4 * static_cast<std::size_t>(actuators) + 1 + static_cast<std::size_t>(actuators) : 0);
  double end_s = req.ground.duration_s();
  std::string event;
  double event_s = -1.0;
  if (summary["tripped"].get<bool>()) {
    event_s = summary["trip_time_s"].get<double>();
    event = "TRIPPED (" + summary["trip_reason"].get<std::string>() + ") at " + analysis::gp_number(event_s, 4) + " s";
  } else if (!summary["divergence_time_s"].is_null()) {
    event_s = summary["divergence_time_s"].get<double>();
    event = "diverged (10 x the no-delay peak) at " + analysis::gp_number(event_s, 4) + " s";
  }
  if (event_s >= 0.0) end_s = std::min(end_s + 1.0, event_s + 2.0);
  // Fixed margins: the panels line up whatever their keys' widths.
  std::string b = "set datafile separator ','\nset grid\nset key outside right\nset lmargin at screen 0.08\n"
                  "set rmargin at screen 0.76\nset xrange [0:" + analysis::gp_number(end_s, 8) + "]\n";
  if (event_s >= 0.0) {
    // The label on the side of the line with more room, on an opaque box over the curves.
    const bool left_of_line = event_s > 0.5 * end_s;
    b += "set arrow 1 from " + analysis::gp_number(event_s, 10) + ", graph 0 to " + analysis::gp_number(event_s, 10) +
         ", graph 1 nohead lw 2 lc 'red' front\nset style textbox opaque noborder\nset label 1 " + analysis::gp_quote(event) +
         " at " + analysis::gp_number(event_s, 10) + ", graph 0.95 " + (left_of_line ? "right offset -0.7,0" : "left offset 0.7,0") +
         " tc 'red' boxed front\n";
  }
  const std::string title = req.model.name + ", " + (req.mode == sim::EmulationMode::paper ? "paper" : rig && req.mode == sim::EmulationMode::bus ? "bus" : "rig") +
                            " mode, " + delays_label(req);
  if (rig) b += "set multiplot layout 2,1 title " + analysis::gp_quote(title) + "\n";
  else b += "set title " + analysis::gp_quote(title) + "\n";
  b += "set ylabel 'floor displacement [m]'\n";
  if (!rig) b += "set xlabel 'time [s]'\n";
  b += "plot ";
  for (std::size_t j = 0; j < floors; ++j) {
    const bool numerical = stories[j].mass_from == model::Substructure::numerical;
    const std::string name = "floor " + std::to_string(j + 1) + (numerical ? " (numerical)" : " (physical)");
    b += (j ? ", " : "") + std::string("'history.csv' skip 1 using 1:") + std::to_string(j + 3) + " with lines lw 1.5 lc " +
         std::to_string(j + 1) + " title " + analysis::gp_quote(name) + ", 'history.csv' skip 1 using 1:" +
         std::to_string(ref_col + j) + " with lines dt 2 lc " + std::to_string(j + 1) + " title " +
         analysis::gp_quote(name + ", no delay");
  }
  b += "\n";
  if (rig) {
    b += "unset label 1\nset xlabel 'time [s]'\nset ylabel 'interface displacement [m]'\nplot ";
    for (int j = 0; j < actuators; ++j) {
      const std::size_t c = 3 + floors + 4 * static_cast<std::size_t>(j);
      const std::string a = actuators > 1 ? " " + std::to_string(j + 1) : "";
      b += (j ? ", " : "") + std::string("'history.csv' skip 1 using 1:") + std::to_string(c) + " with lines lw 1 lc 'black' title " +
           analysis::gp_quote("target" + a + " (numerical)") + ", 'history.csv' skip 1 using 1:" + std::to_string(c + 1) +
           " with lines dt 2 lw 1.5 lc 'blue' title " + analysis::gp_quote("command" + a) + ", 'history.csv' skip 1 using 1:" +
           std::to_string(c + 2) + " with lines lw 1.5 lc 'red' title " + analysis::gp_quote("measured" + a);
    }
    b += "\nunset multiplot\n";
  }
  return analysis::gp_png_and_svg("displacement", 1200, rig ? 800 : 600, 10, b);
}

double largest(const nlohmann::json& values) {
  double m = 0.0;
  for (const auto& v : values) m = std::max(m, v.get<double>());
  return m;
}

int run(int argc, char** argv) {
  CLI::App app{"rths-sim " + std::string(kVersion) + ": offline emulation of real-time hybrid tests"};
  app.set_version_flag("--version", std::string("rths-sim ") + kVersion);
  app.require_subcommand(1);
  app.footer("Exit codes: 0 ran (whatever the outcome: read the summary) or wrote the record, 1 internal error, 2 bad "
             "input, 3 output not written. See docs/cli.md.");
  sim::ExcitationOptions excitation;
  analysis::ModelArgument model_arg;
  std::string out_dir, mode = "paper", compensation = "none", interlock = "on", limit_path,
                                          scalar = "double", specimen_path, can_log_path;
  double delay = 0.0, dt = 0.0, tc = 0.0, comp_delay = -1.0, sample_lead = 0.0;
  std::string actuator_text, delay_text;
  protocol::Scaling scaling;  // bus mode: rths-controller's and rths-actuator's defaults
  // A stroke that lets an emulated divergence show; the rates of the firmware's envelope.
  const control::CommandEnvelopeConfig envelope_defaults;
  double stroke = 1.0, velocity = envelope_defaults.velocity_mps, acceleration = envelope_defaults.acceleration_mps2;
  bool json = false;
  analysis::RateOptions rates;
  auto* em = app.add_subcommand("emulate", "Run one emulated test and summarise it");
  analysis::add_model_argument(*em, model_arg);
  sim::add_excitation_options(*em, excitation);
  em->add_option("--delay-s", delay_text,
                 "Actuator delay [s]; T1,T2,...: one per actuator, in the order of their interface stories (rig and bus mode)")
      ->required();
  em->add_option("--dt", dt, "Time step [s] (default: the model's dt_s)");
  em->add_option("--mode", mode,
                 "paper: whole frame + delayed force; rig: firmware controller + specimen; bus: rig mode through "
                 "the CAN frames (the firmware's ControllerNode and rths-actuator's node over an in-process bus)")
      ->capture_default_str();
  // The options of the firmware controller (rig and bus mode): paper mode refuses them, as it
  // would ignore them.
  std::vector<const CLI::Option*> firmware_only;
  firmware_only.push_back(em->add_option("--compensation", compensation, "none | poly:N (N = 0..3) | adaptive (rig and bus mode)")
                              ->capture_default_str());
  firmware_only.push_back(em->add_option("--compensated-delay-s", comp_delay, "poly:N: the delay to compensate (default: --delay-s)"));
  firmware_only.push_back(em->add_option("--interlock", interlock, "on | off: tau_cr interlock and energy indicator (rig and bus mode)")
                              ->capture_default_str());
  em->add_option("--specimen-as-built", specimen_path,
                 "Rig mode: a model file of the specimen as built (the same stories and partition, other values); the "
                 "controller and the limit keep MODEL's");
  firmware_only.push_back(em->add_option("--limit", limit_path,
                                         "Limit artifact (JSON) from rths-analyze limit; required with --interlock on, "
                                         "refused with --interlock off (it would not be read)"));
  const control::ControllerConfig controller_defaults;
  double delay_confirm = controller_defaults.delay_confirm_s, energy_ratio = controller_defaults.energy.ratio_limit;
  firmware_only.push_back(em->add_option("--delay-confirm-s", delay_confirm,
                 "The delay interlock trips after the residual delay stayed at the threshold this long (1e9: never, "
                 "which leaves the energy indicator alone) (rig and bus mode)")
      ->capture_default_str());
  firmware_only.push_back(em->add_option("--energy-ratio-limit", energy_ratio,
                 "The energy indicator's bad window: injected > this x dissipated in the critical band (rig and bus mode)")
      ->capture_default_str());
  firmware_only.push_back(em->add_option("--actuator-time-constant-s", tc,
                                         "First-order actuator dynamics, --actuator first:T (rig and bus mode; 0: pure delay)"));
  firmware_only.push_back(em->add_option("--actuator", actuator_text,
                                         "none | first:T | third:T,FN,ZETA: the actuator's dynamics (rig and bus mode; default: the "
                                         "model's [actuator])"));
  firmware_only.push_back(em->add_option("--stroke-limit-m", stroke, "Stroke limit of the commands and the measured displacement [m] (rig and bus mode)")
      ->capture_default_str());
  firmware_only.push_back(em->add_option("--velocity-limit-mps", velocity, "Command velocity limit [m/s] (rig and bus mode)")->capture_default_str());
  firmware_only.push_back(em->add_option("--acceleration-limit-mps2", acceleration, "Command acceleration limit [m/s^2] (rig and bus mode)")->capture_default_str());
  firmware_only.push_back(em->add_option("--scalar", scalar, "Controller arithmetic: double | float | q31.32 (fixed point; rig mode; bus mode: double)")
      ->capture_default_str());
  auto* force_lsb = em->add_option("--force-lsb-n", scaling.force_lsb_n,
                                   "Protocol force LSB [N] (bus mode): the default, as rths-controller and rths-actuator, "
                                   "is for kN actuators (+-16 kN); the paper's 1 kg bench model needs 0.002 (+-65 N)")
                        ->capture_default_str();
  auto* disp_lsb = em->add_option("--displacement-lsb-m", scaling.displacement_lsb_m,
                                  "Protocol displacement LSB [m] (bus mode): default as rths-controller and rths-actuator "
                                  "(+-164 mm); the paper's bench model uses 2e-6 (+-65 mm)")
                       ->capture_default_str();
  auto* lead = em->add_option("--sample-lead-s", sample_lead,
                              "Bus mode: the node samples this long before the controller's next tick, which adds it to "
                              "the loop's delay (rths-actuator: 100 us; 0: rig mode tick for tick)")
                   ->capture_default_str();
  auto* can_log = em->add_option("--can-log", can_log_path,
                                 "Bus mode: write every frame the controller sends and receives to this candump -L log, in "
                                 "simulated time from 0, with its sidecar FILE.json (the protocol settings; rths-log reads both)");
  analysis::add_rate_options(*em, rates);
  em->add_option("--out", out_dir, "Output directory")->required();
  em->add_flag("--json", json, "Print the summary as JSON");

  // rths-sim record convert|resample IN OUT: a record in any format to the project's CSV.
  std::string record_in, record_out, record_units;
  double record_dt = 0.0;
  auto* rec = app.add_subcommand("record", "Convert or resample a ground-motion record to the project's CSV");
  rec->require_subcommand(1);
  auto record_args = [&](CLI::App* c) {
    c->add_option("in", record_in, "The record: a CSV time_s,accel_g, a PEER NGA .AT2 file or two columns")->required();
    c->add_option("out", record_out, "The CSV time_s,accel_g to write")->required();
    c->add_option("--record-units", record_units, "g | m/s2 | cm/s2: the units of a two-column record");
  };
  auto* conv = rec->add_subcommand("convert", "Write the record as the CSV time_s,accel_g, sample for sample");
  record_args(conv);
  auto* res = rec->add_subcommand("resample", "Resample the record to a new step with an anti-alias low-pass (band-limited)");
  record_args(res);
  res->add_option("--dt", record_dt, "The new step [s] (a run's tick: the record must not be finer than it)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (rec->parsed()) {
    const CLI::App* c = conv->parsed() ? conv : res;
    sim::RecordReadOptions read;
    if (c->count("--record-units") > 0) {
      if (const std::string e = sim::parse_accel_units("--record-units", record_units, read.units); !e.empty()) throw BadInput(e);
    }
    const sim::GroundMotion in = sim::read_ground_motion(record_in, read);
    sim::GroundMotion out = in;
    if (res->parsed()) out = sim::resample(in, analysis::require_in_range("--dt", record_dt, analysis::kTimeStepRange));
    try {
      analysis::FileReplacement file(record_out);
      file.append(sim::ground_motion_csv(out));
      file.commit();
    } catch (const std::runtime_error& e) {
      throw WriteFailed(e.what());
    }
    std::printf("%s: %zu samples at %.9g s (%.6g s), peak %.6g g, from %s (%zu samples at %.9g s)%s\n", record_out.c_str(),
                out.accel_mps2.size(), out.dt_s, out.duration_s(), out.pga_mps2() / sim::kStandardGravity, record_in.c_str(),
                in.accel_mps2.size(), in.dt_s,
                res->parsed() ? "; low-pass at 0.8-1.0 of the lower Nyquist frequency, 80 dB" : "");
    return 0;
  }

  sim::EmulationRequest req;
  req.model = analysis::load_model_file(model_arg.path, model_arg.settings);
  const std::vector<double> delays = sim::parse_delay_list(delay_text, req.model);
  delay = delays.front();
  if (em->count("--compensated-delay-s") > 0)
    analysis::require_in_range("--compensated-delay-s", comp_delay, analysis::kActuatorDelayRange);
  if (em->count("--actuator-time-constant-s") > 0)
    analysis::require_in_range("--actuator-time-constant-s", tc, analysis::kActuatorTimeConstantRange);
  // Given, a value is used or refused: --dt 0 is not "the model's dt_s", --scale-g 0 not "unscaled".
  const double step = em->count("--dt") > 0 ? analysis::require_in_range("--dt", dt, analysis::kTimeStepRange)
                                            : req.model.integration.dt_s;
  req.dt_s = step;
  req.delay_s = delay;
  req.ground = sim::load_excitation(*em, excitation, step);
  if (mode != "paper" && mode != "rig" && mode != "bus") throw BadInput("--mode must be paper, rig or bus");
  req.mode = mode == "rig" ? sim::EmulationMode::rig : mode == "bus" ? sim::EmulationMode::bus : sim::EmulationMode::paper;
  const bool firmware = req.mode != sim::EmulationMode::paper;  // rig or bus: the controller runs
  if (delays.size() > 1) {
    if (!firmware) throw BadInput("--delay-s with one delay per actuator needs --mode rig or bus (paper mode applies one delay)");
    req.delays_s = delays;
  }
  for (const CLI::Option* o : {force_lsb, disp_lsb, lead, can_log})
    if (o->count() > 0 && req.mode != sim::EmulationMode::bus) throw BadInput(o->get_name() + " needs --mode bus");
  for (const CLI::Option* o : firmware_only)
    if (o->count() > 0 && !firmware) throw BadInput(o->get_name() + " needs --mode rig or bus (paper mode runs no controller)");
  analysis::require_in_range("--force-lsb-n", scaling.force_lsb_n, analysis::kForceLsbRange);
  analysis::require_in_range("--displacement-lsb-m", scaling.displacement_lsb_m, analysis::kDisplacementLsbRange);
  if (!(sample_lead >= 0.0 && sample_lead < step)) throw BadInput("--sample-lead-s must be >= 0 and below the tick (--dt)");
  req.bus_scaling = scaling;
  req.sample_lead_s = sample_lead;
  if (const std::string e = analysis::parse_compensation(compensation, req.controller); !e.empty()) throw BadInput(e);
  req.controller.compensated_delay_s = comp_delay >= 0.0 ? comp_delay : delay;
  if (interlock != "on" && interlock != "off") throw BadInput("--interlock must be on or off");
  req.controller.interlock = interlock == "on";
  req.controller.delay_confirm_s = delay_confirm;
  req.controller.energy.ratio_limit = energy_ratio;
  req.controller.envelope.stroke_m = stroke;
  req.controller.envelope.velocity_mps = velocity;
  req.controller.envelope.acceleration_mps2 = acceleration;
  req.controller.force_limit_N = 1e7;
  if (em->count("--actuator") > 0 && em->count("--actuator-time-constant-s") > 0)
    throw BadInput("give --actuator or --actuator-time-constant-s, not both");
  if (const std::string e = analysis::actuator_from_option("rths-sim", "--actuator", em->count("--actuator") > 0, actuator_text, req.model,
                                                           req.actuator);
      !e.empty())
    throw BadInput(e);
  if (em->count("--actuator-time-constant-s") > 0) {
    req.actuator = {};
    if (tc > 0.0) {
      req.actuator.dynamics = model::ActuatorDynamics::first_order;
      req.actuator.time_constant_s = tc;
    }
    if (req.model.actuator_given) std::cerr << analysis::override_note("rths-sim", "--actuator-time-constant-s", std::to_string(tc));
  } else if (!firmware && req.model.actuator_given && req.actuator.dynamics != model::ActuatorDynamics::none) {
    std::cerr << "rths-sim: paper mode applies the delayed force without actuator dynamics: the model's [actuator] is not used\n";
  }
  if (const std::string e = analysis::check_rate_options(rates); !e.empty()) throw BadInput(e);
  if (rates.substeps > 1 && !firmware) throw BadInput("--substeps > 1 needs --mode rig or bus");
  analysis::apply_rate_options(rates, req.controller);
  if (scalar != "double" && scalar != "float" && scalar != "q31.32") throw BadInput("--scalar must be double, float or q31.32");
  req.scalar = scalar == "float"    ? sim::ControllerScalar::float32
               : scalar == "q31.32" ? sim::ControllerScalar::fixed_q31_32
                                    : sim::ControllerScalar::float64;
  if (req.mode == sim::EmulationMode::bus && scalar != "double")
    throw BadInput("--scalar " + scalar + ": bus mode runs the controller in double only (float and q31.32: --mode rig)");
  if (!specimen_path.empty()) {
    if (req.mode != sim::EmulationMode::rig) throw BadInput("--specimen-as-built needs --mode rig");
    req.specimen_as_built = analysis::load_model_file(specimen_path).stories;
    if (const std::string e = sim::check_specimen_as_built(req.model.stories, req.specimen_as_built); !e.empty())
      throw BadInput("--specimen-as-built '" + specimen_path + "': " + e);
  }
  if (firmware && req.controller.interlock) {
    if (limit_path.empty()) throw BadInput("--interlock on needs --limit FILE (from rths-analyze limit)");
    req.limit = analysis::read_limit_file(limit_path);
  }
  // Refused rather than read: with the interlock off nothing checks the limit, and a file
  // accepted unread (--limit /etc/passwd) reads as if it had been.
  if (!req.controller.interlock && !limit_path.empty())
    throw BadInput("--limit is not read with --interlock off: drop it, or turn the interlock on");

  sim::CandumpLogFiles logs;
  if (!can_log_path.empty()) {
    protocol::Config pc;
    pc.scaling = scaling;
    pc.actuator_count = static_cast<std::uint8_t>(sim::Specimen(req.model.stories).interface_stories());
    hal::CandumpLogWriterOptions lo;
    lo.wait_when_full = true;  // simulated time waits for the writer: the log keeps every frame
    const std::string e = logs.open(
        can_log_path, sim::open_candump_sidecar(can_log_path, "rths-sim", analysis::model_sha256_hex(req.model), "sim0", pc), lo);
    if (!e.empty()) throw WriteFailed(e);
    req.can_log = &logs.writer();
  }
  analysis::Progress progress("rths-sim", std::string(mode) + " mode");  // a long record takes tens of seconds
  req.progress = [&progress](double done) { progress.update(done); };
  const sim::EmulationResult r = sim::emulate(req);
  progress.finish();
  if (!can_log_path.empty()) {
    if (const std::string e = logs.close(); !e.empty()) throw WriteFailed(e);
  }
  if (!r.error.empty()) {  // a refusal to arm is about the limit file: name it
    const bool arm = r.error.rfind("refused to arm", 0) == 0 && !limit_path.empty();
    throw BadInput(arm ? "limit file '" + limit_path + "': " + r.error : r.error);
  }
  analysis::OutputFiles files{{"history.csv", r.csv},
                              {"summary.json", r.summary.dump(2) + "\n"},
                              {"displacement.gp", plot_script(req, r.summary)}};
  // The plot is part of the set: drawn first, written with the rest, never left empty.
  if (!analysis::gnuplot_available())
    std::cerr << "rths-sim: warning: gnuplot not found (scripts/setup.sh installs gnuplot-nox): displacement.gp is written, "
                 "the plot is not\n";
  std::istringstream problems(analysis::render_into(files, {"displacement.gp"}));
  for (std::string line; std::getline(problems, line);) std::cerr << "rths-sim: warning: " << line << "\n";
  try {
    analysis::write_outputs(out_dir, files);
  } catch (const std::runtime_error& e) {
    throw WriteFailed(e.what());
  }
  if (json) {
    std::cout << r.summary.dump(2) << "\n";
  } else {
    const nlohmann::json& sm = r.summary;
    std::string outcome = sm["stable"].get<bool>() ? "stable" : "DIVERGED";
    if (sm["tripped"].get<bool>())
      outcome += ", TRIPPED(" + sm["trip_reason"].get<std::string>() + ") at " + std::to_string(sm["trip_time_s"].get<double>()) + " s";
    std::printf("%s mode, %s: %s; peak |x| = %.4g m (no delay: %.4g m), RMS error vs no delay %.3g\n",
                mode.c_str(), delays_label(req).c_str(), outcome.c_str(), largest(sm["peak_abs_disp_m"]),
                largest(sm["no_delay_peak_abs_disp_m"]), sm["rms_error_vs_target_ratio"].get<double>());
    std::string written;  // what is there: without gnuplot, no image
    for (const auto& f : files) written += (written.empty() ? "" : ", ") + f.first;
    std::printf("wrote %s/{%s}\n", out_dir.c_str(), written.c_str());
  }
  return 0;
}

}  // namespace

int report(const std::exception& e, int code) {
  std::cerr << "rths-sim: " << (code == 1 ? "error: " : "") << e.what() << "\n";
  return code;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const analysis::ModelFileError& e) {
    return report(e, 2);
  } catch (const sim::ExcitationError& e) {
    return report(e, 2);
  } catch (const analysis::LimitFileError& e) {
    return report(e, 2);
  } catch (const BadInput& e) {
    return report(e, 2);
  } catch (const WriteFailed& e) {
    return report(e, 3);
  } catch (const std::invalid_argument& e) {
    return report(e, 2);
  } catch (const std::bad_alloc&) {
    std::cerr << "rths-sim: out of memory: the run asked for more memory than the machine has; check the option "
                 "values against their ranges (docs/cli.md)\n";
    return 1;
  } catch (const std::exception& e) {
    return report(e, 1);
  }
}
