// The controller's monitors, each on its own with synthetic signals (controller.hpp wires them):
// the command envelope, the ramp home, the instability detector, the frozen-sensor monitor, the
// delay interlock, and the precondition hook.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "rths/control/command_envelope.hpp"
#include "rths/control/delay_interlock.hpp"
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
