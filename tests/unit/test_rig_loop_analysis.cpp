// The rig-loop method (analysis_tool/src/rig_loop.*, lifted_loop.*): the stable set of actual
// actuator delays for the loop as the rig runs it, with the firmware's delay compensation and the
// actuator's dynamics. RigLoopAnalysis: its identities and refusals. RigLoopRig: against the
// rig-mode emulation (the firmware controller behind the emulator's ServoActuator and Specimen),
// whose stability is identified from its free response (rig_identification.hpp).

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis_test_support.hpp"
#include "critical_delay.hpp"
#include "frame_matrices.hpp"
#include "lifted_loop.hpp"
#include "matrix_functions.hpp"
#include "multi_rate.hpp"
#include "rig_identification.hpp"
#include "stable_delays.hpp"

// CppUTest last: its leak-detecting operator new macro must not reach the standard headers.
#include <CppUTest/TestHarness.h>

#include "check_rejects.hpp"

using namespace rths;
using analysis::LoopCompensation;
using analysis::RigLoop;
using analysis::StableDelaySet;
using control::CompensationMode;

namespace {

using rths::test::check_rejects;

constexpr double kTick = 1.0 / 2048;

RigLoop rig_loop(CompensationMode mode = CompensationMode::none, int order = 0, double tau_c = 0.0) {
  RigLoop l;
  l.rates.tick_s = kTick;
  l.compensation.mode = mode;
  l.compensation.order = order;
  l.compensation.compensated_delay_s = tau_c;
  return l;
}

RigLoop first_order(double T) {
  RigLoop l = rig_loop();
  l.actuator.dynamics = model::ActuatorDynamics::first_order;
  l.actuator.time_constant_s = T;
  return l;
}

RigLoop third_order(double T, double fn, double zeta) {
  RigLoop l = rig_loop();
  l.actuator.dynamics = model::ActuatorDynamics::third_order;
  l.actuator.time_constant_s = T;
  l.actuator.natural_frequency_hz = fn;
  l.actuator.damping_ratio = zeta;
  return l;
}

// Issue 17's heavy-damper frame: 1 kg and 1000 N/m per story, 5 % on the numerical ground story,
// c = 2000 N s/m on the physical upper story (zeta = 31.6; c dt / m = 0.98 at 1/2048 s).
std::vector<model::Story> heavy_damper() {
  using model::Substructure;
  return {{1.0, 1000.0, 2.0 * 0.05 * std::sqrt(1000.0), Substructure::numerical, Substructure::numerical},
          {1.0, 1000.0, 2000.0, Substructure::physical, Substructure::physical}};
}

// The rig-mode run of the same loop: the controller compensates as `loop` says, the actuator has
// its dynamics. The limits and the detectors are out of the way, so that the free response shows
// the loop itself (a trip would end it early).
sim::RigOptions rig_options(const RigLoop& loop) {
  sim::RigOptions o;
  o.lambda = loop.rates.lambda;
  o.controller.compensation = loop.compensation.mode;
  o.controller.polynomial_order = loop.compensation.order;
  o.controller.compensated_delay_s = loop.compensation.compensated_delay_s;
  static_cast<model::Actuator&>(o.actuator) = loop.actuator;
  o.controller.envelope.velocity_mps = 1e9;
  o.controller.envelope.acceleration_mps2 = 1e12;
  o.controller.instability.floor_m = 1e9;
  return o;
}

// The rig's growth per tick (> 0 unstable); a run that overflowed (the controller trips on a
// value that is not finite, and its record stops moving) is unstable.
double rig_growth(const std::vector<model::Story>& stories, const RigLoop& loop, double tau) {
  const sim::RigRun run = test::rig_pulse_run(stories, kTick, tau, 2.5, 16, rig_options(loop));
  if (run.trip_time_s >= 0.0) return std::numeric_limits<double>::infinity();
  const double g = test::rig_log_rho(stories, kTick, tau, 16, rig_options(loop));
  return std::isfinite(g) ? g : std::numeric_limits<double>::infinity();
}

// Where the rig changes stability inside [lo, hi] (it must differ at the ends), to 2 us.
double rig_edge(const std::vector<model::Story>& stories, const RigLoop& loop, double lo, double hi) {
  const bool lo_stable = rig_growth(stories, loop, lo) < 0.0;
  CHECK_TRUE_TEXT(lo_stable != (rig_growth(stories, loop, hi) < 0.0), "the rig has the same stability at both ends");
  while (hi - lo > 2e-6) {
    const double mid = 0.5 * (lo + hi);
    ((rig_growth(stories, loop, mid) < 0.0) == lo_stable ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

bool analysed_stable(const StableDelaySet& set, double tau) {
  for (const auto& [lo, hi] : set.intervals)
    if (tau >= lo && tau <= hi) return true;
  return false;
}

double distance_to_an_edge(const StableDelaySet& set, double tau) {
  double d = std::numeric_limits<double>::infinity();
  for (const analysis::DelayEdge& e : set.edges) d = std::min(d, std::abs(e.tau_s - tau));
  return d;
}

}  // namespace

TEST_GROUP(RigLoopAnalysis){};
// Against rig-mode emulation: many emulated runs, so a group of its own that the sanitizer builds
// leave out (as MultiRateRig and RigEmulation).
TEST_GROUP(RigLoopRig){};

namespace {
// The eigenvalues sorted by real, then imaginary part, for comparing two solvers' lists.
std::vector<std::complex<double>> sorted(const Eigen::VectorXcd& v) {
  std::vector<std::complex<double>> out(v.data(), v.data() + v.size());
  std::sort(out.begin(), out.end(), [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return out;
}
}  // namespace

// The search's eigenvalue-only QR (matrix_functions.hpp) against Eigen's EigenSolver: random
// matrices of 1-40 rows with entries over 8 decades, matrices with known eigenvalues (a rotation
// block, a Jordan-like chain, zeros), every map of the paper model's rig-loop scan to 30 ms with
// and without compensation and dynamics; and a NaN is refused by name rather than looped on.
TEST(RigLoopAnalysis, TheEigenvalueOnlyQrAgreesWithEigenAndRefusesANaN) {
  std::mt19937 rng(17);
  std::normal_distribution<double> normal;
  for (int n = 1; n <= 40; ++n) {
    for (int rep = 0; rep < 6; ++rep) {
      Eigen::MatrixXd A(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) A(i, j) = normal(rng) * (rep % 2 == 0 ? std::pow(10.0, 2.0 * normal(rng)) : 1.0);
      Eigen::EigenSolver<Eigen::MatrixXd> reference(A, false);
      const auto want = sorted(reference.eigenvalues()), got = sorted(analysis::eigenvalues(A, "random"));
      const double scale = reference.eigenvalues().cwiseAbs().maxCoeff();
      double worst = 0.0;
      for (std::size_t i = 0; i < want.size(); ++i) worst = std::max(worst, std::abs(want[i] - got[i]));
      CHECK_TEXT(worst <= 1e-9 * scale, ("n = " + std::to_string(n) + ": " + std::to_string(worst / scale)).c_str());
    }
  }
  // Known spectra: a rotation by 0.3 rad scaled by 0.999 (a lightly damped mode per tick), a
  // chain with eigenvalue 0.5 four times, and the zero matrix.
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(6, 6);
  R.topLeftCorner(2, 2) << std::cos(0.3), -std::sin(0.3), std::sin(0.3), std::cos(0.3);
  R.topLeftCorner(2, 2) *= 0.999;
  R.bottomRightCorner(4, 4) = 0.5 * Eigen::MatrixXd::Identity(4, 4);
  for (int i = 2; i < 5; ++i) R(i, i + 1) = 1.0;
  const Eigen::VectorXcd ev = analysis::eigenvalues(R, "known");
  int rotation = 0, chain = 0;
  for (const std::complex<double> e : ev) {
    rotation += std::abs(e - std::polar(0.999, 0.3)) < 1e-12 || std::abs(e - std::polar(0.999, -0.3)) < 1e-12;
    chain += std::abs(e - 0.5) < 1e-3;  // a defective eigenvalue: accurate to eps^(1/4)
  }
  LONGS_EQUAL(2, rotation);
  LONGS_EQUAL(4, chain);
  DOUBLES_EQUAL(0.0, analysis::spectral_radius(Eigen::MatrixXd::Zero(5, 5), "zero"), 0.0);
  // The cyclic shift, on which the standard shifts stall (they are 0): only the exceptional ones
  // move it. Its eigenvalues are the 7th roots of unity.
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(7, 7);
  for (int i = 1; i < 7; ++i) P(i, i - 1) = 1.0;
  P(0, 6) = 1.0;
  int roots = 0;
  for (const std::complex<double> e : analysis::eigenvalues(P, "cyclic"))
    for (int k = 0; k < 7; ++k) roots += std::abs(e - std::polar(1.0, 2.0 * M_PI * k / 7.0)) < 1e-12;
  LONGS_EQUAL(7, roots);
  // The scan's own maps: rho to 1e-9 relative (two backward-stable solvers on non-normal maps),
  // and the same verdict wherever rho is not within that of 1.
  const auto stories = test::paper_2dof();
  for (const RigLoop& loop : {rig_loop(), rig_loop(CompensationMode::polynomial, 3, 0.008), third_order(0.001, 60.0, 0.7)}) {
    for (int i = 0; i <= 120; ++i) {
      const Eigen::MatrixXd phi = analysis::LiftedLoop(stories, loop, i * 0.03 / 120).map().phi;
      Eigen::MatrixXd balanced = phi;
      analysis::balance(balanced);
      Eigen::EigenSolver<Eigen::MatrixXd> reference(balanced, false);
      const double want = reference.eigenvalues().cwiseAbs().maxCoeff(), got = analysis::spectral_radius(phi, "map");
      DOUBLES_EQUAL(want, got, 1e-9 * std::max(1.0, want));
      if (std::abs(want - 1.0) > 1e-9) CHECK_EQUAL(want < 1.0, got < 1.0);
    }
  }
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(4, 4);
  bad(2, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    analysis::spectral_radius(bad, "the lifted map");
    FAIL("a NaN must not give a spectral radius");
  } catch (const std::runtime_error& e) {
    STRCMP_EQUAL("the lifted map: the matrix holds a NaN or an infinity", e.what());
  }
}

// No compensation, a pure delay: the rig loop is the single-rate lifted loop (one stable interval
// from 0 to its tau_cr), and within 0.3 ms of discrete-exact (docs/theory.md "The rig loop").
TEST(RigLoopAnalysis, UncompensatedPureDelayIsTheLiftedSingleRateLoop) {
  const auto stories = test::paper_2dof();
  const StableDelaySet set = analysis::rig_loop_stable_delays(stories, rig_loop(), 0.03);
  LONGS_EQUAL(1, set.intervals.size());
  DOUBLES_EQUAL(0.0, set.intervals[0].first, 0.0);
  analysis::MultiRateLoop single;
  single.tick_s = kTick;
  const auto mr = analysis::multi_rate_critical_delay(stories, single);
  DOUBLES_EQUAL(mr.tau_cr_s, set.tau_cr_s(), 2e-9);
  DOUBLES_EQUAL(mr.omega_cr_rad_s, set.edges.at(0).omega_rad_s, 1e-3);
  CHECK_TRUE(set.edges[0].destabilising);
  const auto exact = analysis::critical_delay(analysis::assemble_frame(stories),
                                              {analysis::Domain::discrete, analysis::DelayKind::exact, 1, kTick}, 4.0);
  DOUBLES_EQUAL(exact.tau_cr_s, set.tau_cr_s(), 0.3e-3);
}

// Over-compensation (tau_c above tau_a) destabilises the low mode, under-compensation the high one
// (Wallace et al. 2005): poly:1 at 8 ms is stable only between the two edges. Poly:3 at 8 ms is
// unstable for every delay, near the tick's Nyquist frequency.
TEST(RigLoopAnalysis, CompensationMovesBothEdgesAndPoly3At8MsIsUnstableEverywhere) {
  const auto stories = test::paper_2dof();
  const StableDelaySet p1 = analysis::rig_loop_stable_delays(stories, rig_loop(CompensationMode::polynomial, 1, 0.008), 0.03);
  LONGS_EQUAL(1, p1.intervals.size());
  LONGS_EQUAL(2, p1.edges.size());
  CHECK_FALSE(p1.edges[0].destabilising);  // unstable below: over-compensated
  CHECK_TRUE(p1.edges[1].destabilising);
  CHECK_TRUE(p1.edges[0].omega_rad_s < 30.0);  // mode 1 (3.1 Hz)
  CHECK_TRUE(p1.edges[1].omega_rad_s > 45.0);  // mode 2 (8.1 Hz)
  CHECK_TRUE(p1.intervals[0].first > 1e-3 && p1.intervals[0].second > 0.012);
  DOUBLES_EQUAL(0.0, p1.tau_cr_s(), 0.0);  // not stable from 0

  const RigLoop p3 = rig_loop(CompensationMode::polynomial, 3, 0.008);
  const StableDelaySet s3 = analysis::rig_loop_stable_delays(stories, p3, 0.03);
  CHECK_TRUE(s3.intervals.empty());
  const analysis::LiftedLoop at8(stories, p3, 0.008);
  CHECK_TRUE(at8.spectral_radius() > 1.0);
  CHECK_TRUE(at8.dominant_mode().omega_rad_s > 0.8 * 3.14159265358979 / kTick);

  // Adaptive, converged (tau_c = tau_a): stable from 0.
  const StableDelaySet ad = analysis::rig_loop_stable_delays(stories, rig_loop(CompensationMode::adaptive, 2), 0.03);
  CHECK_TRUE(!ad.intervals.empty() && ad.intervals[0].first == 0.0 && ad.tau_cr_s() > 0.008);
}

// A servo lag adds phase: the loop tolerates less pure delay. Three states per actuator for the
// third-order model, one for the first.
TEST(RigLoopAnalysis, ActuatorDynamicsLowerTauCrAndAddTheirStates) {
  const auto stories = test::paper_2dof();
  const double pure = analysis::rig_loop_stable_delays(stories, rig_loop(), 0.02).tau_cr_s();
  const double lag = analysis::rig_loop_stable_delays(stories, first_order(0.005), 0.02).tau_cr_s();
  const double servo = analysis::rig_loop_stable_delays(stories, third_order(0.001, 60.0, 0.7), 0.02).tau_cr_s();
  CHECK_TRUE(lag > 0.0 && lag < pure - 1e-3);
  CHECK_TRUE(servo > 0.0 && servo < pure);
  // A 20 Hz oil column lags the 8.1 Hz mode by about 34 degrees, more than the loop's margin
  // (6.2 ms at 50.9 rad/s is 18 degrees): unstable without delay.
  const StableDelaySet slow = analysis::rig_loop_stable_delays(stories, third_order(0.001, 20.0, 0.7), 0.02);
  CHECK_TRUE(slow.intervals.empty() && slow.rho_at_zero > 1.0);
  LONGS_EQUAL(1, analysis::LiftedLoop(stories, first_order(0.005), 0.004).map().actuator_states);
  LONGS_EQUAL(3, analysis::LiftedLoop(stories, third_order(0.001, 20.0, 0.7), 0.004).map().actuator_states);
}

// The heavy damper: the set is not one interval. Just below each multiple q dt of the tick from
// q = 9 on, the loop is unstable in a window that ends at q dt and widens with q (17 us at 9 dt,
// 56 us at 61 dt). A pure delay moves the actuator along the piecewise-linear command trajectory,
// whose rate jumps at every breakpoint, and the damper (c dt / m = 0.98) turns that rate into the
// measured force: inside a window the rate read at the tick is the segment's after a breakpoint
// (docs/theory.md "The rig loop"). Any servo lag smooths the rate, and the windows are gone.
TEST(RigLoopAnalysis, AHeavyDamperHasUnstableWindowsEndingOnTicksThatAServoLagRemoves) {
  const StableDelaySet set = analysis::rig_loop_stable_delays(heavy_damper(), rig_loop(), 0.025);
  CHECK_TRUE(set.intervals.size() > 40);
  DOUBLES_EQUAL(4.3928e-3, set.tau_cr_s(), 1e-7);
  LONGS_EQUAL(0, set.edges.size() % 2);
  for (std::size_t i = 1; i < set.edges.size(); i += 2) {  // each window (edge i-1, edge i]
    CHECK_TRUE(set.edges[i - 1].destabilising);
    CHECK_FALSE(set.edges[i].destabilising);
    const double q = set.edges[i].tau_s / kTick;
    DOUBLES_EQUAL(std::round(q), q, 1e-4);  // ends on a tick
    CHECK_TRUE(set.edges[i].tau_s - set.edges[i - 1].tau_s < kTick / 8);
  }
  RigLoop lag = first_order(0.2e-3);
  const StableDelaySet smooth = analysis::rig_loop_stable_delays(heavy_damper(), lag, 0.025);
  LONGS_EQUAL(1, smooth.intervals.size());
  DOUBLES_EQUAL(0.025, smooth.intervals[0].second, 0.0);  // stable up to the search's limit
}

// Adaptive compensation at a given actual delay: the band of delay-estimate error that stays
// stable. Its edges are where the loop map's spectral radius crosses 1, and it agrees with the
// stable set of tau_a at a fixed tau_c (poly:2 at 8 ms is stable at tau_a = 8 ms, and so the band
// at tau_a = 8 ms holds tau_c = 8 ms).
TEST(RigLoopAnalysis, AdaptiveCompensationHasABandOfEstimateErrorThatStaysStable) {
  const auto stories = test::paper_2dof();
  const RigLoop adaptive = rig_loop(CompensationMode::adaptive, 2);
  const analysis::CompensatedDelayBand band = analysis::stable_compensated_delays(stories, adaptive, 0.008, 0.03);
  CHECK_TRUE(band.stable);
  DOUBLES_EQUAL(0.008, band.centre_s, 0.0);
  CHECK_TRUE(band.lo_edge_found && band.hi_edge_found);
  CHECK_TRUE(band.lo_s < 0.008 - 0.005 && band.hi_s > 0.008 + 0.004);  // about -6.2 .. +4.7 ms of error
  RigLoop at = rig_loop(CompensationMode::polynomial, 2, 0.0);
  for (const double edge : {band.lo_s, band.hi_s}) {
    at.compensation.compensated_delay_s = edge + (edge == band.lo_s ? 1e-6 : -1e-6);
    CHECK_TRUE(analysis::LiftedLoop(stories, at, 0.008).spectral_radius() < 1.0);
    at.compensation.compensated_delay_s = edge + (edge == band.lo_s ? -1e-6 : 1e-6);
    CHECK_TRUE(analysis::LiftedLoop(stories, at, 0.008).spectral_radius() > 1.0);
  }
  CHECK_TRUE(band.hi_edge.omega_rad_s > 0.9 * 3.14159265358979 / kTick);  // over-estimated: the Nyquist chatter
  CHECK_TRUE(band.lo_edge.omega_rad_s > 45.0 && band.lo_edge.omega_rad_s < 60.0);  // under-estimated: mode 2
  const analysis::CompensatedDelayBand unstable =
      analysis::stable_compensated_delays(stories, rig_loop(CompensationMode::polynomial, 3, 0.008), 0.008, 0.03);
  CHECK_FALSE(unstable.stable);
  check_rejects([&] { analysis::stable_compensated_delays(stories, rig_loop(), 0.008, 0.03); }, "compensation");
}

TEST(RigLoopAnalysis, BadLoopsAreRefusedByName) {
  const auto stories = test::paper_2dof();
  check_rejects([&] { analysis::rig_loop_stable_delays(stories, rig_loop(CompensationMode::polynomial, 4, 0.008), 0.01); },
                "compensation order");
  check_rejects([&] { analysis::rig_loop_stable_delays(stories, rig_loop(CompensationMode::polynomial, 2, -1.0), 0.01); },
                "compensated delay");
  check_rejects([&] { analysis::rig_loop_stable_delays(stories, first_order(0.0), 0.01); }, "time_constant_s");
  check_rejects([&] { analysis::rig_loop_stable_delays(stories, third_order(0.001, 0.0, 0.7), 0.01); }, "natural_frequency_hz");
  check_rejects([&] { analysis::rig_loop_stable_delays(stories, rig_loop(), 0.0); }, "tau_max_s");
  check_rejects([&] { analysis::rig_loop_stable_delays(test::shear_frame({1}, 3), rig_loop(), 0.01); }, "stories");
}

// Three edges bisected in the rig land within 0.3 ms of the analysed ones (measured: within a few
// microseconds; the rig's RK4 and Euler sub-steps are the difference).
TEST(RigLoopRig, EdgesBisectedInTheRigLandOnTheAnalysedEdges) {
  const auto stories = test::paper_2dof();
  const RigLoop p1 = rig_loop(CompensationMode::polynomial, 1, 0.008);
  const StableDelaySet set = analysis::rig_loop_stable_delays(stories, p1, 0.02);
  for (const analysis::DelayEdge& e : set.edges) {
    const double rig = rig_edge(stories, p1, e.tau_s - 0.3e-3, e.tau_s + 0.3e-3);
    DOUBLES_EQUAL(e.tau_s, rig, 0.3e-3);
  }
  for (const RigLoop& loop : {first_order(0.005), third_order(0.001, 60.0, 0.7)}) {
    const double tau = analysis::rig_loop_stable_delays(stories, loop, 0.02).tau_cr_s();
    DOUBLES_EQUAL(tau, rig_edge(stories, loop, tau - 0.3e-3, tau + 0.3e-3), 0.3e-3);
  }
  // The 20 Hz oil column: unstable with no delay at all, in the rig too.
  CHECK_TRUE(rig_growth(stories, third_order(0.001, 20.0, 0.7), 0.0) > 0.0);
}

// The grid: poly:0..3, tau_a in {2, 4, 8, 12, 16} ms, tau_c = tau_a and tau_a +- 2 ms. Where
// tau_a is more than 0.3 ms from an analysed edge, the rig's verdict is the analysis's.
TEST(RigLoopRig, CompensationVerdictsAreTheRigs) {
  const auto stories = test::paper_2dof();
  int compared = 0, unstable = 0;
  for (int order = 0; order <= 3; ++order)
    for (double tau_a : {0.002, 0.004, 0.008, 0.012, 0.016})
      for (double offset : {-0.002, 0.0, 0.002}) {
        const RigLoop loop = rig_loop(CompensationMode::polynomial, order, tau_a + offset);
        const StableDelaySet set = analysis::rig_loop_stable_delays(stories, loop, 0.02);
        if (distance_to_an_edge(set, tau_a) <= 0.3e-3) continue;
        const bool analysed = analysed_stable(set, tau_a);
        const bool rig = rig_growth(stories, loop, tau_a) < 0.0;
        const std::string what = "poly:" + std::to_string(order) + " tau_a " + std::to_string(tau_a) + " tau_c " +
                                 std::to_string(tau_a + offset) + (analysed ? ": analysed stable" : ": analysed unstable");
        CHECK_EQUAL_TEXT(analysed, rig, what.c_str());
        ++compared;
        unstable += analysed ? 0 : 1;
      }
  CHECK_TRUE(compared >= 50);
  CHECK_TRUE(unstable >= 10 && compared - unstable >= 10);  // both verdicts are exercised
}

// Poly:3 at tau_a = tau_c = 8 ms: the rig's command chatters at the analysed crossing frequency,
// within 5 %. The chatter's frequency is read from the command's second difference (which leaves
// the structural motion out): its sign changes per tick are omega dt / pi.
TEST(RigLoopRig, Poly3At8MsChattersAtTheAnalysedFrequency) {
  const auto stories = test::paper_2dof();
  const RigLoop p3 = rig_loop(CompensationMode::polynomial, 3, 0.008);
  const analysis::LiftedLoop::Mode mode = analysis::LiftedLoop(stories, p3, 0.008).dominant_mode();
  CHECK_TRUE(std::abs(mode.eigenvalue) > 1.0);
  const sim::RigRun run = test::rig_pulse_run(stories, kTick, 0.008, 0.2, 16, rig_options(p3));
  const long end = run.trip_time_s >= 0.0 ? std::lround(run.trip_time_s / kTick) : static_cast<long>(run.command_m.size());
  CHECK_TRUE(end > 100);
  int changes = 0, counted = 0;
  double last = 0.0;
  for (long k = end - 60; k < end; ++k) {  // the last 60 ticks before it overflowed or ended
    const auto c = [&](long i) { return run.command_m[static_cast<std::size_t>(i)](0); };
    const double d2 = c(k) - 2.0 * c(k - 1) + c(k - 2);
    if (counted > 0 && d2 * last < 0.0) ++changes;
    last = d2;
    ++counted;
  }
  const double omega = 3.14159265358979323846 * changes / (counted - 1) / kTick;
  DOUBLES_EQUAL(mode.omega_rad_s, omega, 0.05 * mode.omega_rad_s);
}

// The heavy damper: in its windows the rig grows, between them it decays, as the analysis says.
// Its free response is one slow mode (rho 0.999756 per tick between the windows), which an AR fit
// of higher order overfits with spurious poles: the growth is read from the envelope instead, the
// peak over [3.5, 4] s against the peak over [0.5, 1] s (the windows' modes start small). With a 0.2 ms servo lag even the windows
// decay.
TEST(RigLoopRig, AHeavyDampersWindowsAreTheRigs) {
  const auto stories = heavy_damper();
  auto envelope_growth = [&](const RigLoop& loop, double tau) {
    const std::vector<double> y = test::rig_free_response(stories, kTick, tau, 4.0, 16, rig_options(loop));
    auto peak = [&](double from, double to) {
      double m = 0.0;
      for (long k = std::lround(from / kTick); k < std::lround(to / kTick); ++k) m = std::max(m, std::abs(y[static_cast<std::size_t>(k)]));
      return m;
    };
    const double g = std::log(peak(3.5, 4.0) / peak(0.5, 1.0));
    return std::isfinite(g) ? g : std::numeric_limits<double>::infinity();
  };
  const StableDelaySet set = analysis::rig_loop_stable_delays(stories, rig_loop(), 0.025);
  int windows = 0;
  for (double tau : {0.0066, 0.00683, 0.0070, 0.0120, 0.01269, 0.0150, 0.02001}) {
    const std::string what = "tau " + std::to_string(tau);
    const bool analysed = analysed_stable(set, tau);
    windows += analysed ? 0 : 1;
    CHECK_EQUAL_TEXT(analysed, envelope_growth(rig_loop(), tau) < 0.0, what.c_str());
  }
  LONGS_EQUAL(3, windows);
  CHECK_TRUE(envelope_growth(first_order(0.2e-3), 0.00683) < 0.0);
}
