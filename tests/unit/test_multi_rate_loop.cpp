// The multi-rate controller (issue 7): the numerical substructure integrated every N control
// ticks, commands from the predictor-corrector at every tick, in the firmware Controller itself
// and in the offline rig-mode emulation.

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <functional>
#include <vector>

#include "paths.hpp"
#include "allocation_counter.hpp"
#include "emulation.hpp"
#include "excitation.hpp"
#include "limit_command.hpp"
#include "model_file.hpp"
#include "multi_rate.hpp"
#include "rig_emulator.hpp"
#include "rths/control/controller.hpp"
#include "rths/fixed/q_format_eigen.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths;
using control::ConfigureStatus;
using control::ControllerConfig;

namespace {

constexpr double kTick = 1.0 / 2048;

std::vector<model::Story> paper_2dof() {
  const double k = std::pow(2.0 * M_PI * 5.0, 2.0), c = 2.0 * 0.044 * std::sqrt(k);
  using model::Substructure;
  return {{1.0, k, c, Substructure::numerical, Substructure::numerical},
          {1.0, k, c, Substructure::physical, Substructure::physical}};
}

// An open-loop input: measured force and displacement that do not depend on the commands, so two
// controllers see the same inputs whatever they command.
control::TickInput<1> open_loop_input(long n) {
  control::TickInput<1> in;
  const double t = static_cast<double>(n) * kTick;
  in.measured_displacement_m(0) = 0.002 * std::sin(2 * M_PI * 3.0 * t);
  in.measured_force_N(0) = 1.5 * std::sin(2 * M_PI * 4.0 * t + 0.3);
  in.ground_accel_mps2 = 2.0 * std::sin(2 * M_PI * 2.0 * t);
  return in;
}

ControllerConfig open_loop_config(int substeps, int order, int latency) {
  ControllerConfig cfg;
  cfg.interlock = false;
  cfg.envelope.stroke_m = 1.0;
  // The synthetic feedback of the open-loop tests is no rig's: the command's rates are not checked.
  cfg.envelope.velocity_mps = 1e9;
  cfg.envelope.acceleration_mps2 = 1e9;
  cfg.force_limit_N = 1e6;
  cfg.substeps = substeps;
  cfg.command_order = order;
  cfg.target_latency_ticks = latency;
  return cfg;
}

template <typename Scalar>
struct Running {
  control::Controller<1, 1, Scalar> ctl;
  explicit Running(const ControllerConfig& cfg) {
    const auto s = paper_2dof();
    CHECK_TRUE(ctl.configure(s.data(), s.size(), kTick, 4.0, cfg) == ConfigureStatus::ok);
    CHECK_TRUE(ctl.arm(nullptr) == control::ArmStatus::ok);
    CHECK_TRUE(ctl.start());
  }
};

// max |first difference| and max |second difference| of a command history.
struct Smoothness {
  double increment = 0.0, second = 0.0;
};
Smoothness smoothness(const std::vector<double>& c, std::size_t from, std::size_t to) {
  Smoothness s;
  for (std::size_t i = from + 2; i < to; ++i) {
    s.increment = std::max(s.increment, std::abs(c[i] - c[i - 1]));
    s.second = std::max(s.second, std::abs(c[i] - 2 * c[i - 1] + c[i - 2]));
  }
  return s;
}

sim::RigRun rig_run(int substeps, int order, int latency, double delay_s, double duration_s,
                    const std::function<double(double)>& ground) {
  sim::RigOptions opt;
  opt.dt_s = kTick;
  opt.actuator.delay_s = delay_s;
  opt.duration_s = duration_s;
  opt.controller = open_loop_config(substeps, order, latency);
  opt.controller.envelope = control::ControllerConfig{}.envelope;  // closed loop: the firmware's rates
  opt.controller.envelope.stroke_m = 1.0;
  opt.ground = ground;
  return sim::run_rig_mode(paper_2dof(), opt);
}

double el_centro_like(double t) {  // a broadband 0.5 g-ish shaking without file I/O
  return 4.9 * std::exp(-0.3 * t) * (std::sin(2 * M_PI * 1.3 * t) + 0.6 * std::sin(2 * M_PI * 4.7 * t + 1.0) +
                                     0.3 * std::sin(2 * M_PI * 9.1 * t + 2.0));
}

}  // namespace

TEST_GROUP(MultiRateLoop){};

// substeps = 1 is the single-rate loop: every command is the Gui-lambda target of that tick,
// computed exactly as correct() + predict() of the substructure alone (bit for bit).
TEST(MultiRateLoop, OneSubstepIsTheSingleRateLoopBitForBit) {
  Running<double> r(open_loop_config(1, 3, 0));
  const auto s = paper_2dof();
  control::SubstructureParams<1, 1> p;
  const auto built = control::build_substructure<1, 1>(s.data(), s.size(), kTick, 4.0, p);
  CHECK_TRUE(built == control::BuildResult::ok);
  control::GuiLambdaSubstructure<1, 1, double> sub;
  CHECK_TRUE(sub.configure(p) == control::ConfigureResult::ok);
  sub.predict();
  for (long n = 0; n < 4096; ++n) {
    const control::TickInput<1> in = open_loop_input(n);
    const auto out = r.ctl.tick(in);
    sub.correct(in.ground_accel_mps2, in.measured_force_N);
    sub.predict();
    CHECK_TRUE(out.command_m(0) == sub.interface_targets()(0));
    CHECK_TRUE(r.ctl.last_target()(0) == sub.interface_targets()(0));
  }
}

// N = 10: the state advances once per block, at the tick the target is handed over; spreading
// the step over 10 ticks (latency 9) gives the same integration as doing it at once (latency 0),
// to rounding, because both use the forces measured at the block's first tick.
TEST(MultiRateLoop, IntegratesOncePerBlockAndSpreadingTheStepChangesNothingButWhen) {
  constexpr int kN = 10;
  for (auto order : {1, 3}) {
    Running<double> whole(open_loop_config(kN, order, 0)), spread(open_loop_config(kN, order, kN - 1));
    double before_whole = whole.ctl.substructure().displacement()(0), before_spread = before_whole;
    double worst = 0.0, scale = 0.0;
    for (long n = 0; n < 40 * kN; ++n) {
      whole.ctl.tick(open_loop_input(n));
      spread.ctl.tick(open_loop_input(n));
      const double dw = whole.ctl.substructure().displacement()(0), ds = spread.ctl.substructure().displacement()(0);
      const long j = n % kN;
      CHECK_EQUAL(j == 0, dw != before_whole);         // whole step at the block's first tick
      CHECK_EQUAL(j == kN - 1, ds != before_spread);   // spread step commits at its last tick
      before_whole = dw, before_spread = ds;
      if (j == kN - 1) worst = std::max(worst, std::abs(dw - ds)), scale = std::max(scale, std::abs(dw));
    }
    CHECK_TRUE(scale > 1e-4);
    CHECK_TRUE(worst <= 1e-12 * scale);
    // The spread loop's commands stay on the predictor until its last tick, then land on the target.
    CHECK_EQUAL(0u, spread.ctl.command_generator().late_blocks());
  }
}

TEST(MultiRateLoop, RefusesBadRates) {
  const auto s = paper_2dof();
  control::Controller<1, 1, double> ctl;
  struct Bad {
    int substeps, order, latency;
  };
  for (const Bad b : {Bad{0, 3, 0}, Bad{control::kMaxSubsteps + 1, 3, 0}, Bad{10, 0, 0}, Bad{10, 4, 0}, Bad{10, 3, -1},
                      Bad{10, 3, 10}, Bad{1, 3, 1}}) {
    CHECK_TRUE(ctl.configure(s.data(), s.size(), kTick, 4.0, open_loop_config(b.substeps, b.order, b.latency)) ==
               ConfigureStatus::bad_config);
  }
  CHECK_TRUE(ctl.configure(s.data(), s.size(), kTick, 4.0, open_loop_config(control::kMaxSubsteps, 1, 0)) ==
             ConfigureStatus::ok);
}

// The whole run at N = 10 (integration spread over 5 ticks) allocates nothing after configure().
TEST(MultiRateLoop, NoHeapAfterConfigure) {
  auto* r = new Running<float>(open_loop_config(10, 3, 4));
  rths::test::start_counting_allocations();
  for (long n = 0; n < 2048; ++n) r->ctl.tick(open_loop_input(n));
  r->ctl.finish();
  for (long n = 0; n < 2048; ++n) r->ctl.tick(open_loop_input(n));
  const bool reset = r->ctl.reset();
  const std::size_t allocations = rths::test::stop_counting_allocations();
  CHECK_TRUE(reset);
  LONGS_EQUAL(0, allocations);
  delete r;
}

// The same for a 12-DOF frame (row blocks of 12 x 12 matrices in the sliced step, Eigen's
// matrix-vector kernels on dynamic-size blocks), double and Q31.32, the step spread over 7 ticks.
template <typename Scalar>
std::size_t allocations_of_a_tall_frame() {
  using model::Substructure;
  std::vector<model::Story> s(13, model::Story{1000.0, 4e7, 2e4, Substructure::numerical, Substructure::numerical});
  s.back().force_from = s.back().mass_from = Substructure::physical;
  auto* ctl = new control::Controller<12, 1, Scalar>;
  const bool ok = ctl->configure(s.data(), s.size(), kTick, 4.0, open_loop_config(8, 2, 6)) == ConfigureStatus::ok &&
                  ctl->arm(nullptr) == control::ArmStatus::ok;
  rths::test::start_counting_allocations();
  ctl->start();
  for (long n = 0; n < 800; ++n) ctl->tick(open_loop_input(n));
  const std::size_t allocations = rths::test::stop_counting_allocations();
  CHECK_TRUE(ok);
  CHECK_TRUE(ctl->state() == control::State::running);
  delete ctl;
  return allocations;
}

TEST(MultiRateLoop, NoHeapWithATallFrame) {
  LONGS_EQUAL(0, allocations_of_a_tall_frame<double>());
  LONGS_EQUAL(0, allocations_of_a_tall_frame<fixed::Q31_32>());
}

// --- Acceptance (issue 7, point 4): the paper 2-DOF model, dt = 1/2048 s, Delta t = 10/2048 s ---

namespace {

double half_sine_pulse(double t) { return t < 0.05 ? 0.05 * 9.80665 * std::sin(M_PI * t / 0.05) : 0.0; }

// Growth rate [1/s] of the numerical floor's free response: the slope of log |x| at its peaks
// over [t0, t1] (least squares).
double growth_rate(const sim::RigRun& r, double t0, double t1) {
  std::vector<double> t, lp;
  for (std::size_t k = 1; k + 1 < r.time_s.size(); ++k) {
    const double a = std::abs(r.numerical_m[k - 1](0)), b = std::abs(r.numerical_m[k](0)), c = std::abs(r.numerical_m[k + 1](0));
    if (r.time_s[k] >= t0 && r.time_s[k] <= t1 && b > a && b >= c && b > 0.0) t.push_back(r.time_s[k]), lp.push_back(std::log(b));
  }
  const double n = static_cast<double>(t.size());
  double st = 0, sl = 0, stt = 0, stl = 0;
  for (std::size_t i = 0; i < t.size(); ++i) st += t[i], sl += lp[i], stt += t[i] * t[i], stl += t[i] * lp[i];
  return n < 4 ? 0.0 : (n * stl - st * sl) / (n * stt - st * st);
}

double free_growth(int order, int latency, double delay_s) {
  const sim::RigRun r = rig_run(10, order, latency, delay_s, 6.0, half_sine_pulse);
  CHECK_TRUE(r.error.empty());
  return growth_rate(r, 1.5, 6.0);
}

analysis::MultiRateLoop paper_loop(int order, int latency) {
  analysis::MultiRateLoop loop;
  loop.substeps = 10;
  loop.command_order = order;
  loop.target_latency_ticks = latency;
  loop.tick_s = kTick;
  return loop;
}

}  // namespace

TEST_GROUP(MultiRateAcceptance){};

// Where the emulated multi-rate rig goes unstable (bisected on the growth of its free response,
// interlock off) against the lifted model's tau_cr; and, below it, the growth rate of the rig's
// free response against log rho(Phi) / Delta t.
TEST(MultiRateAcceptance, TheRigGoesUnstableAtTheMultiRateTauCr) {
  struct Case {
    int order, latency;
  };
  // Order 3 with the target at once and half-way through the block; order 1 with the target at
  // the block's last tick, the costliest split (tau_cr 5.60 ms against 6.23 ms).
  for (const Case k : {Case{3, 0}, Case{3, 5}, Case{1, 9}}) {
    const analysis::MultiRateCriticalDelay cd = analysis::multi_rate_critical_delay(paper_2dof(), paper_loop(k.order, k.latency));
    CHECK_TRUE(cd.found && !cd.unstable_without_delay);
    double lo = 0.7 * cd.tau_cr_s, hi = 1.3 * cd.tau_cr_s;
    CHECK_TRUE(free_growth(k.order, k.latency, lo) < 0.0);
    CHECK_TRUE(free_growth(k.order, k.latency, hi) > 0.0);
    for (int i = 0; i < 8; ++i) {
      const double mid = 0.5 * (lo + hi);
      (free_growth(k.order, k.latency, mid) > 0.0 ? hi : lo) = mid;
    }
    const double bisected = 0.5 * (lo + hi);
    // Measured: +0.066, +0.051, +0.033 ms (brackets 0.015 ms wide); the bar is the issue's.
    CHECK_TRUE(std::abs(bisected - cd.tau_cr_s) <= 0.0003);
    // The growth rate itself, at 2 ms below tau_cr: the lifted model's log rho / Delta t.
    const double tau = cd.tau_cr_s - 0.002;
    const double predicted = std::log(analysis::multi_rate_spectral_radius(paper_2dof(), paper_loop(k.order, k.latency), tau)) / (10 * kTick);
    const double measured = free_growth(k.order, k.latency, tau);
    // Measured: -0.877 / -0.886, -0.877 / -0.886, -0.823 / -0.825 1/s (lifted / rig).
    CHECK_TRUE(predicted < 0.0);
    CHECK_TRUE(std::abs(measured - predicted) <= 0.02 * std::abs(predicted));
  }
}

// With the interlock on and the multi-rate limit (margin 1 ms): no trip at delays up to
// tau_cr - margin, and above tau_cr a delay_limit trip before the response grows past 1.5 x the
// no-delay peak; El Centro N-S at 0.5 g. A single-rate limit does not arm this loop.
TEST(MultiRateAcceptance, TheInterlockWithAMultiRateLimit) {
  analysis::FrameModel model;
  model.stories = paper_2dof();
  model.name = "paper 2-DOF";
  model.integration.dt_s = kTick;
  const double margin = 0.001;
  const analysis::MultiRateLoop loop = paper_loop(3, 0);
  sim::EmulationRequest req;
  req.model = model;
  req.mode = sim::EmulationMode::rig;
  req.dt_s = kTick;
  req.controller.envelope.stroke_m = 1.0;
  req.controller.force_limit_N = 1e7;
  req.controller.substeps = 10;
  req.controller.command_order = 3;
  req.controller.target_latency_ticks = 0;
  req.ground = sim::scale_to_pga(sim::read_ground_motion_csv(rths::test::data_path("ground_motions/elcentro_1940_ns_chopra.csv")), 0.5);

  req.limit = analysis::build_limit(model, kTick, margin, 1).artifact;  // single rate: refused
  req.delay_s = 0.0;
  const sim::EmulationResult refused = sim::emulate(req);
  CHECK_TRUE(refused.error.find("refused to arm") != std::string::npos);
  CHECK_TRUE(refused.error.find("multi-rate") != std::string::npos);

  req.limit = analysis::build_multi_rate_limit(model, loop, margin).artifact;
  const double tau_cr = req.limit->tau_cr_s;
  LONGS_EQUAL(10, req.limit->substeps);
  for (double tau : {0.0, 0.002, 0.004, tau_cr - margin - 0.0001}) {
    req.delay_s = tau;
    const sim::EmulationResult r = sim::emulate(req);
    CHECK_TRUE(r.error.empty());
    CHECK_TEXT(!r.summary["tripped"].get<bool>(), std::to_string(tau).c_str());
    CHECK_TRUE(r.summary["stable"].get<bool>());
  }
  for (double tau : {tau_cr + 0.0005, 0.008, 0.012}) {
    req.delay_s = tau;
    const sim::EmulationResult r = sim::emulate(req);
    CHECK_TRUE(r.summary["tripped"].get<bool>());
    STRCMP_EQUAL("delay_limit", r.summary["trip_reason"].get<std::string>().c_str());
    for (std::size_t j = 0; j < 2; ++j)
      CHECK_TRUE(r.summary["peak_abs_disp_m"][j].get<double>() <= 1.5 * r.summary["no_delay_peak_abs_disp_m"][j].get<double>());
  }
}

// What the actuator receives (the rig emulation's commands) has no steps at the integration
// boundaries: the largest increment and second difference of the commands at N = 10 against the
// single-rate loop at the same tick (N = 1), and against holding each target for the block.
TEST(MultiRateAcceptance, CommandsTheActuatorReceivesAreSmooth) {
  const std::size_t from = 2048, to = 8 * 2048;  // skip the start, stop before the end ramp
  const sim::RigRun single = rig_run(1, 3, 0, 0.002, 8.0, el_centro_like);
  CHECK_TRUE(single.error.empty());
  std::vector<double> ref;
  for (const auto& c : single.command_m) ref.push_back(c(0));
  const Smoothness s1 = smoothness(ref, from, to);
  struct Case {
    int order, latency;
    double increment_bar, second_bar;
  };
  // Bars: the ratios measured (docs/theory.md §8) with headroom. Measured: increment 1.001 /
  // 1.001 / 1.007 / 0.997, second difference 1.01 / 1.58 / 1.38 / 9.71; the hold 9.98 and 780.
  for (const Case& k : {Case{3, 0, 1.1, 1.5}, Case{3, 5, 1.1, 2.5}, Case{2, 0, 1.1, 2.0}, Case{1, 0, 1.1, 15.0}}) {
    const sim::RigRun r = rig_run(10, k.order, k.latency, 0.002, 8.0, el_centro_like);
    CHECK_TRUE(r.error.empty());
    CHECK_TRUE(r.final_state == control::State::completed);
    std::vector<double> c, hold;
    for (const auto& v : r.command_m) c.push_back(v(0));
    // The same targets held over each block: what a loop without the generator would send.
    for (std::size_t i = 0; i < c.size(); ++i) hold.push_back(c[std::min(c.size() - 1, i - i % 10 + 9)]);
    const Smoothness s = smoothness(c, from, to), h = smoothness(hold, from, to);
    CHECK_TEXT(s.increment <= k.increment_bar * s1.increment, "increment");
    CHECK_TEXT(s.second <= k.second_bar * s1.second, "second difference");
    CHECK_TRUE(h.increment > 5.0 * s1.increment);  // a hold fails the bars by far
    CHECK_TRUE(h.second > 100.0 * s1.second);
  }
}
