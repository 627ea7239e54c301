// rths-analyze: critical time delay of a real-time hybrid simulation loop, explained (loci,
// damping, parametric maps) and turned into the limit that the controller firmware enforces.
//
// Exit codes (docs/cli.md):
//   0 success   1 internal error   2 bad input (command line, model file, value)
//   3 an output could not be written   4 no answer (no critical delay, design target unreachable)

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "actuator_option.hpp"
#include "compensation_option.hpp"
#include "design.hpp"
#include "limit_command.hpp"
#include "limit_file.hpp"
#include "locus.hpp"
#include "methods.hpp"
#include "delay_region.hpp"
#include "number_list.hpp"
#include "rths/model/partition.hpp"
#include "partitions.hpp"
#include "uncertainty.hpp"
#include "model_file.hpp"
#include "model_options.hpp"
#include "output_dir.hpp"
#include "plot.hpp"
#include "progress.hpp"
#include "rate_options.hpp"
#include "stable_delays.hpp"
#include "stable_delays_report.hpp"
#include "stability_chart.hpp"
#include "rths/version.hpp"
#include "sweep.hpp"
#include "value_range.hpp"

namespace {

using namespace rths::analysis;

enum Exit : int { kOk = 0, kInternal = 1, kBadInput = 2, kWriteFailed = 3, kNoAnswer = 4 };

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct WriteFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct NoAnswer : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The multi-rate loop of the command line: tick --dt, rates from the rate options.
MultiRateLoop multi_rate_loop(const FrameModel& m, double tick_s, const RateOptions& rates) {
  if (const std::string e = check_rate_options(rates); !e.empty()) throw BadInput(e);
  MultiRateLoop loop;
  loop.substeps = rates.substeps;
  loop.command_order = rates.command_order;
  loop.target_latency_ticks = rates.target_latency_ticks;
  loop.tick_s = tick_s;
  loop.lambda = m.integration.lambda;
  return loop;
}

nlohmann::json multi_rate_to_json(const MultiRateLoop& loop, const MultiRateCriticalDelay& r) {
  return {{"substeps", loop.substeps},
          {"command_order", loop.substeps > 1 ? nlohmann::json(loop.command_order) : nlohmann::json(nullptr)},
          {"target_latency_ticks", loop.target_latency_ticks},
          {"tick_s", loop.tick_s},
          {"integration_step_s", loop.tick_s * loop.substeps},
          {"unstable_without_delay", r.unstable_without_delay},
          {"found", r.found},
          {"reason", r.found && !r.unstable_without_delay
                         ? nlohmann::json(nullptr)
                         : nlohmann::json(no_crossing_reason(r.found, r.unstable_without_delay, r.searched_tau_max_s))},
          {"searched_tau_max_s", r.searched_tau_max_s},
          {"tau_cr_s", r.found ? nlohmann::json(r.tau_cr_s) : nlohmann::json(nullptr)},
          {"omega_cr_rad_s", r.found ? nlohmann::json(r.omega_cr_rad_s) : nlohmann::json(nullptr)},
          {"spectral_radius_at_zero_delay", r.rho_at_zero},
          {"lifted_states", r.lifted_states}};
}

// The multi-rate loop's tau_cr beside the single-rate loops at the tick and at the integration
// step (the same lifted model with N = 1): what the split costs.
int multi_rate_report(const FrameModel& m, const MultiRateLoop& loop, bool json) {
  MultiRateLoop at_tick = loop, at_step = loop;
  at_tick.substeps = at_step.substeps = 1;
  at_tick.target_latency_ticks = at_step.target_latency_ticks = 0;
  at_step.tick_s = loop.tick_s * loop.substeps;
  struct Row {
    std::string name;
    MultiRateLoop loop;
    MultiRateCriticalDelay r;
  };
  char name[160];
  std::snprintf(name, sizeof name, "multi-rate: dt %.6g s x %d, order %d, latency %d", loop.tick_s, loop.substeps,
                loop.command_order, loop.target_latency_ticks);
  std::vector<Row> rows{{name, loop, multi_rate_critical_delay(m.stories, loop)}};
  std::snprintf(name, sizeof name, "single rate at the tick %.6g s", loop.tick_s);
  rows.push_back({name, at_tick, multi_rate_critical_delay(m.stories, at_tick)});
  if (loop.substeps > 1) {
    std::snprintf(name, sizeof name, "single rate at the step %.6g s", at_step.tick_s);
    rows.push_back({name, at_step, multi_rate_critical_delay(m.stories, at_step)});
  }
  if (json) {
    nlohmann::json doc = provenance_json("rths-analyze", &m);
    doc["model"] = model_to_json(m);
    doc["method"] = "multi-rate-lifted";
    doc["results"] = nlohmann::json::array();
    for (const Row& row : rows) doc["results"].push_back(multi_rate_to_json(row.loop, row.r));
    std::cout << doc.dump(2) << "\n";
    return kOk;
  }
  std::printf("%s: critical delay of the multi-rate loop (lifted model, docs/theory.md section 8)\n", m.name.c_str());
  std::printf("%-56s %12s %16s %10s\n", "loop", "tau_cr [ms]", "omega_cr [rad/s]", "rho(0)");
  for (const Row& row : rows) {
    if (row.r.found && !row.r.unstable_without_delay)
      std::printf("%-56s %12.4f %16.3f %10.6f\n", row.name.c_str(), row.r.tau_cr_s * 1e3, row.r.omega_cr_rad_s, row.r.rho_at_zero);
    else
      std::printf("%-56s %12s %16s %10.6f  %s\n", row.name.c_str(), row.r.unstable_without_delay ? "unstable" : "none",
                  "-", row.r.rho_at_zero,
                  no_crossing_reason(row.r.found, row.r.unstable_without_delay, row.r.searched_tau_max_s).c_str());
  }
  return kOk;
}

double effective_dt(const FrameModel& m, const std::optional<double>& dt) {
  return dt ? require_in_range("--dt", *dt, kTimeStepRange) : m.integration.dt_s;
}

std::string format_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g s", s);
  return buf;
}

// --direction D1,...,Dn: a box's shape, one positive number per actuator.
Eigen::VectorXd parse_direction(const std::string& d, int count) {
  const std::optional<std::vector<double>> v = number_list(d);
  bool ok = v && static_cast<int>(v->size()) == count;
  for (std::size_t j = 0; ok && j < v->size(); ++j) ok = (*v)[j] > 0.0 && std::isfinite((*v)[j]);
  if (ok) return Eigen::Map<const Eigen::VectorXd>(v->data(), count);
  const std::string shape = count == 2 ? std::string("D1,D2") : std::string("D1,...,D") + std::to_string(count);
  throw BadInput(std::string("--direction must be ") + std::to_string(count) + " positive numbers " + shape + ", one per actuator (got '" + d +
                 "')");
}

void write_or_fail(const std::string& dir, const OutputFiles& files) {
  try {
    write_outputs(dir, files);
  } catch (const std::exception& e) {
    throw WriteFailed(e.what());
  }
}

// The plots join the set before it is written: a plot that cannot be drawn (an overdamped model
// has no locus to draw) is left out with a warning, never written as an empty PNG.
OutputFiles with_plots(OutputFiles files, const std::vector<std::string>& scripts, const std::string& dir) {
  if (!gnuplot_available()) {
    std::cerr << "rths-analyze: warning: gnuplot not found (scripts/setup.sh installs gnuplot-nox); CSV data and "
                 "plot scripts are in "
              << dir << ", PNG plots were not made\n";
    return files;
  }
  std::istringstream problems(render_into(files, scripts));
  for (std::string line; std::getline(problems, line);) std::cerr << "rths-analyze: warning: " << line << "\n";
  return files;
}

// The rig-loop search's limit when --tau-max-s is not given: past the compensated delay by three
// times the uncompensated discrete-exact tau_cr (an edge further out is no test one plans), at least
// 10 ms, at most the option's range. The search costs about (tau_max / dt)^4: 43 ms at 18.66 ms and
// 1/2048 s for the paper model, 0.8 s at 50 ms (docs/performance.md).
double default_rig_tau_max(const std::vector<CriticalDelayResult>& results, double compensated_delay_s) {
  double tau_cr = 0.0;
  for (const CriticalDelayResult& r : results)
    if (r.method.domain == Domain::discrete && r.method.kind == DelayKind::exact && r.found) tau_cr = r.tau_cr_s;
  const double tau_max = tau_cr > 0.0 ? compensated_delay_s + 3.0 * tau_cr : 0.05;
  return std::clamp(tau_max, 0.01, kRigLoopTauMaxRange.hi);
}

// The --compensation and --compensated-delay-s pair as the rig-loop method takes it: poly:1..3
// need the delay, none, poly:0 and adaptive refuse one (it would not be used).
LoopCompensation rig_loop_compensation(const std::string& text, bool delay_given, double delay_s) {
  rths::control::ControllerConfig cfg;
  if (const std::string e = parse_compensation(text, cfg); !e.empty()) throw BadInput(e);
  LoopCompensation c;
  c.mode = cfg.compensation;
  c.order = cfg.compensation == rths::control::CompensationMode::none ? 0 : cfg.polynomial_order;
  const bool needs_delay = c.mode == rths::control::CompensationMode::polynomial && c.order > 0;
  if (needs_delay && !delay_given) throw BadInput("--compensation " + text + " needs --compensated-delay-s (the delay the controller compensates)");
  if (!needs_delay && delay_given)
    throw BadInput("--compensated-delay-s is not used with --compensation " + text +
                   (c.mode == rths::control::CompensationMode::adaptive ? " (adaptive compensates the estimated delay)" : ""));
  if (needs_delay) c.compensated_delay_s = require_in_range("--compensated-delay-s", delay_s, kActuatorDelayRange);
  return c;
}

int run(int argc, char** argv) {
  CLI::App app{"rths-analyze " + std::string(rths::kVersion) +
               ": critical time delay of real-time hybrid simulation (RTHS) loops"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rths-analyze ") + rths::kVersion);
  app.footer("Exit codes: 0 ok, 1 internal error, 2 bad input, 3 output not written, 4 no answer. See docs/cli.md.");

  // critical-delay
  ModelArgument model_arg;
  std::optional<double> dt;
  std::optional<std::string> method;
  int pade_order = 1;
  bool json = false;
  auto* cd = app.add_subcommand("critical-delay", "Critical time delay by one or all four methods");
  add_model_argument(*cd, model_arg);
  cd->add_option("--dt", dt, "Time step [s] for discrete methods (default: the model's dt_s)");
  cd->add_option("--method", method, "continuous-pade | discrete-pade | continuous-exact | discrete-exact (default: all)");
  cd->add_option("--pade-order", pade_order, "Order of the Pade approximation, 1..6")->capture_default_str();
  cd->add_flag("--json", json, "Write a JSON document instead of the table");
  RateOptions rates;
  add_rate_options(*cd, rates);
  std::string compensation = "none", actuator_text;
  double compensated_delay = 0.0, rig_tau_max = 0.0, actual_delay = 0.0;
  cd->add_option("--compensation", compensation,
                 "none | poly:N (N = 0..3) | adaptive: adds the rig-loop method, the loop as the rig runs it (the "
                 "stable actuator delays)");
  cd->add_option("--compensated-delay-s", compensated_delay, "poly:N: the delay the controller compensates [s]");
  cd->add_option("--actuator", actuator_text,
                 "none | first:T | third:T,FN,ZETA: the actuator's dynamics (default: the model's [actuator]); adds the rig-loop method");
  cd->add_option("--actuator-delay-s", actual_delay,
                 "Rig-loop method with poly:N or adaptive: at this actual actuator delay [s], the band of compensated "
                 "delays (adaptive: of delay-estimate error) that keeps the loop stable");
  cd->add_option("--tau-max-s", rig_tau_max,
                 "Rig-loop method: largest actuator delay searched [s] (default: the compensated delay + 3 x the "
                 "discrete-exact tau_cr, at least 10 ms)");

  // limit
  double margin = 0.0;
  std::string limit_out, header_out, header_symbol = "kLimitArtifact";
  auto* lim = app.add_subcommand("limit", "Write the limit artifact (JSON + C++ header) that the firmware enforces");
  add_model_argument(*lim, model_arg);
  lim->add_option("--margin-s", margin, "Safety margin [s]: the firmware trips at tau_cr - margin")->required();
  lim->add_option("--out", limit_out, "Limit artifact file (JSON)")->required();
  lim->add_option("--header", header_out, "Generated C++ header (default: --out with extension .hpp)");
  lim->add_option("--header-symbol", header_symbol, "Name of the constant in the header (rths::generated::NAME)")
      ->capture_default_str();
  lim->add_option("--dt", dt, "Controller time step [s] (default: the model's dt_s)");
  lim->add_option("--pade-order", pade_order, "Pade order of the discrete-pade method, 1..6")->capture_default_str();
  add_rate_options(*lim, rates);
  double nominal_delay = 0.0;
  lim->add_option("--compensation", compensation,
                  "none | poly:N (N = 0..3) | adaptive: the controller's compensation; other than none, the limit holds "
                  "the rig loop's stable actuator delays (method rig-loop)");
  lim->add_option("--compensated-delay-s", compensated_delay, "poly:N: the delay the controller compensates [s]");
  lim->add_option("--actuator", actuator_text,
                  "none | first:T | third:T,FN,ZETA: the actuator's dynamics (default: the model's [actuator]); with "
                  "dynamics, method rig-loop");
  lim->add_option("--nominal-delay-s", nominal_delay,
                  "Rig-loop method: the actuator delay the test expects [s], in the operating interval (default: the "
                  "compensated delay; required with adaptive)");
  lim->add_option("--tau-max-s", rig_tau_max,
                  "Rig-loop method: largest actuator delay searched [s] (default: the nominal delay + 3 x the "
                  "discrete-exact tau_cr, at least 10 ms)");
  double percentile = 0.0;
  std::vector<std::string> limit_vary;
  long long limit_samples = 1000, limit_seed = 1;
  lim->add_option("--percentile", percentile,
                  "A limit at this percentile (0 < P < 100) of the tau_cr distribution over --vary (as rths-analyze "
                  "uncertainty draws it), instead of the nominal model's tau_cr");
  lim->add_option("--vary", limit_vary, "With --percentile: storyN.PARAMETER=DISTRIBUTION, as for uncertainty (repeatable)")
      ->allow_extra_args(false);
  lim->add_option("--samples", limit_samples, "With --percentile: Monte Carlo samples")->capture_default_str();
  lim->add_option("--seed", limit_seed, "With --percentile: seed of the draws")->capture_default_str();
  bool per_actuator = false;
  std::string limit_direction = "1,1";
  lim->add_flag("--per-actuator", per_actuator,
                "Two actuators with their own delays: a threshold each, the corner of the largest box of delays inside the "
                "stable region (rths-analyze region, discrete-exact) along --direction");
  lim->add_option("--direction", limit_direction, "With --per-actuator: D1,D2, the box's shape (tau1 : tau2)")->capture_default_str();

  // locus
  std::string out_dir;
  double tau_max = 0.0;
  int steps = 200;
  auto* loc = app.add_subcommand("locus", "Root loci and equivalent damping against the delay: CSV and plots");
  add_model_argument(*loc, model_arg);
  loc->add_option("--out", out_dir, "Output directory")->required();
  loc->add_option("--dt", dt, "Time step [s] of the discrete loci (default: the model's dt_s)");
  loc->add_option("--pade-order", pade_order, "Pade order, 1..6")->capture_default_str();
  loc->add_option("--tau-max-s", tau_max, "Largest delay [s] (default: 1.5 x the largest tau_cr)");
  loc->add_option("--steps", steps, "Delay steps")->capture_default_str()->check(CLI::Range(2, 100000));

  // sweep
  SweepOptions sw;
  bool quiet = false;
  auto* swp = app.add_subcommand("sweep", "Parametric study of a 2-DOF split (numerical lower, physical upper story)");
  swp->add_option("--out", out_dir, "Output directory")->required();
  swp->add_option("--ratio", sw.ratios, "Frequency ratios A = w_P / w_N")->delimiter(',')->capture_default_str();
  swp->add_option("--zeta", sw.zetas, "Damping ratios")->delimiter(',')->capture_default_str();
  swp->add_option("--dt", sw.dts, "Time steps [s]")->delimiter(',')->capture_default_str();
  swp->add_option("--omega-min", sw.omega_min, "Smallest w_N [rad/s]")->capture_default_str();
  swp->add_option("--omega-max", sw.omega_max, "Largest w_N [rad/s]")->capture_default_str();
  swp->add_option("--points", sw.points, "w_N points (log-spaced)")->capture_default_str()->check(CLI::Range(1, 1000000));
  swp->add_option("--mass-ratio", sw.mass_ratio, "m_P / m_N")->capture_default_str();
  swp->add_option("--lambda", sw.lambda, "Gui-lambda parameter")->capture_default_str();
  swp->add_option("--pade-order", sw.pade_order, "Pade order, 1..6")->capture_default_str();
  swp->add_flag("--trace-modes", sw.trace_modes, "Name the critical mode of every point (slower)");
  swp->add_flag("--quiet", quiet, "No progress indication");

  // chart
  int chart_points = 100;
  double chart_tau_max = 0.0;
  std::string chart_actuator;
  auto* chr = app.add_subcommand("chart", "Stability chart of the rig loop over (compensated delay, actuator delay) per poly order: CSV and plots");
  add_model_argument(*chr, model_arg);
  chr->add_option("--out", out_dir, "Output directory")->required();
  chr->add_option("--dt", dt, "Control tick [s] (default: the model's dt_s)");
  chr->add_option("--actuator", chart_actuator, "none | first:T | third:T,FN,ZETA (default: the model's [actuator])");
  chr->add_option("--tau-max-s", chart_tau_max, "Both axes run 0..this [s] (default: 3 x the discrete-exact tau_cr, at least 10 ms)");
  chr->add_option("--points", chart_points, "Grid points per axis")->capture_default_str()->check(CLI::Range(2, 1000));
  add_rate_options(*chr, rates);

  // design
  int story = 1;
  std::string parameter = "mass", design_method = "discrete-pade", write_model;
  std::vector<double> targets, range;
  auto* des = app.add_subcommand("design", "Find the story parameter that gives a target critical delay");
  add_model_argument(*des, model_arg);
  des->add_option("--target-tau-s", targets, "Target critical delay(s) [s], comma-separated")->delimiter(',')->required();
  des->add_option("--story", story, "Story whose parameter is chosen (1 = ground story)")->capture_default_str();
  des->add_option("--parameter", parameter, "mass (keeps f and zeta) | stiffness (keeps m, zeta) | damping-ratio")
      ->capture_default_str();
  des->add_option("--method", design_method, "Method whose tau_cr is matched")->capture_default_str();
  des->add_option("--pade-order", pade_order, "Pade order, 1..6")->capture_default_str();
  des->add_option("--dt", dt, "Time step [s] for discrete methods (default: the model's dt_s)");
  des->add_option("--range", range, "Search range LO,HI (default: value/100 .. value*100)")->delimiter(',')->expected(2);
  des->add_flag("--json", json, "Write a JSON document instead of the table");

  // partition
  int max_physical = 0;
  std::string partition_out;
  auto* par = app.add_subcommand("partition", "Where to cut the frame: tau_cr of every runnable partition by each method, ranked");
  add_model_argument(*par, model_arg);
  par->add_option("--dt", dt, "Time step [s] for discrete methods (default: the model's dt_s)");
  par->add_option("--max-physical", max_physical,
                  "0: the top blocks and the single tested columns; K >= 1: every runnable partition with 1..K physical stories")
      ->capture_default_str();
  par->add_option("--method", method, "continuous-pade | discrete-pade | continuous-exact | discrete-exact (default: all)");
  par->add_option("--pade-order", pade_order, "Order of the Pade approximation, 1..6")->capture_default_str();
  par->add_flag("--json", json, "Write a JSON document instead of the table");
  par->add_option("--out", partition_out, "Also write partitions.csv, partitions.json and the chart partitions.png/.svg here");

  // uncertainty
  std::vector<std::string> vary;
  long long samples = 1000, seed = 1;
  double planned_delay = 0.0;
  std::string uncertainty_out;
  auto* unc = app.add_subcommand("uncertainty", "What if the specimen is not as modelled: tau_cr as a distribution over varied story parameters");
  add_model_argument(*unc, model_arg);
  unc->add_option("--vary", vary,
                  "storyN.mass|stiffness|damping=normal:MEAN:SD | uniform:LO:HI | lognormal:MEDIAN:S, a factor on the nominal "
                  "value (repeatable; docs/cli.md)")
      ->required()
      ->allow_extra_args(false);
  unc->add_option("--samples", samples, "Monte Carlo samples")->capture_default_str();
  unc->add_option("--seed", seed, "Seed of the draws (the same seed gives the same samples)")->capture_default_str();
  unc->add_option("--delay-s", planned_delay, "The planned delay [s]: P(tau_cr < it) with its 95 % interval");
  unc->add_option("--dt", dt, "Time step [s] for discrete methods (default: the model's dt_s)");
  unc->add_option("--method", method, "continuous-pade | discrete-pade | continuous-exact | discrete-exact (default: all)");
  unc->add_option("--pade-order", pade_order, "Order of the Pade approximation, 1..6")->capture_default_str();
  unc->add_flag("--json", json, "Write a JSON document instead of the table");
  unc->add_option("--out", uncertainty_out, "Also write the samples, the histogram and the empirical CDF (CSV, PNG, SVG) here");

  // region
  std::vector<std::string> region_directions;
  double region_tau_max = 0.0;
  int region_rays = 721;
  std::string region_out;
  auto* reg = app.add_subcommand("region", "Two actuators with their own delays: the stable region in (tau1, tau2) and the largest box of per-actuator delays");
  add_model_argument(*reg, model_arg);
  reg->add_option("--method", method, "continuous-exact | discrete-exact (default: discrete-exact, the loop that runs)");
  reg->add_option("--dt", dt, "Time step [s] for discrete-exact (default: the model's dt_s)");
  reg->add_option("--direction", region_directions, "D1,D2: the shape of a box of delays (tau1 : tau2), repeatable (default: 1,1)");
  reg->add_option("--tau-max-s", region_tau_max, "Search each ray to this delay [s] (default: 3 x the largest single-actuator tau_cr)");
  reg->add_option("--rays", region_rays, "Rays from 0 to 90 degrees the boundary is traced on, 3..100000")->capture_default_str();
  reg->add_flag("--json", json, "Write a JSON document instead of the table");
  reg->add_option("--out", region_out, "Also write region_boundary.csv (tau1_s,tau2_s), region_curves.csv, region.json and region.png/.svg here");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kBadInput;
  }

  if (*cd) {
    const FrameModel m = load_model_file(model_arg.path, model_arg.settings);
    const bool rig = cd->count("--compensation") > 0 || cd->count("--actuator") > 0 || m.actuator_given;
    if (rig) {
      if (method) throw BadInput("--method and the rig-loop method exclude each other (drop --method: the rig loop is reported with all four)");
      RigLoop loop;
      loop.rates = multi_rate_loop(m, effective_dt(m, dt), rates);
      loop.compensation = rig_loop_compensation(compensation, cd->count("--compensated-delay-s") > 0, compensated_delay);
      if (const std::string e = actuator_from_option("rths-analyze", "--actuator", cd->count("--actuator") > 0, actuator_text, m, loop.actuator);
          !e.empty())
        throw BadInput(e);
      const auto results = run_methods(m, select_methods(std::nullopt, pade_order, effective_dt(m, dt)));
      if (cd->count("--tau-max-s") > 0) {
        require_in_range("--tau-max-s", rig_tau_max, kRigLoopTauMaxRange);
      } else {
        rig_tau_max = default_rig_tau_max(results, loop.compensation.compensated_delay_s);
      }
      const StableDelaySet set = rig_loop_stable_delays(m.stories, loop, rig_tau_max);
      nlohmann::json rig_json = rig_loop_to_json(loop, set);
      std::string rig_table = rig_loop_table_lines(loop, set);
      if (cd->count("--actuator-delay-s") > 0) {
        if (loop.compensation.mode == rths::control::CompensationMode::none)
          throw BadInput("--actuator-delay-s needs --compensation poly:N or adaptive (the band is of compensated delays)");
        require_in_range("--actuator-delay-s", actual_delay, kActuatorDelayRange);
        const CompensatedDelayBand band = stable_compensated_delays(m.stories, loop, actual_delay, actual_delay + rig_tau_max);
        RigLoop at = loop;
        at.compensation.mode = rths::control::CompensationMode::polynomial;
        at.compensation.compensated_delay_s = band.centre_s;
        const LiftedLoop point(m.stories, at, actual_delay);
        const LiftedLoop::Mode mode = point.dominant_mode();
        const double rho = std::abs(mode.eigenvalue);
        rig_json["at_actuator_delay"] = compensated_band_to_json(loop, band, mode, rho);
        rig_table += compensated_band_table_lines(loop, band, mode, rho);
      }
      if (json) {
        nlohmann::json doc = critical_delay_document(m, results);
        doc["results"].push_back(rig_json);
        std::cout << doc.dump(2) << "\n";
      } else {
        std::cout << critical_delay_table(m, results) << rig_table;
      }
      return kOk;
    }
    if (cd->count("--substeps") > 0 || cd->count("--command-order") > 0 || cd->count("--target-latency-ticks") > 0) {
      if (method) throw BadInput("--method and the multi-rate options exclude each other (the multi-rate loop has one method)");
      return multi_rate_report(m, multi_rate_loop(m, effective_dt(m, dt), rates), json);
    }
    const auto methods = select_methods(method, pade_order, effective_dt(m, dt));
    Progress progress("rths-analyze", "critical-delay");  // a large frame takes seconds per loop
    CriticalDelayOptions opt;
    opt.progress = [&](double done, const std::string& name) { progress.update(done, name); };
    const auto results = run_methods(m, methods, opt);
    progress.finish();
    if (json) std::cout << critical_delay_document(m, results).dump(2) << "\n";
    else std::cout << critical_delay_table(m, results);
    return kOk;
  }
  if (*lim) {
    const FrameModel m = load_model_file(model_arg.path, model_arg.settings);
    if (!std::isfinite(margin)) throw BadInput("--margin-s must be finite");
    // A compensated loop, or one behind actuator dynamics, is certified by the rig loop's stable
    // intervals; the plain loop by the smaller pure-delay tau_cr, as before.
    RigLoop loop;
    if (const std::string e = actuator_from_option("rths-analyze", "--actuator", lim->count("--actuator") > 0, actuator_text, m, loop.actuator);
        !e.empty())
      throw BadInput(e);
    loop.compensation = rig_loop_compensation(compensation, lim->count("--compensated-delay-s") > 0, compensated_delay);
    const bool rig = loop.compensation.mode != rths::control::CompensationMode::none ||
                     loop.actuator.dynamics != rths::model::ActuatorDynamics::none;
    if (rig && per_actuator)
      throw BadInput("--per-actuator is for the pure-delay loop: the rig loop's (with --compensation or actuator dynamics) holds stable intervals");
    if (!per_actuator && lim->count("--direction") > 0) throw BadInput("--direction is read with --per-actuator only");
    if (rig && lim->count("--percentile") > 0)
      throw BadInput("--percentile is for the pure-delay limit: the rig loop's (with --compensation or actuator dynamics) has stable intervals, not one tau_cr");
    if (lim->count("--percentile") == 0 && (lim->count("--vary") > 0 || lim->count("--samples") > 0 || lim->count("--seed") > 0))
      throw BadInput("--vary, --samples and --seed are read with --percentile only");
    if (!rig && (lim->count("--nominal-delay-s") > 0 || lim->count("--tau-max-s") > 0))
      throw BadInput("--nominal-delay-s and --tau-max-s are for the rig-loop limit (a --compensation other than none, or "
                     "actuator dynamics); the plain limit certifies [0, tau_cr)");
    LimitBuild b;
    try {
      if (const std::string e = check_rate_options(rates); !e.empty()) throw BadInput(e);
      if (rig) {
        loop.rates = multi_rate_loop(m, effective_dt(m, dt), rates);
        if (lim->count("--nominal-delay-s") > 0) {
          nominal_delay = require_in_range("--nominal-delay-s", nominal_delay, kActuatorDelayRange);
        } else if (loop.compensation.mode == rths::control::CompensationMode::adaptive) {
          throw BadInput("--compensation adaptive needs --nominal-delay-s (the actuator delay the test expects)");
        } else {
          nominal_delay = loop.compensation.compensated_delay_s;
        }
        if (lim->count("--tau-max-s") > 0) {
          require_in_range("--tau-max-s", rig_tau_max, kRigLoopTauMaxRange);
        } else {
          const auto exact = run_methods(m, select_methods(std::string("discrete-exact"), 1, loop.rates.tick_s));
          rig_tau_max = default_rig_tau_max(exact, nominal_delay);
        }
        b = build_rig_loop_limit(m, loop, nominal_delay, margin, rig_tau_max);
      } else if (per_actuator) {
        if (lim->count("--percentile") > 0 || rates.substeps > 1)
          throw BadInput("--per-actuator is for the single-rate pure-delay loop (not with --percentile or --substeps)");
        b = build_region_limit(m, effective_dt(m, dt), margin, Eigen::Vector2d(parse_direction(limit_direction, 2)));
      } else if (lim->count("--percentile") > 0) {
        if (rates.substeps > 1) throw BadInput("--percentile is for the single-rate loop's limit (not with --substeps)");
        if (!(percentile > 0.0 && percentile < 100.0)) throw BadInput("--percentile must be in (0, 100) (got " + gp_number(percentile, 6) + ")");
        if (limit_vary.empty()) throw BadInput("--percentile needs at least one --vary: the distribution it is a percentile of");
        if (limit_samples < 1 || limit_samples > 10000000) throw BadInput("--samples must be 1..10000000 (got " + std::to_string(limit_samples) + ")");
        if (limit_seed < 0) throw BadInput("--seed must be >= 0 (got " + std::to_string(limit_seed) + ")");
        std::vector<Variation> variations;
        for (const std::string& v : limit_vary) variations.push_back(parse_variation(v, m.stories.size()));
        UncertaintyOptions uo;
        uo.samples = static_cast<std::size_t>(limit_samples);
        uo.seed = static_cast<std::uint64_t>(limit_seed);
        const double step = effective_dt(m, dt);
        std::vector<DelayModel> two = select_methods(std::string("discrete-pade"), pade_order, step);
        two.push_back(select_methods(std::string("discrete-exact"), pade_order, step).front());
        const UncertaintyResult u = run_uncertainty(m, variations, two, uo);
        const double tau_p = percentile_tau(u, percentile);
        nlohmann::json extra;
        extra["percentile"] = {{"percentile", percentile}, {"tau_cr_s", tau_p}, {"samples", uo.samples}, {"seed", uo.seed},
                               {"variations", limit_vary},
                               {"rule", "the percentile of each sample's smaller tau_cr of discrete-pade and discrete-exact; "
                                        "method, omega_cr and critical mode of the nominal model"}};
        b = build_limit_at(m, step, margin, pade_order, tau_p, extra);
      } else {
        b = rates.substeps > 1 ? build_multi_rate_limit(m, multi_rate_loop(m, effective_dt(m, dt), rates), margin)
                               : build_limit(m, effective_dt(m, dt), margin, pade_order);
      }
    } catch (const LimitBuildError& e) {
      throw NoAnswer(e.what());
    }
    try {
      header_out = write_limit_files(b, m, LimitFiles{limit_out, header_out, header_symbol});
    } catch (const std::invalid_argument& e) {
      throw BadInput(std::string("--header, --out or --header-symbol: ") + e.what());
    } catch (const LimitWriteError& e) {
      throw WriteFailed(e.what());
    }
    const auto& a = b.artifact;
    const std::string rate = a.substeps > 1 ? " x " + std::to_string(a.substeps) + " substeps, order " +
                                                  std::to_string(a.command_order) + ", latency " +
                                                  std::to_string(a.target_latency_ticks)
                                            : "";
    std::printf("limit: tau_cr = %.4f ms (%s at dt = %.6g s%s), trip at %.4f ms (margin %.4f ms), mode %d\n",
                a.tau_cr_s * 1e3, rths::limit::method_name(a.method), a.dt_s, rate.c_str(), a.trip_threshold_s() * 1e3,
                a.margin_s * 1e3, a.critical_mode);
    if (a.method == rths::limit::Method::rig_loop) {
      std::printf("limit: compensation %s, actuator %s, nominal delay %.4f ms; stable actuator delays", compensation_name(a.compensation).c_str(),
                  rths::model::to_string(a.actuator.dynamics), a.nominal_delay_s * 1e3);
      for (int i = 0; i < a.interval_count; ++i)
        std::printf("%s [%.4f, %.4f] ms", i > 0 ? "," : "", a.stable_intervals[i].lo_s * 1e3, a.stable_intervals[i].hi_s * 1e3);
      std::printf(" (the margin inside each edge)\n");
    }
    if (a.per_actuator()) {
      std::printf("limit: a threshold per actuator, the box along %s:", limit_direction.c_str());
      for (int j = 0; j < a.actuator_count; ++j)
        std::printf("%s actuator %d below %.4f ms (trip at %.4f ms)", j > 0 ? "," : "", j + 1, a.actuator_tau_s[j] * 1e3,
                    a.trip_threshold_s(j) * 1e3);
      std::printf("\n");
    }
    if (b.provenance.contains("percentile")) {
      const nlohmann::json& pc = b.provenance["percentile"];
      double nominal = 1.0;
      for (const CriticalDelayResult& r : b.results)
        if (r.found) nominal = std::min(nominal, r.tau_cr_s);
      std::printf("limit: tau_cr is the %s %% percentile of %s samples (seed %s); the nominal model's is %.4f ms\n",
                  gp_number(pc["percentile"].get<double>(), 6).c_str(), pc["samples"].dump().c_str(), pc["seed"].dump().c_str(), nominal * 1e3);
    }
    std::printf("wrote %s and %s\n", limit_out.c_str(), header_out.c_str());
    return kOk;
  }
  if (*unc) {
    const FrameModel m = load_model_file(model_arg.path, model_arg.settings);
    if (samples < 1 || samples > 10000000) throw BadInput("--samples must be 1..10000000 (got " + std::to_string(samples) + ")");
    if (seed < 0) throw BadInput("--seed must be >= 0 (got " + std::to_string(seed) + ")");
    if (unc->count("--delay-s") > 0) require_in_range("--delay-s", planned_delay, kActuatorDelayRange);
    std::vector<Variation> variations;
    for (const std::string& v : vary) variations.push_back(parse_variation(v, m.stories.size()));
    UncertaintyOptions uo;
    uo.samples = static_cast<std::size_t>(samples);
    uo.seed = static_cast<std::uint64_t>(seed);
    uo.delay_s = unc->count("--delay-s") > 0 ? planned_delay : 0.0;
    const UncertaintyResult r = run_uncertainty(m, variations, select_methods(method, pade_order, effective_dt(m, dt)), uo);
    if (!uncertainty_out.empty())
      write_or_fail(uncertainty_out, with_plots(uncertainty_outputs(m, r), uncertainty_plot_scripts(), uncertainty_out));
    if (json) std::cout << uncertainty_document(m, r).dump(2) << "\n";
    else std::cout << uncertainty_table(m, r);
    return kOk;
  }
  if (*reg) {
    const FrameModel m = load_model_file(model_arg.path, model_arg.settings);
    const std::string name = method.value_or("discrete-exact");
    if (name != "continuous-exact" && name != "discrete-exact")
      throw BadInput("--method must be continuous-exact or discrete-exact for region (got " + name + "): the region is of the exact delays");
    const DelayModel dm = select_methods(name, 1, effective_dt(m, dt)).front();
    const int actuators = static_cast<int>(rths::model::interface_count(m.stories.data(), m.stories.size()));
    if (actuators >= 3) {
      // No curve to trace: the largest boxes along the directions (one number per actuator).
      if (reg->count("--rays") > 0 || reg->count("--tau-max-s") > 0)
        throw BadInput("--rays and --tau-max-s trace the boundary of two actuators' region; this frame has " + std::to_string(actuators));
      std::vector<Eigen::VectorXd> dirs;
      for (const std::string& d : region_directions) dirs.push_back(parse_direction(d, actuators));
      if (dirs.empty()) dirs.push_back(Eigen::VectorXd::Ones(actuators));
      const ActuatorBoxes b = actuator_boxes(m, dm, m.integration.lambda, dirs);
      if (!region_out.empty()) write_or_fail(region_out, OutputFiles{{"region.json", boxes_document(m, b).dump(2) + "\n"}});
      if (json) std::cout << boxes_document(m, b).dump(2) << "\n";
      else std::cout << boxes_table(m, b);
      return kOk;
    }
    std::vector<Eigen::Vector2d> directions;
    for (const std::string& d : region_directions.empty() ? std::vector<std::string>{"1,1"} : region_directions)
      directions.push_back(parse_direction(d, 2));
    if (reg->count("--tau-max-s") > 0) require_in_range("--tau-max-s", region_tau_max, kRigLoopTauMaxRange);
    if (region_rays < 3 || region_rays > 100000) throw BadInput("--rays must be 3..100000 (got " + std::to_string(region_rays) + ")");
    RegionOptions ro;
    ro.tau_max_s = region_tau_max;
    ro.rays = region_rays;
    const DelayRegion r = delay_region(m, dm, m.integration.lambda, directions, ro);
    if (!region_out.empty()) write_or_fail(region_out, with_plots(region_outputs(m, r), region_plot_scripts(), region_out));
    if (json) std::cout << region_document(m, r).dump(2) << "\n";
    else std::cout << region_table(m, r);
    return kOk;
  }
  if (*par) {
    const FrameModel m = load_model_file(model_arg.path, model_arg.settings);
    const std::size_t n = m.stories.size();
    if (max_physical < 0 || static_cast<std::size_t>(max_physical) > n)
      throw BadInput("--max-physical must be 0.." + std::to_string(n) + " (the frame's stories; got " + std::to_string(max_physical) + ")");
    // Each set of physical stories gives at least one partition (its columns tested, every floor
    // numerical): too many sets, and the enumeration is not even started.
    double sets = 0.0, c = 1.0;
    for (int k = 1; k <= max_physical; ++k) sets += (c *= static_cast<double>(n - static_cast<std::size_t>(k) + 1) / k);
    if (sets > static_cast<double>(kMaxPartitions))
      throw BadInput("--max-physical " + std::to_string(max_physical) + " gives more than " + std::to_string(kMaxPartitions) +
                     " partitions of " + std::to_string(n) + " stories (at least " + gp_number(sets, 3) + "): choose a smaller K");
    const std::vector<Partition> partitions = runnable_partitions(n, static_cast<std::size_t>(max_physical));
    if (partitions.size() > kMaxPartitions)
      throw BadInput("--max-physical " + std::to_string(max_physical) + " gives " + std::to_string(partitions.size()) +
                     " partitions of " + std::to_string(n) + " stories: at most " + std::to_string(kMaxPartitions) + " are analysed");
    if (partitions.empty()) throw BadInput("the frame has no runnable partition (a frame of one story has no numerical floor beside a physical one)");
    const auto methods = select_methods(method, pade_order, effective_dt(m, dt));
    Progress progress("rths-analyze", "partition");
    CriticalDelayOptions opt;
    opt.progress = [&](double done, const std::string& name) { progress.update(done, name); };
    const std::vector<PartitionResult> rows = analyse_partitions(m, partitions, methods, opt);
    progress.finish();
    if (!partition_out.empty()) write_or_fail(partition_out, with_plots(partitions_outputs(m, rows), partitions_plot_scripts(), partition_out));
    if (json) std::cout << partitions_document(m, rows).dump(2) << "\n";
    else std::cout << partitions_table(m, rows);
    return kOk;
  }
  if (*chr) {
    const FrameModel m = load_model_file(model_arg.path, model_arg.settings);
    RigLoop loop;
    loop.rates = multi_rate_loop(m, effective_dt(m, dt), rates);
    if (const std::string e = actuator_from_option("rths-analyze", "--actuator", chr->count("--actuator") > 0, chart_actuator, m, loop.actuator);
        !e.empty())
      throw BadInput(e);
    if (chr->count("--tau-max-s") > 0) {
      require_in_range("--tau-max-s", chart_tau_max, kRigLoopTauMaxRange);
    } else {
      chart_tau_max = default_rig_tau_max(run_methods(m, select_methods(std::string("discrete-exact"), 1, loop.rates.tick_s)), 0.0);
    }
    const StabilityChart chart = stability_chart(m.stories, loop, chart_tau_max, chart_points);
    const OutputFiles files = with_plots(stability_chart_outputs(m, chart), stability_chart_plot_scripts(), out_dir);
    write_or_fail(out_dir, files);
    std::size_t pngs = 0, svgs = 0;
    for (const auto& f : files) pngs += f.first.ends_with(".png"), svgs += f.first.ends_with(".svg");
    std::printf("chart: %d x %d points, tau_c and tau_a in [0, %.4g] ms, uncompensated rig-loop tau_cr %.4f ms\n", chart_points,
                chart_points, chart_tau_max * 1e3, chart.tau_cr_s * 1e3);
    std::cout << "wrote " << files.size() << " files in " << out_dir << " (stability_chart_poly0..3.csv, " << pngs << " PNG and " << svgs << " SVG plots)\n";
    return kOk;
  }
  if (*loc) {
    const FrameModel m = load_model_file(model_arg.path, model_arg.settings);
    LocusOptions lo;
    lo.dt_s = effective_dt(m, dt);
    lo.pade_order = pade_order;
    // Not given: 1.5 x the largest tau_cr. Given: in range, never replaced by that default.
    lo.tau_max_s = loc->count("--tau-max-s") > 0 ? require_in_range("--tau-max-s", tau_max, kLocusTauMaxRange) : 0.0;
    lo.steps = steps;
    if (pade_order < 1 || pade_order > kMaxPadeOrder) throw BadInput("--pade-order must be 1..6");
    const LocusData d = compute_locus(m, lo);
    const OutputFiles files = with_plots(locus_outputs(m, d), locus_plot_scripts(), out_dir);
    write_or_fail(out_dir, files);
    // The files as written: a plot with nothing to draw is left out (with_plots warned).
    std::size_t pngs = 0, svgs = 0;
    for (const auto& f : files) pngs += f.first.ends_with(".png"), svgs += f.first.ends_with(".svg");
    std::cout << critical_delay_table(m, d.critical) << "wrote " << files.size() << " files in " << out_dir
              << " (poles_*.csv, mode_tracks.csv, damping.csv, interface_loop.csv, " << pngs << " PNG and " << svgs
              << " SVG plots)\n";
    return kOk;
  }
  if (*swp) {
    auto each_in = [](const std::vector<double>& v, const char* name, const ValueRange& r) {
      if (v.empty()) throw BadInput(std::string(name) + " needs at least one value");
      for (double x : v) require_in_range(name, x, r);
    };
    each_in(sw.ratios, "--ratio", kSweepRatioRange);
    each_in(sw.zetas, "--zeta", kDampingRatioRange);
    each_in(sw.dts, "--dt", kTimeStepRange);
    require_in_range("--omega-min", sw.omega_min, kSweepOmegaRange);
    require_in_range("--omega-max", sw.omega_max, kSweepOmegaRange);
    require_in_range("--mass-ratio", sw.mass_ratio, kSweepMassRatioRange);
    require_in_range("--lambda", sw.lambda, kLambdaRange);
    if (sw.omega_max < sw.omega_min) throw BadInput("--omega-max must not be below --omega-min");
    if (sw.pade_order < 1 || sw.pade_order > kMaxPadeOrder) throw BadInput("--pade-order must be 1..6");
    Progress progress("rths-analyze", "sweep", !quiet);
    const auto rows = run_sweep(sw, [&](std::size_t done, std::size_t total) {
      progress.update(static_cast<double>(done) / static_cast<double>(total),
                      "(" + std::to_string(done) + "/" + std::to_string(total) + " points)");
    });
    progress.finish();
    write_or_fail(out_dir, with_plots(sweep_outputs(sw, rows), sweep_plot_scripts(), out_dir));
    std::printf("sweep: %zu results written to %s/sweep.csv\n", rows.size(), out_dir.c_str());
    return kOk;
  }
  if (*des) {
    const FrameModel m = load_model_file(model_arg.path, model_arg.settings);
    DesignRequest req;
    req.story = story;
    req.parameter = parse_design_parameter(parameter);
    req.method = select_methods(design_method, pade_order, effective_dt(m, dt)).front();
    for (double t : targets) require_in_range("--target-tau-s", t, kDesignTargetTauRange);
    if (range.size() == 2) req.range = {range[0], range[1]};
    nlohmann::json doc = provenance_json("rths-analyze", &m);
    doc["model"] = model_to_json(m);
    doc["story"] = story;
    doc["parameter"] = parameter;
    doc["method"] = req.method.method_name();
    if (req.method.domain == Domain::discrete) doc["dt_s"] = req.method.dt_s;
    doc["designs"] = nlohmann::json::array();
    // The value's unit in its key, as the model file names it.
    const char* value_key = req.parameter == DesignParameter::mass        ? "value_kg"
                            : req.parameter == DesignParameter::stiffness ? "value_N_per_m"
                                                                          : "value_ratio";
    std::ostringstream table;
    table << "story " << story << " " << parameter << " for a target tau_cr (" << req.method.method_name()
          << (req.method.domain == Domain::discrete ? ", dt = " + format_seconds(req.method.dt_s) : "") << ")\n";
    char line[200];
    std::snprintf(line, sizeof line, "%14s %16s %14s %18s %14s\n", "target [ms]", parameter.c_str(), "tau_cr [ms]",
                  "omega_cr [rad/s]", "critical mode");
    table << line;
    for (double t : targets) {
      req.target_tau_s = t;
      DesignResult r;
      try {
        r = design(m, req);
      } catch (const DesignError& e) {
        throw NoAnswer(e.what());
      }
      doc["designs"].push_back({{"target_tau_s", t}, {value_key, r.value}, {"result", result_to_json(r.result)}});
      std::snprintf(line, sizeof line, "%14.4f %16.6g %14.4f %18.3f %14d\n", t * 1e3, r.value, r.result.tau_cr_s * 1e3,
                    r.result.omega_cr_rad_s, r.result.critical_mode);
      table << line;
    }
    if (json) std::cout << doc.dump(2) << "\n";
    else std::cout << table.str();
    return kOk;
  }
  return kInternal;
}

}  // namespace

int report(const std::exception& e, int code) {
  std::cerr << "rths-analyze: " << (code == kInternal ? "internal error: " : "") << e.what() << "\n";
  return code;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const ModelFileError& e) {
    return report(e, kBadInput);
  } catch (const BadInput& e) {
    return report(e, kBadInput);
  } catch (const std::invalid_argument& e) {
    return report(e, kBadInput);
  } catch (const WriteFailed& e) {
    return report(e, kWriteFailed);
  } catch (const NoAnswer& e) {
    return report(e, kNoAnswer);
  } catch (const std::bad_alloc&) {
    std::cerr << "rths-analyze: out of memory: the computation asked for more memory than the machine has; "
                 "check the option values against their ranges (docs/cli.md)\n";
    return kInternal;
  } catch (const std::exception& e) {
    return report(e, kInternal);
  }
}
