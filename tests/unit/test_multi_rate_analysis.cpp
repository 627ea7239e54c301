// The lifted (one-integration-step) model of the multi-rate loop (analysis_tool/src/multi_rate.*):
// against the rig-mode emulation (the firmware controller, single rate), against a time
// simulation of the multi-rate loop built from the firmware's and the emulator's own classes,
// against the firmware's CommandGenerator, and its structural identities and input checks.

#include <limits>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis_test_support.hpp"
#include "critical_delay.hpp"
#include "multi_rate.hpp"
#include "rig_identification.hpp"
#include "rig_emulator.hpp"
#include "rths/control/command_generator.hpp"
#include "rths/control/substructure_from_model.hpp"
#include "servo_actuator.hpp"
#include "specimen.hpp"

// CppUTest last: its leak-detecting operator new macro must not reach the standard headers.
#include <CppUTest/TestHarness.h>

#include "check_rejects.hpp"

using namespace rths;
using analysis::MultiRateLoop;

namespace {

using rths::test::check_rejects;

using test::ar_poles;
using test::identified_log_rho;
using test::rig_free_response;
using test::rig_log_rho;
constexpr double kTick = 1.0 / 2048;
using cd = std::complex<double>;

MultiRateLoop loop_of(int substeps, int order, int latency, double tick = kTick) {
  MultiRateLoop l;
  l.substeps = substeps;
  l.command_order = order;
  l.target_latency_ticks = latency;
  l.tick_s = tick;
  return l;
}

// Where the rig goes unstable: bisection on the sign of its identified growth, in [lo, hi].
double rig_instability_delay(const std::vector<model::Story>& stories, double dt, double lo, double hi,
                             int rk4_substeps = 16) {
  CHECK_TRUE(rig_log_rho(stories, dt, lo, rk4_substeps) < 0.0);
  CHECK_TRUE(rig_log_rho(stories, dt, hi, rk4_substeps) > 0.0);
  while (hi - lo > 2e-9) {
    const double mid = 0.5 * (lo + hi);
    (rig_log_rho(stories, dt, mid, rk4_substeps) > 0.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

// The multi-rate loop of the paper model in the time domain, from the firmware's classes
// (GuiLambdaSubstructure built by build_substructure, CommandGenerator) and the emulator's
// (ServoActuator, Specimen with RK4 sub-steps), wired as the brief's timing says: at tick kN
// correct with the forces measured then and predict; hand the target over at tick kN + L; one
// command per tick, reached a tick later. Free vibration from a displaced numerical floor.
// Returns the numerical floor's displacement d_k at each block's first tick.
std::vector<double> simulate_multi_rate(const MultiRateLoop& lp, double tau, double duration, int substeps = 16) {
  const std::vector<model::Story> stories = test::paper_2dof();
  const int N = lp.substeps;
  control::SubstructureParams<1, 1> p;
  const control::BuildResult built = control::build_substructure<1, 1>(stories.data(), stories.size(), N * lp.tick_s, lp.lambda, p);
  CHECK_TRUE(built == control::BuildResult::ok);
  control::GuiLambdaSubstructure<1, 1, double> sub;
  if (sub.configure(p) != control::ConfigureResult::ok) {
    FAIL("substructure refused");
    return {};
  }
  sub.set_state(Eigen::Matrix<double, 1, 1>::Constant(0.01), Eigen::Matrix<double, 1, 1>::Zero(), 0.0,
                Eigen::Matrix<double, 1, 1>::Zero());
  control::CommandGenerator<1, double> gen;
  CHECK_TRUE(gen.configure(N, lp.command_order));
  gen.reset(sub.interface_targets());
  sim::ActuatorModel am;
  am.delay_s = tau;
  sim::ServoActuator act(1, lp.tick_s, am);
  sim::Specimen specimen(stories);
  auto positions = [&act](double t, Eigen::VectorXd& u, Eigen::VectorXd& du) { act.position(t, u, du); };
  auto no_ground = [](double) { return 0.0; };
  const double h = lp.tick_s / substeps;
  std::vector<double> d;
  const long ticks = std::lround(duration / lp.tick_s);
  for (long n = 0; n < ticks; ++n) {
    const double t = static_cast<double>(n) * lp.tick_s;
    Eigen::VectorXd u, du;
    positions(t, u, du);
    const Eigen::VectorXd f = specimen.forces(u, du);
    const int j = static_cast<int>(n % N);
    if (j == 0) {
      d.push_back(sub.displacement()(0));
      sub.correct(0.0, Eigen::Matrix<double, 1, 1>::Constant(f(0)));
      sub.predict();
    }
    if (j == lp.target_latency_ticks) CHECK_TRUE(gen.set_target(sub.interface_targets()));
    act.command(t, Eigen::VectorXd::Constant(1, gen.next()(0)));
    for (int s = 0; s < substeps; ++s) specimen.step(t + s * h, h, positions, no_ground);
  }
  return d;
}

// The eigenvalues of Phi with the largest moduli (the structural modes), `count` of them.
std::vector<cd> dominant_eigenvalues(const Eigen::MatrixXd& phi, int count) {
  const Eigen::VectorXcd ev = phi.eigenvalues();
  std::vector<cd> v(ev.data(), ev.data() + ev.size());
  std::sort(v.begin(), v.end(), [](cd a, cd b) { return std::abs(a) > std::abs(b); });
  v.resize(static_cast<std::size_t>(count));
  return v;
}

}  // namespace

TEST_GROUP(MultiRateAnalysis){};
// The lifted model against the rig-mode emulation (bisections over many emulated runs). A group of
// its own so that the sanitizer builds can leave it out, as they leave out RigEmulation.
TEST_GROUP(MultiRateRig){};

// N = 1, L = 0 at dt = 1/2048 s: the rig emulation (the firmware controller) goes unstable where
// the lifted model says. Measured: rig 6.235047 ms, lifted 6.235015 ms (+32 ns, the rig's RK4:
// see RigConvergesToTheLiftedMap).
TEST(MultiRateRig, SingleRateTauCrIsWhereTheRigGoesUnstableAt1Over2048) {
  const auto stories = test::paper_2dof();
  const analysis::MultiRateCriticalDelay r = analysis::multi_rate_critical_delay(stories, loop_of(1, 3, 0));
  CHECK_TRUE(r.found && !r.unstable_without_delay);
  DOUBLES_EQUAL(6.235015e-3, r.tau_cr_s, 2e-9);
  DOUBLES_EQUAL(50.838, r.omega_cr_rad_s, 0.001);
  const double rig = rig_instability_delay(stories, kTick, r.tau_cr_s - 2e-5, r.tau_cr_s + 2e-5);
  DOUBLES_EQUAL(r.tau_cr_s, rig, 1e-7);
  // The discrete-exact method models the physical floor with Gui-lambda too: 16.5 us lower.
  const auto de = analysis::critical_delay(analysis::assemble_frame(stories),
                                           analysis::DelayModel{analysis::Domain::discrete, analysis::DelayKind::exact, 1, kTick}, 4.0);
  DOUBLES_EQUAL(16.46e-6, r.tau_cr_s - de.tau_cr_s, 0.05e-6);
}

// The same at dt = 10/2048 s. Measured: rig 6.217519 ms, lifted 6.217058 ms (+0.46 us, the rig's
// RK4 at sub-steps of 0.3 ms). Discrete-exact: 6.063574 ms, 0.153 ms lower.
TEST(MultiRateRig, SingleRateTauCrIsWhereTheRigGoesUnstableAt10Over2048) {
  const auto stories = test::paper_2dof();
  const double dt = 10 * kTick;
  const analysis::MultiRateCriticalDelay r = analysis::multi_rate_critical_delay(stories, loop_of(1, 3, 0, dt));
  CHECK_TRUE(r.found && !r.unstable_without_delay);
  DOUBLES_EQUAL(6.217058e-3, r.tau_cr_s, 2e-9);
  DOUBLES_EQUAL(50.606, r.omega_cr_rad_s, 0.001);
  DOUBLES_EQUAL(r.tau_cr_s, rig_instability_delay(stories, dt, r.tau_cr_s - 2e-5, r.tau_cr_s + 2e-5), 1e-6);
  const auto de = analysis::critical_delay(analysis::assemble_frame(stories),
                                           analysis::DelayModel{analysis::Domain::discrete, analysis::DelayKind::exact, 1, dt}, 4.0);
  DOUBLES_EQUAL(0.1535e-3, r.tau_cr_s - de.tau_cr_s, 0.001e-3);
}

// What is left between the rig and the lifted map is the rig's integration of the specimen: RK4
// sub-steps across the kinks of the delayed command (a stage that falls on a kink takes the slope
// after it), first order in the sub-step. At dt = 10/2048 s and tau = tau_cr the rig's identified
// growth per tick differs from log rho(Phi) by (measured) -1.22e-6, -4.78e-7, -4.5e-8 with
// 16, 64, 256 sub-steps; bisected, the rig's tau_cr is +461 ns, +181 ns, +16.5 ns off.
TEST(MultiRateRig, RigConvergesToTheLiftedMap) {
  const auto stories = test::paper_2dof();
  const double dt = 10 * kTick;
  const analysis::MultiRateCriticalDelay r = analysis::multi_rate_critical_delay(stories, loop_of(1, 3, 0, dt));
  const double lifted = std::log(analysis::multi_rate_spectral_radius(stories, loop_of(1, 3, 0, dt), r.tau_cr_s));
  CHECK_TRUE(std::abs(lifted) < 1e-9);
  double previous = std::numeric_limits<double>::infinity();
  for (int substeps : {16, 64, 256}) {
    const double err = std::abs(rig_log_rho(stories, dt, r.tau_cr_s, substeps) - lifted);
    CHECK_TRUE(err < previous / 2.0);
    previous = err;
  }
  CHECK_TRUE(previous < 1e-7);
}

TEST(MultiRateAnalysis, StableWithoutDelayAndRhoCrossesOneAtTauCr) {
  const auto stories = test::paper_2dof();
  for (const MultiRateLoop& lp : {loop_of(1, 3, 0), loop_of(10, 3, 5), loop_of(10, 1, 9)}) {
    const analysis::MultiRateCriticalDelay r = analysis::multi_rate_critical_delay(stories, lp);
    CHECK_TRUE(r.found && !r.unstable_without_delay);
    CHECK_TRUE(r.rho_at_zero < 1.0);
    DOUBLES_EQUAL(analysis::multi_rate_spectral_radius(stories, lp, 0.0), r.rho_at_zero, 0.0);
    CHECK_TRUE(analysis::multi_rate_spectral_radius(stories, lp, r.tau_cr_s - 1e-8) < 1.0);
    CHECK_TRUE(analysis::multi_rate_spectral_radius(stories, lp, r.tau_cr_s + 1e-8) > 1.0);
    DOUBLES_EQUAL(1.0, std::abs(r.critical_eigenvalue), 1e-8);
    // Mode 2 (8.09 Hz) goes unstable at about 50.6-51.3 rad/s: the branch of arg mu / Delta t
    // is the principal one (Delta t = 10/2048 s aliases every 1287 rad/s).
    CHECK_TRUE(r.omega_cr_rad_s > 50.0 && r.omega_cr_rad_s < 52.0);
    DOUBLES_EQUAL(std::abs(std::arg(r.critical_eigenvalue)) / (lp.substeps * lp.tick_s), r.omega_cr_rad_s, 1e-9);
    // State: d, v; the targets the weights use; q + 2 commands; the physical floor's x, v.
    const analysis::MultiRateMap m = analysis::multi_rate_map(stories, lp, r.tau_cr_s);
    const int q = static_cast<int>(std::floor(r.tau_cr_s / kTick));
    LONGS_EQUAL(lp.substeps == 1 ? 0 : lp.command_order + 1, m.history_taps);  // L > 0 here
    LONGS_EQUAL(q + 2, m.command_taps);
    LONGS_EQUAL(2 + m.history_taps + q + 2 + 2, m.states());
    LONGS_EQUAL(m.states(), r.lifted_states);
  }
}

// The lifted map's eigenvalues against a time simulation of the loop (the firmware's integrator
// and generator, the emulator's actuator and RK4 specimen, 16 sub-steps per tick): the two
// structural pole pairs identified from the free response sampled at the block boundaries.
// Measured: poles within 5.2e-7, growth rates log|mu| / Delta t within 4.1e-6 1/s (18 ns of
// delay at the paper's d sigma / d tau = 560 1/s^2); the residue is the RK4 sub-steps' (with 64
// they are within 1.1e-6 1/s).
TEST(MultiRateAnalysis, EigenvaluesAreThoseOfATimeSimulationOfTheLoop) {
  const auto stories = test::paper_2dof();
  struct Case {
    MultiRateLoop lp;
    double tau;
  };
  for (const Case& k : {Case{loop_of(1, 3, 0), 0.00625}, Case{loop_of(1, 3, 0), 0.003}, Case{loop_of(10, 3, 5), 0.00625},
                        Case{loop_of(10, 1, 9), 0.005}}) {
    const double step = k.lp.substeps * k.lp.tick_s;
    const std::vector<double> d = simulate_multi_rate(k.lp, k.tau, 3.0);
    const std::size_t stride = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.004 / step)));
    const Eigen::VectorXcd poles = ar_poles(d, static_cast<std::size_t>(std::lround(0.5 / step)), stride, 4);
    const std::vector<cd> mu = dominant_eigenvalues(analysis::multi_rate_map(stories, k.lp, k.tau).phi, 4);
    for (const cd& z : poles) {
      double best = std::numeric_limits<double>::infinity();
      for (const cd& m : mu) best = std::min(best, std::abs(z - std::pow(m, static_cast<double>(stride))));
      CHECK_TRUE(best < 1e-6);
    }
    const double growth_sim = std::log(poles.cwiseAbs().maxCoeff()) / (static_cast<double>(stride) * step);
    const double growth_lifted = std::log(analysis::multi_rate_spectral_radius(stories, k.lp, k.tau)) / step;
    DOUBLES_EQUAL(growth_lifted, growth_sim, 1e-5);
  }
}

// The weights are the firmware generator's: over many blocks of random targets, every command of
// CommandGenerator<1, double> is the weighted sum of the block's targets.
TEST(MultiRateAnalysis, GeneratorWeightsReproduceTheFirmwareGenerator) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int N : {1, 2, 5, 10})
    for (int p = 1; p <= 3; ++p)
      for (int L : {0, N / 2, N - 1}) {
        const Eigen::MatrixXd W = analysis::command_generator_weights(loop_of(N, p, L));
        LONGS_EQUAL(N, W.rows());
        control::CommandGenerator<1, double> gen;
        CHECK_TRUE(gen.configure(N, p));
        std::vector<double> targets{g(rng)};  // d_0 .. d_b
        gen.reset(control::CommandGenerator<1, double>::VecR::Constant(targets[0]));
        for (int b = 0; b < 12; ++b) {
          const double next = g(rng);
          for (int j = 0; j < N; ++j) {
            if (j == L) gen.set_target(control::CommandGenerator<1, double>::VecR::Constant(next));
            const double c = gen.next()(0);
            if (b < 3) continue;  // until the history is full
            double expected = W(j, 4) * next;
            for (int i = 0; i < 4; ++i) expected += W(j, i) * targets[targets.size() - 1 - static_cast<std::size_t>(i)];
            DOUBLES_EQUAL(expected, c, 1e-12 * (1.0 + std::abs(c)));
          }
          targets.push_back(next);
        }
        if (N == 1) CHECK_TRUE(W.isApprox((Eigen::MatrixXd(1, 5) << 0, 0, 0, 0, 1).finished()));
        for (int j = 0; j < N; ++j) DOUBLES_EQUAL(1.0, W.row(j).sum(), 1e-12);  // a constant stays constant
      }
}

// With order 1 and the target known at once the commands lie on the line from d_b to d_{b+1}, so
// the actuator moves exactly as in the single-rate loop at Delta t: the same map's spectrum.
TEST(MultiRateAnalysis, LinearInterpolationIsTheSingleRateLoopAtTheIntegrationStep) {
  const auto stories = test::paper_2dof();
  for (int N : {5, 10}) {
    const MultiRateLoop multi = loop_of(N, 1, 0), single = loop_of(1, 1, 0, N * kTick);
    for (double tau : {0.0, 0.001, 0.00433, 0.006, 10 * kTick})
      DOUBLES_EQUAL(analysis::multi_rate_spectral_radius(stories, single, tau), analysis::multi_rate_spectral_radius(stories, multi, tau),
                    1e-12);
    DOUBLES_EQUAL(analysis::multi_rate_critical_delay(stories, single).tau_cr_s, analysis::multi_rate_critical_delay(stories, multi).tau_cr_s,
                  2e-9);
  }
}

// The frames the rig emulator runs beyond the paper's: a tested ground column under three
// numerical floors (no physical floor), two actuators (a ground column and a tested top storey),
// and a two-storey specimen on two numerical floors. The rig's identified growth per tick at
// tau_cr -+ 20 us against log rho(Phi). Measured: within 1.2e-9 per tick (the growth there is
// -+0.4e-6 .. 2.6e-6 per tick).
TEST(MultiRateRig, OtherRigFramesAgreeWithTheRig) {
  struct Case {
    std::vector<model::Story> stories;
    int actuators, physical_floors;
  };
  for (const Case& k : {Case{test::shear_frame({0}, 3, {0}), 1, 0}, Case{test::shear_frame({0, 2}, 3, {0}), 2, 1},
                        Case{test::shear_frame({2, 3}, 4), 1, 2}}) {
    const MultiRateLoop lp = loop_of(1, 3, 0);
    const analysis::MultiRateCriticalDelay r = analysis::multi_rate_critical_delay(k.stories, lp);
    CHECK_TRUE(r.found && !r.unstable_without_delay);
    const analysis::MultiRateMap m = analysis::multi_rate_map(k.stories, lp, r.tau_cr_s);
    LONGS_EQUAL(k.actuators, m.interfaces);
    LONGS_EQUAL(k.physical_floors, m.physical_floors);
    for (double tau : {r.tau_cr_s - 2e-5, r.tau_cr_s + 2e-5}) {
      const double lifted = std::log(analysis::multi_rate_spectral_radius(k.stories, lp, tau));
      const std::vector<double> y = rig_free_response(k.stories, kTick, tau, 4.0);
      const double rig = identified_log_rho(y, 2048, 16, 2 * static_cast<int>(k.stories.size()));
      DOUBLES_EQUAL(lifted, rig, 5e-9);
      CHECK_TRUE((rig > 0.0) == (tau > r.tau_cr_s));
    }
  }
}

// N = 10 (Delta t = 10/2048 s): the figures of the notes (regression; they follow the firmware's
// CommandGenerator). Single rate: 6.235015 ms at dt, 6.217058 ms at Delta t.
TEST(MultiRateAnalysis, TenSubstepsCriticalDelays) {
  const auto stories = test::paper_2dof();
  struct Case {
    int order, latency;
    double tau_ms;
  };
  for (const Case& k : {Case{1, 0, 6.217058}, Case{1, 5, 6.314233}, Case{1, 9, 5.603663}, Case{2, 0, 6.230310},
                        Case{2, 5, 6.234473}, Case{2, 9, 6.433832}, Case{3, 0, 6.233691}, Case{3, 5, 6.234113},
                        Case{3, 9, 6.280913}}) {
    const analysis::MultiRateCriticalDelay r = analysis::multi_rate_critical_delay(stories, loop_of(10, k.order, k.latency));
    CHECK_TRUE(r.found && !r.unstable_without_delay);
    DOUBLES_EQUAL(k.tau_ms * 1e-3, r.tau_cr_s, 2e-9);
  }
}

TEST(MultiRateAnalysis, RejectsBadInputsNamingTheField) {
  const auto s = test::paper_2dof();
  check_rejects([&] { analysis::multi_rate_spectral_radius(s, loop_of(0, 3, 0), 0.0); }, "substeps");
  check_rejects([&] { analysis::multi_rate_spectral_radius(s, loop_of(10, 0, 0), 0.0); }, "command_order");
  check_rejects([&] { analysis::multi_rate_spectral_radius(s, loop_of(10, 4, 0), 0.0); }, "command_order");
  check_rejects([&] { analysis::multi_rate_spectral_radius(s, loop_of(10, 3, 10), 0.0); }, "target_latency_ticks");
  check_rejects([&] { analysis::multi_rate_spectral_radius(s, loop_of(10, 3, -1), 0.0); }, "target_latency_ticks");
  check_rejects([&] { analysis::multi_rate_spectral_radius(s, loop_of(1, 3, 0, 0.0), 0.0); }, "tick_s");
  check_rejects([&] { analysis::multi_rate_spectral_radius(s, loop_of(1, 3, 0, std::numeric_limits<double>::quiet_NaN()), 0.0); }, "tick_s");
  MultiRateLoop bad_lambda = loop_of(1, 3, 0);
  bad_lambda.lambda = -4.0;
  check_rejects([&] { analysis::multi_rate_critical_delay(s, bad_lambda); }, "lambda");
  check_rejects([&] { analysis::multi_rate_spectral_radius(s, loop_of(1, 3, 0), -1e-3); }, "tau_s");
  check_rejects([&] { analysis::multi_rate_critical_delay(s, loop_of(1, 3, 0), 0.0); }, "tau_max_s");
  check_rejects([&] { analysis::command_generator_weights(loop_of(3, 2, 3)); }, "target_latency_ticks");
  // A numerical story on a physical floor (the firmware refuses it) and a frame with no interface.
  auto on_physical = test::shear_frame({1}, 3);
  check_rejects([&] { analysis::multi_rate_spectral_radius(on_physical, loop_of(1, 3, 0), 0.0); }, "stories");
  check_rejects([&] { analysis::multi_rate_spectral_radius(test::shear_frame({}, 2), loop_of(1, 3, 0), 0.0); }, "stories");
}
