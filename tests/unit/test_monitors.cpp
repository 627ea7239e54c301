// The controller's monitors, each on its own with synthetic signals (controller.hpp wires them):
// the command envelope, the ramp home, the instability detector, the frozen-sensor monitor, the
// delay interlock, the energy indicator and its band-pass, and the precondition hook.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "rths/control/band_pass.hpp"
#include "rths/control/command_envelope.hpp"
#include "rths/control/delay_interlock.hpp"
#include "rths/control/energy_indicator.hpp"
#include "rths/control/frozen_sensor_monitor.hpp"
#include "rths/control/instability_detector.hpp"
#include "rths/control/precondition.hpp"
#include "rths/control/safe_ramp.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::control;

namespace {
constexpr double kDt = 1.0 / 2048;
using Vec1 = Eigen::Matrix<double, 1, 1>;
using Vec2 = Eigen::Matrix<double, 2, 1>;
Vec1 v1(double x) { return Vec1::Constant(x); }
}  // namespace

TEST_GROUP(CommandEnvelope){};

TEST(CommandEnvelope, EachLimitIsCheckedAgainstTheLastTwoCommandsSentAndNamesTheActuator) {
  CommandEnvelope<2> env;
  const CommandEnvelopeConfig cfg;  // 0.1 m, 1 m/s, 200 m/s^2
  env.configure(cfg, kDt);
  env.reset(Vec2::Zero());
  // Within every limit: a step of 0.9 v_max dt from rest, whose second difference is the same step.
  const double step = 0.9 * cfg.velocity_mps * kDt;  // 0.44 mm: beyond a_max dt^2 = 0.048 mm
  EnvelopeVerdict v = env.check(Vec2(0.0, 0.5 * cfg.acceleration_mps2 * kDt * kDt));
  CHECK_TRUE(v.ok());
  LONGS_EQUAL(-1, v.actuator);
  // From rest, a step the velocity limit allows breaks the acceleration limit: on actuator 1.
  v = env.check(Vec2(0.0, step));
  CHECK_TRUE(v.broken == EnvelopeLimit::acceleration);
  LONGS_EQUAL(1, v.actuator);
  // Moving at that rate already (two commands sent), the same step again is fine ...
  env.record_sent(Vec2(0.0, step));
  env.record_sent(Vec2(0.0, 2 * step));
  CHECK_TRUE(env.check(Vec2(0.0, 3 * step)).ok());
  DOUBLES_EQUAL(step / kDt, env.last_velocity()(1), 1e-9);
  // ... a faster one is not (velocity before acceleration), nor a command past the stroke.
  v = env.check(Vec2(0.0, 2 * step + 1.2 * cfg.velocity_mps * kDt));
  CHECK_TRUE(v.broken == EnvelopeLimit::velocity);
  LONGS_EQUAL(1, v.actuator);
  env.reset(Vec2(0.0, 0.0999));
  v = env.check(Vec2(0.0, 0.1001));
  CHECK_TRUE(v.broken == EnvelopeLimit::stroke);
  v = env.check(Vec2(std::nan(""), 0.0));
  CHECK_TRUE(v.broken == EnvelopeLimit::not_finite);
  LONGS_EQUAL(0, v.actuator);
  // A refused command is not recorded: the last sent stays what it was.
  DOUBLES_EQUAL(0.0999, env.last_sent()(1), 0.0);
}

TEST(CommandEnvelope, BadSettingsAreNamed) {
  CommandEnvelopeConfig c;
  CHECK_TRUE(check(c) == nullptr);
  c.velocity_mps = 0.0;
  STRCMP_CONTAINS("velocity", check(c));
  c = {};
  c.acceleration_mps2 = std::nan("");
  STRCMP_CONTAINS("acceleration", check(c));
  c = {};
  c.stroke_m = -1.0;
  STRCMP_CONTAINS("stroke", check(c));
}

TEST_GROUP(SafeRamp){};

namespace {
// Samples a ramp at the tick and checks the envelope on every step, from the two commands sent
// before it (at `start` moving at `v0`); returns the last value.
double check_ramp_within(const SafeRamp& r, double start, double v0, double v_max, double a_max, double safe) {
  double c2 = start - v0 * kDt, c1 = start;
  const int ticks = static_cast<int>(r.duration_s() / kDt) + 3;
  for (int k = 1; k <= ticks; ++k) {
    const double c = r.at(k * kDt);
    CHECK_TRUE(std::abs(c - c1) <= v_max * kDt * (1 + 1e-9));
    CHECK_TRUE(std::abs(c - 2 * c1 + c2) <= a_max * kDt * kDt * (1 + 1e-6) + 1e-15);
    c2 = c1;
    c1 = c;
  }
  DOUBLES_EQUAL(safe, c1, 0.0);
  return c1;
}
}  // namespace

TEST(SafeRamp, BrakesThenHalfCosineWithinTheLimitsAndNeverShorterThanTheRampTime) {
  SafeRamp r;
  // Small move at rest: the ramp time rules (the half cosine of the old ramp).
  r.begin(0.004, 0.0, 0.0, 0.5, 1.0, 200.0);
  DOUBLES_EQUAL(0.5, r.duration_s(), 1e-15);
  DOUBLES_EQUAL(0.004 * (1 - 0.5 * (1 - std::cos(M_PI * 0.1 / 0.5))), r.at(0.1), 1e-15);
  check_ramp_within(r, 0.004, 0.0, 1.0, 200.0, 0.0);
  // Moving away from safe at 0.9 m/s: brakes at 200 m/s^2 (4.5 ms, 2.0 mm further), then comes back.
  r.begin(0.05, 0.9, 0.0, 0.5, 1.0, 200.0);
  DOUBLES_EQUAL(0.05 + 0.9 * 0.9 / 400.0, r.at(0.9 / 200.0), 1e-12);
  CHECK_TRUE(r.duration_s() >= 0.5 + 0.9 / 200.0);
  check_ramp_within(r, 0.05, 0.9, 1.0, 200.0, 0.0);
  // A long way home under tight limits: the ramp stretches (pi d / (2 v), pi sqrt(d / (2 a))).
  r.begin(0.8, 0.0, 0.0, 0.5, 0.5, 2.0);
  DOUBLES_EQUAL(std::max(M_PI * 0.8 / 1.0, M_PI * std::sqrt(0.8 / 4.0)), r.duration_s(), 1e-12);
  check_ramp_within(r, 0.8, 0.0, 0.5, 2.0, 0.0);
  // Towards safe, fast: it still brakes first (the rate cannot jump).
  r.begin(-0.02, 0.6, 0.001, 0.5, 1.0, 200.0);
  check_ramp_within(r, -0.02, 0.6, 1.0, 200.0, 0.001);
}

TEST_GROUP(InstabilityDetector){};

namespace {
// Feeds command = target + e_k for the given e sequence; returns the tick that tripped (-1: none).
int first_trip(InstabilityDetector<1>& d, const std::vector<double>& e) {
  d.reset();
  for (std::size_t k = 0; k < e.size(); ++k)
    if (d.update(v1(0.3 + e[k]), v1(0.3))) return static_cast<int>(k);
  return -1;
}
}  // namespace

TEST(InstabilityDetector, NyquistGrowthTripsOnTheSecondGrowingTickAboveTheFloor) {
  InstabilityDetector<1> d;
  d.configure({});  // floor 10 um, growth 1 (not decaying), 2 ticks
  // A smooth correction (what compensation adds to a smooth target): never, however large.
  std::vector<double> smooth;
  for (int k = 0; k < 4096; ++k) smooth.push_back(0.01 * std::sin(2 * M_PI * 5.0 * k * kDt));
  LONGS_EQUAL(-1, first_trip(d, smooth));
  // Alternating and tripling per tick from 1 nm: h triples too; trips at the first tick that has
  // two growing ticks behind it and |h| >= 10 um.
  std::vector<double> chatter;
  for (int k = 0; k < 20; ++k) chatter.push_back(1e-9 * std::pow(-3.0, k));
  const int k = first_trip(d, chatter);
  CHECK_TRUE(k > 0);
  const double h = std::abs(chatter[k] - 2 * chatter[k - 1] + chatter[k - 2]);
  CHECK_TRUE(h >= 1e-5);
  const double h_before = std::abs(chatter[k - 1] - 2 * chatter[k - 2] + chatter[k - 3]);
  CHECK_TRUE(h_before < 1e-5);  // no later than needed
  LONGS_EQUAL(0, d.actuator());
  // A kick that rings down from 2 um (the second difference's own transient peaks at 5.8 um):
  // never. The same kick from 1 mm trips: an alternation at the floor that has not died down
  // over two ticks is what the detector is for (the loop's high-frequency mode rings).
  std::vector<double> ring;
  for (int k2 = 0; k2 < 40; ++k2) ring.push_back(k2 < 5 ? 0.0 : 2e-6 * std::pow(-0.7, k2 - 5));
  LONGS_EQUAL(-1, first_trip(d, ring));
  for (double& x : ring) x *= 500.0;
  LONGS_EQUAL(7, first_trip(d, ring));
  // A steady ringing counts, but trips only at the floor: 2 um of e (h = 8 um) never, 3 um (h =
  // 12 um) on the first tick with two counting ticks behind it.
  std::vector<double> steady;
  for (int k2 = 0; k2 < 100; ++k2) steady.push_back(k2 < 3 ? 0.0 : 2e-6 * std::pow(-1.0, k2));
  LONGS_EQUAL(-1, first_trip(d, steady));
  for (double& x : steady) x *= 1.5;
  LONGS_EQUAL(5, first_trip(d, steady));
  // With a growth factor of 2, a 1.5x growth per tick does not count.
  InstabilityDetectorConfig strict;
  strict.growth = 2.0;
  d.configure(strict);
  std::vector<double> slow;
  for (int k2 = 0; k2 < 40; ++k2) slow.push_back(1e-6 * std::pow(-1.5, k2));
  LONGS_EQUAL(-1, first_trip(d, slow));
}

TEST(InstabilityDetector, SettingsAreChecked) {
  InstabilityDetectorConfig c;
  CHECK_TRUE(check(c) == nullptr);
  c.growth = 0.9;
  STRCMP_CONTAINS("growth", check(c));
  c = {};
  c.confirm_ticks = 0;
  STRCMP_CONTAINS("confirm_ticks", check(c));
  c = {};
  c.floor_m = 0.0;
  STRCMP_CONTAINS("floor_m", check(c));
}

TEST_GROUP(FrozenSensorMonitor){};

TEST(FrozenSensorMonitor, AFrozenValueWhileTheCommandTravelsTripsAfterTheWindow) {
  FrozenSensorMonitor<2> m;
  FrozenSensorConfig cfg;  // 0.1 s, 1 mm, exactly frozen
  m.configure(cfg, kDt);
  m.reset();
  const long window = std::lround(cfg.window_s / kDt);
  // Actuator 0 follows its command 8 ticks late; actuator 1's sensor freezes at tick 2048 (1 s),
  // where its command moves fastest (63 mm/s: 1 mm in 16 ms, well within the window).
  auto command = [](long k, int j) { return (j == 0 ? 0.01 : 0.02) * std::sin(2 * M_PI * 0.5 * k * kDt); };
  long tripped = -1;
  for (long k = 0; k < 3000 && tripped < 0; ++k) {
    const double x1 = command(std::min(k, 2048L) - 8, 1);
    if (m.update(Vec2(command(k - 8, 0), x1), Vec2(command(k - 1, 0), command(k - 1, 1)))) tripped = k;
  }
  LONGS_EQUAL(2048 + window, tripped);
  LONGS_EQUAL(1, m.actuator());
}

TEST(FrozenSensorMonitor, AStillCommandOrAMovingSensorNeverTrips) {
  FrozenSensorMonitor<1> m;
  m.configure({}, kDt);
  m.reset();
  // Rest (command and sensor still), then a sensor quantised to 2 um following a slow command: a
  // value held for a few ticks between LSB steps is not frozen for the window.
  for (long k = 0; k < 20000; ++k) {
    const double c = k < 4000 ? 0.0 : 0.005 * std::sin(2 * M_PI * 0.2 * (k - 4000) * kDt);
    const double x = 2e-6 * std::round(c / 2e-6);
    CHECK_FALSE(m.update(v1(x), v1(c)));
  }
}

TEST_GROUP(DelayInterlock){};

TEST(DelayInterlock, TripsAfterTheConfirmationTimeAboveTheThresholdAndNeverDisarmed) {
  DelayInterlock d;
  d.configure(0.1, kDt);  // 204.8 ticks: trips on the 205th
  CHECK_FALSE(d.update(1.0));  // disarmed
  d.arm(0.005);
  DOUBLES_EQUAL(0.005, d.threshold_s(), 0.0);
  for (int k = 1; k < 205; ++k) CHECK_FALSE(d.update(0.006));
  CHECK_FALSE(d.update(0.004));  // one tick below resets the count
  for (int k = 1; k < 205; ++k) CHECK_FALSE(d.update(0.005));
  CHECK_TRUE(d.update(0.005));
}

// The limit's intervals: (0, 1] ms and [3, 12.3] ms, margin 2 ms, as limit_artifact_samples.hpp's
// rig-loop sample; confirm 0.1 s (205 ticks at 2048 Hz).
TEST(DelayInterlock, TheBandTripsOutsideEveryIntervalLessTheMarginAfterTheLag) {
  rths::limit::LimitArtifact a{};
  a.margin_s = 0.002;
  a.interval_count = 2;
  a.stable_intervals[0] = {0.0, 0.001};
  a.stable_intervals[1] = {0.003, 0.0123};
  DelayBandInterlock d;
  d.configure(0.1, kDt);
  CHECK_TRUE(d.holds(1.0));  // disarmed: every estimate holds, nothing trips
  CHECK_FALSE(d.update(false));
  d.arm(a, 0.005);  // a 5 ms lag: estimates read 5 ms long
  CHECK_TRUE(d.armed());
  CHECK_TRUE(d.holds(0.013));    // 8 ms of pure delay
  CHECK_FALSE(d.holds(0.010));   // 5 ms: on the lower trip edge 3 + 2 ms
  CHECK_TRUE(d.holds(0.01001));
  CHECK_TRUE(d.holds(0.01529));  // 10.29 ms
  CHECK_FALSE(d.holds(0.0153));  // 10.3 ms: the upper trip edge 12.3 - 2 ms
  CHECK_FALSE(d.holds(0.0055));  // 0.5 ms: in the first interval, which its margin leaves empty
  for (int k = 1; k < 205; ++k) CHECK_FALSE(d.update(false));
  CHECK_FALSE(d.update(true));  // one tick inside resets the count
  for (int k = 1; k < 205; ++k) CHECK_FALSE(d.update(false));
  CHECK_TRUE(d.update(false));
  d.disarm();
  CHECK_FALSE(d.update(false));
}

// A limit with a threshold per actuator (4 and 9 ms, margin 2 ms): each actuator is held to its own.
TEST(DelayInterlock, EachActuatorAgainstItsOwnThreshold) {
  rths::limit::LimitArtifact a{};
  a.method = rths::limit::Method::discrete_exact;
  a.tau_cr_s = 0.004;
  a.margin_s = 0.002;
  a.interval_count = 1;
  a.stable_intervals[0] = {0.0, 0.004};
  a.actuator_count = 2;
  a.actuator_tau_s[0] = 0.004;
  a.actuator_tau_s[1] = 0.009;
  DelayInterlock d;
  d.configure(0.0, kDt);
  d.arm(a);
  DOUBLES_EQUAL(0.002, d.threshold_s(), 1e-15);
  DOUBLES_EQUAL(0.002, d.threshold_s(0), 1e-15);
  DOUBLES_EQUAL(0.007, d.threshold_s(1), 1e-15);
  CHECK_FALSE(d.exceeded(0, 0.0019));
  CHECK_TRUE(d.exceeded(0, 0.0021));
  CHECK_FALSE(d.exceeded(1, 0.0060));  // above actuator 1's, below its own
  CHECK_TRUE(d.exceeded(1, 0.0071));
  CHECK_TRUE(d.update_any(true));      // confirm 0: one tick
  DelayBandInterlock b;
  b.configure(0.0, kDt);
  b.arm(a, 0.001);  // a 1 ms lag taken off each estimate
  CHECK_TRUE(b.holds(0, 0.0029));
  CHECK_FALSE(b.holds(0, 0.0031));
  CHECK_TRUE(b.holds(1, 0.0069));      // 5.9 ms of pure delay: inside actuator 2's (0, 7) ms
  CHECK_FALSE(b.holds(1, 0.0081));
  CHECK_FALSE(b.holds(0.0069));        // the intervals alone: beyond [0, 4) ms less the margin
  // Without per-actuator thresholds every actuator has the one.
  a.actuator_count = 0;
  a.actuator_tau_s = {};
  d.arm(a);
  DOUBLES_EQUAL(0.002, d.threshold_s(1), 1e-15);
  CHECK_TRUE(d.exceeded(1, 0.0021));
}

TEST_GROUP(BandPass){};

namespace {
// Steady-state gain and phase [rad] of the filter at omega, from the last cycles of a long sine.
void response(BandPass<1>& bp, double omega, double dt, double& gain, double& phase) {
  const int n = static_cast<int>(60.0 / dt);
  double ss = 0.0, sc = 0.0;
  int used = 0;
  for (int k = 0; k < n; ++k) {
    const double y = bp.step(v1(std::sin(omega * k * dt)))(0);
    if (k < n / 2) continue;
    ss += y * std::sin(omega * k * dt);
    sc += y * std::cos(omega * k * dt);
    ++used;
  }
  gain = 2.0 * std::hypot(ss, sc) / used;
  phase = std::atan2(sc, ss);
}
}  // namespace

TEST(BandPass, UnitGainAndNoPhaseAtTheCentreAndTheFarModeAttenuated) {
  const double omega = 50.6, dt = 10.0 / 2048, q = 1.5;
  BandPass<1> bp;
  bp.design(omega, q, dt);
  CHECK_FALSE(bp.pass_through());
  double gain = 0.0, phase = 1.0;
  response(bp, omega, dt, gain, phase);
  DOUBLES_EQUAL(1.0, gain, 1e-3);
  DOUBLES_EQUAL(0.0, phase, 1e-3);
  // A mode at omega / 2.6 (the paper model's first, 19.4 against 50.6 rad/s): -21.6 dB in
  // continuous time; the bilinear transform's warping moves it by a few tenths of a dB.
  bp.design(omega, q, dt);
  response(bp, omega / 2.6, dt, gain, phase);
  DOUBLES_EQUAL(-21.6, 20.0 * std::log10(gain), 0.5);
}

TEST(BandPass, NoBandWithoutAFrequencyOrNearNyquistPassesEverything) {
  const double dt = 1e-3, nyquist = 3.14159265358979 / dt;
  for (double omega : {0.0, -5.0, 0.95 * nyquist, std::nan("")}) {
    BandPass<2> bp;
    bp.design(omega, 1.5, dt);
    CHECK_TRUE(bp.pass_through());
    CHECK_TRUE(bp.step(Vec2(0.25, -3.0)) == Vec2(0.25, -3.0));
  }
}

TEST_GROUP(EnergyIndicator){};

namespace {
// A specimen column standing on the ground, f = k x + c dx/dt of the measured displacement x,
// which lags the target by phi / omega. Per cycle at omega, the interface injects
// pi A^2 (k sin phi + c omega (1 - cos phi)) and the column's damping takes pi c omega A^2 out:
// their ratio is k sin(phi) / (c omega) + 1 - cos(phi).
struct Column {
  double k = 1000.0, c = 3.0, omega = 50.0, dt = 1e-3;
  double ratio(double phi) const { return k * std::sin(phi) / (c * omega) + 1.0 - std::cos(phi); }
  double phase_for(double r) const {  // the lag that gives ratio r (bisection; ratio rises with phi here)
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 60; ++i) (ratio(0.5 * (lo + hi)) < r ? lo : hi) = 0.5 * (lo + hi);
    return 0.5 * (lo + hi);
  }
  // Runs `seconds`; an optional second component at omega2 with its own lag and amplitude.
  // Returns the first tick that tripped, or -1.
  long run(EnergyIndicator<1, 1>& e, double seconds, double amplitude, double phi, double amplitude2 = 0.0,
           double omega2 = 0.0, double phi2 = 0.0) const {
    e.reset();
    const long n = std::lround(seconds / dt);
    for (long i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) * dt;
      const double x = amplitude * std::sin(omega * t) + amplitude2 * std::sin(omega2 * t);
      const double v = amplitude * omega * std::cos(omega * t) + amplitude2 * omega2 * std::cos(omega2 * t);
      const double target = amplitude * std::sin(omega * t + phi) + amplitude2 * std::sin(omega2 * t + phi2);
      if (e.update(v1(x), v1(k * x + c * v), v1(target), v1(0.0))) return i;
    }
    return -1;
  }
  EnergyIndicator<1, 1> indicator(const EnergyIndicatorConfig& cfg) const {
    EnergyIndicator<1, 1> e;
    e.configure(cfg, dt, Vec1::Zero(), v1(1.0), v1(k), v1(c));
    return e;
  }
};
}  // namespace

TEST(EnergyIndicator, TheWindowRatioIsTheInjectionOverTheDampingOfTheCriticalBand) {
  const Column col;
  const EnergyIndicatorConfig cfg;  // 0.5 s windows, ratio 1, 3 windows
  EnergyIndicator<1, 1> e = col.indicator(cfg);
  CHECK_TRUE(e.tune(col.omega));
  CHECK_TRUE(e.band_limited());
  for (double r : {0.5, 0.95, 1.05, 2.0}) {
    const double phi = col.phase_for(r);
    col.run(e, 1.0, 1e-3, phi);  // two windows: the second is past the filter's transient
    DOUBLES_EQUAL(r, e.last_window_ratio(), 0.01 * r);
  }
}

TEST(EnergyIndicator, TripsAfterTheConfirmWindowsAboveOneAndNeverBelow) {
  const Column col;
  const EnergyIndicatorConfig cfg;
  EnergyIndicator<1, 1> e = col.indicator(cfg);
  e.tune(col.omega);
  // Damping wins by 5 %: never, over a minute.
  LONGS_EQUAL(-1, col.run(e, 60.0, 1e-3, col.phase_for(0.95)));
  CHECK_FALSE(e.tripped());
  // Injection wins by 5 %: at the end of the third window (the first is bad already).
  const long tick = col.run(e, 60.0, 1e-3, col.phase_for(1.05));
  LONGS_EQUAL(3 * std::lround(cfg.window_s / col.dt) - 1, tick);
  CHECK_TRUE(e.tripped());
  CHECK_TRUE(e.update(v1(0.0), v1(0.0), v1(0.0), v1(0.0)));  // latched until reset
  e.reset();
  CHECK_FALSE(e.tripped());
}

TEST(EnergyIndicator, BelowTheFloorNothingCounts) {
  const Column col;
  EnergyIndicatorConfig cfg;
  EnergyIndicator<1, 1> e = col.indicator(cfg);
  e.tune(col.omega);
  // At ratio 2 the net gain per window is pi c omega A^2 x (omega window / 2 pi) cycles: 1.9e-9 J
  // at 1 um, just above the 1e-9 J floor; at 1 nm a millionth of that.
  CHECK_TRUE(col.run(e, 10.0, 1e-6, col.phase_for(2.0)) >= 0);
  LONGS_EQUAL(-1, col.run(e, 10.0, 1e-9, col.phase_for(2.0)));
}

TEST(EnergyIndicator, TheBandHidesAnotherModeThatTheWholeSpectrumWouldTripOn) {
  // At omega the damping wins (ratio 0.9); a 3 times larger motion at omega / 2.6 gains energy
  // (lag for ratio 3 there). Over the whole spectrum the pair injects about twice what it
  // dissipates; in the band the second comes through at -21.6 dB and the ratio is 0.92.
  Column col;
  const EnergyIndicatorConfig cfg;
  const double phi = col.phase_for(0.9);
  Column low = col;
  low.omega = col.omega / 2.6;
  const double phi_low = low.phase_for(3.0);
  EnergyIndicator<1, 1> e = col.indicator(cfg);
  e.tune(col.omega);
  LONGS_EQUAL(-1, col.run(e, 30.0, 1e-4, phi, 3e-4, low.omega, phi_low));
  EnergyIndicator<1, 1> whole = col.indicator(cfg);  // untuned: the whole spectrum
  CHECK_FALSE(whole.band_limited());
  CHECK_TRUE(col.run(whole, 30.0, 1e-4, phi, 3e-4, low.omega, phi_low) >= 0);
}

TEST(EnergyIndicator, SettingsAreChecked) {
  CHECK_TRUE(check(EnergyIndicatorConfig{}) == nullptr);
  EnergyIndicatorConfig c;
  c.band_q = 0.0;
  STRCMP_EQUAL("energy.band_q must be finite and > 0", check(c));
  c = {};
  c.ratio_limit = std::nan("");
  STRCMP_EQUAL("energy.ratio_limit must be finite and > 0", check(c));
  c = {};
  c.floor_J = -1.0;
  STRCMP_EQUAL("energy.floor_J must be finite and >= 0", check(c));
  c = {};
  c.confirm_windows = 0;
  STRCMP_EQUAL("energy.confirm_windows must be >= 1", check(c));
}

TEST_GROUP(Preconditions){};

namespace {
int violations = 0;
const char* last_condition = nullptr;
void count_violation(const char*, int, const char* condition) {
  ++violations;
  last_condition = condition;
}
}  // namespace

TEST(Preconditions, ABrokenPreconditionReachesTheInstalledHandlerWithItsText) {
  const PreconditionHandler before = set_precondition_handler(count_violation);
  violations = 0;
  const int r = 1;
  CHECK_TRUE(RTHS_EXPECT(r == 1));
  LONGS_EQUAL(0, violations);
  CHECK_FALSE(RTHS_EXPECT(r == 2));
  LONGS_EQUAL(1, violations);
  STRCMP_EQUAL("r == 2", last_condition);
  set_precondition_handler(before);
}
