// Every state-machine transition and every protection of the controller, and the proof that a
// whole test (arm, run, trip or finish, ramp, reset) uses no heap after configure().

#include <limits>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <array>
#include <vector>

#include "allocation_counter.hpp"
#include "limit_command.hpp"
#include "model_file.hpp"
#include "rths/control/controller.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::control;

namespace {

constexpr double kDt = 1.0 / 2048;
using Ctl = Controller<1, 1, double>;

std::vector<rths::model::Story> paper_2dof() {
  const double k = std::pow(2.0 * M_PI * 5.0, 2.0), c = 2.0 * 0.044 * std::sqrt(k);
  using rths::model::Substructure;
  return {{1.0, k, c, Substructure::numerical, Substructure::numerical},
          {1.0, k, c, Substructure::physical, Substructure::physical}};
}

rths::limit::LimitArtifact paper_limit(double margin = 0.0005) {
  rths::analysis::FrameModel m;
  m.stories = paper_2dof();
  m.integration.dt_s = kDt;
  return rths::analysis::build_limit(m, kDt, margin, 1).artifact;
}

// The specimen of the paper's upper story (1 kg on its story spring and damper) on an actuator
// that reaches each command `delay_ticks` ticks late; semi-implicit sub-steps.
struct Plant {
  int delay_ticks = 0;
  double m = 1.0, k = std::pow(2.0 * M_PI * 5.0, 2.0), c = 2.0 * 0.044 * std::sqrt(std::pow(2.0 * M_PI * 5.0, 2.0));
  std::array<double, 64> ring{};  // commands, a fixed ring: the plant must not allocate either
  long sent = 0;
  double base = 0.0, x = 0.0, v = 0.0;
  TickInput<1> feedback(double ag) {
    TickInput<1> in;
    in.measured_displacement_m(0) = base;
    in.measured_force_N(0) = k * (x - base) + c * v;  // specimen drift rate ~ v relative (base slow)
    in.ground_accel_mps2 = ag;
    return in;
  }
  void apply(double command, double ag) {
    ring[static_cast<std::size_t>(sent % 64)] = command;
    const long age = std::min<long>(delay_ticks, sent);
    const double target = ring[static_cast<std::size_t>((sent - age) % 64)];
    ++sent;
    const int sub = 16;
    const double h = kDt / sub, b0 = base;
    for (int i = 1; i <= sub; ++i) {
      const double b = b0 + (target - b0) * i / sub, bd = (target - b0) / kDt;
      const double a = (-k * (x - b) - c * (v - bd)) / m - ag;
      v += h * a;
      x += h * v;
    }
    base = target;
  }
};

struct Fixture {
  std::vector<rths::model::Story> stories = paper_2dof();
  Ctl ctl;
  ControllerConfig cfg;
  rths::limit::LimitArtifact limit = paper_limit();
  Plant plant;

  void configure() { CHECK_TRUE(ctl.configure(stories.data(), stories.size(), kDt, 4.0, cfg) == ConfigureStatus::ok); }
  void arm_and_start() {
    configure();
    CHECK_TRUE(ctl.arm(&limit) == ArmStatus::ok);
    CHECK_TRUE(ctl.start());
  }
  // n ticks of 2 Hz ground shaking; returns the last output.
  TickOutput<1> run(int n, double amp = 1.0) {
    TickOutput<1> out;
    for (int i = 0; i < n; ++i) {
      const double ag = amp * std::sin(2 * M_PI * 2.0 * ctl.time_s());
      out = ctl.tick(plant.feedback(ag));
      plant.apply(out.command_m(0), ag);
    }
    return out;
  }
};

}  // namespace

TEST_GROUP(ControllerStates) {
  Fixture* f = nullptr;
  void setup() override { f = new Fixture; }
  void teardown() override { delete f; }
};

TEST(ControllerStates, IdleArmedRunningCompletedIdle) {
  f->configure();
  CHECK_TRUE(f->ctl.state() == State::idle);
  CHECK_TRUE(f->ctl.arm(&f->limit) == ArmStatus::ok);
  CHECK_TRUE(f->ctl.state() == State::armed);
  CHECK_TRUE(f->ctl.start());
  CHECK_TRUE(f->ctl.state() == State::running);
  f->run(2048);
  CHECK_TRUE(f->ctl.state() == State::running);
  CHECK_TRUE(f->ctl.finish());
  CHECK_TRUE(f->ctl.state() == State::completed);
  CHECK_FALSE(f->ctl.reset());  // the ramp is not finished
  f->run(static_cast<int>(f->cfg.ramp_time_s / kDt) + 2);
  CHECK_TRUE(f->ctl.reset());
  CHECK_TRUE(f->ctl.state() == State::idle);
  LONGS_EQUAL(TripReason::none == f->ctl.trip_reason(), true);
}

TEST(ControllerStates, RefusedTransitionsChangeNothing) {
  f->configure();
  const auto t0 = f->ctl.transitions();
  CHECK_FALSE(f->ctl.start());   // IDLE -> RUNNING is not a path
  CHECK_FALSE(f->ctl.finish());
  CHECK_FALSE(f->ctl.stop());
  CHECK_FALSE(f->ctl.reset());
  CHECK_TRUE(f->ctl.arm(nullptr) == ArmStatus::limit_required);  // interlock on needs a limit
  LONGS_EQUAL(t0, f->ctl.transitions());
  CHECK_TRUE(f->ctl.state() == State::idle);
  CHECK_TRUE(f->ctl.arm(&f->limit) == ArmStatus::ok);
  CHECK_TRUE(f->ctl.arm(&f->limit) == ArmStatus::not_idle);
  CHECK_FALSE(f->ctl.finish());  // ARMED -> COMPLETED is not a path
  CHECK_TRUE(f->ctl.start());
  CHECK_TRUE(f->ctl.configure(f->stories.data(), f->stories.size(), kDt, 4.0, f->cfg) == ConfigureStatus::running);
  CHECK_FALSE(f->ctl.reset());
  CHECK_TRUE(f->ctl.state() == State::running);
}

TEST(ControllerStates, ArmRefusesABadArtifactWithTheReason) {
  f->configure();
  rths::limit::LimitArtifact bad = f->limit;
  bad.tau_cr_s *= 1.01;  // edited after sealing
  CHECK_TRUE(f->ctl.arm(&bad) == ArmStatus::artifact_rejected);
  CHECK_TRUE(f->ctl.last_arm_check() == rths::limit::ArmCheck::integrity_mismatch);
  // A limit for another model: hash mismatch.
  std::vector<rths::model::Story> other = f->stories;
  other[0].mass_kg = 2.0;
  Ctl c2;
  CHECK_TRUE(c2.configure(other.data(), other.size(), kDt, 4.0, f->cfg) == ConfigureStatus::ok);
  CHECK_TRUE(c2.arm(&f->limit) == ArmStatus::artifact_rejected);
  CHECK_TRUE(c2.last_arm_check() == rths::limit::ArmCheck::model_hash_mismatch);
  // Another time step: dt mismatch.
  Ctl c3;
  CHECK_TRUE(c3.configure(f->stories.data(), f->stories.size(), 2 * kDt, 4.0, f->cfg) == ConfigureStatus::ok);
  CHECK_TRUE(c3.arm(&f->limit) == ArmStatus::artifact_rejected);
  CHECK_TRUE(c3.last_arm_check() == rths::limit::ArmCheck::dt_mismatch);
  CHECK_TRUE(f->ctl.state() == State::idle);
}

// Format 3: the limit certifies one loop. A compensated controller, one that declares actuator
// dynamics, and one whose estimators could never reach the trip edge all refuse the plain limit.
TEST(ControllerStates, ArmRefusesALimitOfAnotherLoopOrOneItsEstimatorsCannotReach) {
  const auto arm_with = [&](auto change) {
    ControllerConfig cfg;
    change(cfg);
    Ctl c;
    CHECK_TRUE(c.configure(f->stories.data(), f->stories.size(), kDt, 4.0, cfg) == ConfigureStatus::ok);
    const ArmStatus s = c.arm(&f->limit);
    CHECK_TRUE(c.state() == State::idle || s == ArmStatus::ok);
    return s == ArmStatus::artifact_rejected ? static_cast<int>(c.last_arm_check()) + 100 : static_cast<int>(s);
  };
  const auto rejected = [](rths::limit::ArmCheck r) { return static_cast<int>(r) + 100; };
  LONGS_EQUAL(static_cast<int>(ArmStatus::ok), arm_with([](ControllerConfig&) {}));
  LONGS_EQUAL(rejected(rths::limit::ArmCheck::compensation_mismatch), arm_with([](ControllerConfig& c) {
                c.compensation = CompensationMode::polynomial;
                c.polynomial_order = 3;
                c.compensated_delay_s = 0.008;
              }));
  LONGS_EQUAL(rejected(rths::limit::ArmCheck::compensation_mismatch),
              arm_with([](ControllerConfig& c) { c.compensation = CompensationMode::adaptive; }));
  LONGS_EQUAL(rejected(rths::limit::ArmCheck::actuator_mismatch), arm_with([](ControllerConfig& c) {
                c.actuator = {rths::model::ActuatorDynamics::first_order, 0.005, 0.0, 0.7};
              }));
  // The plain limit trips at 5.7 ms: an estimator that stops at 5 ms could never get there.
  LONGS_EQUAL(static_cast<int>(ArmStatus::estimator_short),
              arm_with([](ControllerConfig& c) { c.actuator_estimator.tau_max_s = 0.005; }));
  LONGS_EQUAL(static_cast<int>(ArmStatus::estimator_short),
              arm_with([](ControllerConfig& c) { c.residual_estimator.tau_max_s = 0.005; }));
  LONGS_EQUAL(static_cast<int>(ArmStatus::ok), arm_with([](ControllerConfig& c) { c.actuator_estimator.tau_max_s = 0.006; }));
}

// Armed with the poly:1 loop's limit (stable 1.70-13.58 ms, nominal 8 ms), the actuator delay
// estimate starts from the nominal delay plus the declared lag, so that the interval's lower edge
// does not see it at 0 before the motion lets it converge; armed without a limit, from the setting.
TEST(ControllerStates, ArmedWithALimitTheActuatorEstimateStartsAtItsNominalDelayPlusTheLag) {
  rths::analysis::FrameModel m;
  m.stories = f->stories;
  m.integration.dt_s = kDt;
  rths::analysis::RigLoop loop;
  loop.rates.tick_s = kDt;
  loop.compensation = {CompensationMode::polynomial, 1, 0.008};
  loop.actuator = {rths::model::ActuatorDynamics::first_order, 0.002, 0.0, 0.7};
  const rths::limit::LimitArtifact lim = rths::analysis::build_rig_loop_limit(m, loop, 0.008, 0.001, 0.03).artifact;
  f->cfg.compensation = CompensationMode::polynomial;
  f->cfg.polynomial_order = 1;
  f->cfg.compensated_delay_s = 0.008;
  f->cfg.actuator = loop.actuator;
  f->cfg.actuator_estimator.initial_s = 0.001;
  f->configure();
  CHECK_TRUE(f->ctl.arm(&lim) == ArmStatus::ok);
  CHECK_TRUE(f->ctl.start());
  DOUBLES_EQUAL(0.010, f->ctl.actuator_delay_s(0), 1e-15);
  CHECK_TRUE(f->ctl.stop());
  for (int k = 0; k < 4096 && !f->ctl.ramp_done(); ++k) f->ctl.tick(f->plant.feedback(0.0));
  CHECK_TRUE(f->ctl.reset());
  // Without the interlock and a limit: the configured start.
  f->cfg.interlock = false;
  f->configure();
  CHECK_TRUE(f->ctl.arm(nullptr) == ArmStatus::ok);
  CHECK_TRUE(f->ctl.start());
  DOUBLES_EQUAL(0.001, f->ctl.actuator_delay_s(0), 1e-15);
}

TEST(ControllerStates, IdleAndArmedHoldTheSafePosition) {
  f->cfg.safe_position_m = 0.002;
  f->configure();
  CHECK_TRUE(f->ctl.tick(f->plant.feedback(0.3)).command_m(0) == 0.002);
  CHECK_TRUE(f->ctl.arm(&f->limit) == ArmStatus::ok);
  CHECK_TRUE(f->ctl.tick(f->plant.feedback(0.3)).command_m(0) == 0.002);
  DOUBLES_EQUAL(0.0, f->ctl.time_s(), 0.0);  // nothing integrated
}

namespace {

void expect_trip(Fixture& f, TripReason reason) {
  CHECK_TRUE(f.ctl.state() == State::tripped);
  STRCMP_EQUAL(to_string(reason), to_string(f.ctl.trip_reason()));
}

// After a trip the command ramps to the safe position inside the envelope: on every tick, from the
// last two commands sent before it on, |step| <= v_max dt and |second difference| <= a_max dt^2;
// it takes at least ramp_time_s, ends at the safe position and stays there.
void expect_smooth_ramp(Fixture& f, double before_last, double last) {
  const CommandEnvelopeConfig& env = f.cfg.envelope;
  const double max_step = env.velocity_mps * kDt * (1 + 1e-9) + 1e-15;
  const double max_second = env.acceleration_mps2 * kDt * kDt * (1 + 1e-6) + 1e-15;
  CHECK_TRUE(f.ctl.ramp_duration_s() >= f.cfg.ramp_time_s);
  double c2 = before_last, c1 = last;
  const double t_trip = f.ctl.time_s();
  const int ticks = static_cast<int>(f.ctl.ramp_duration_s() / kDt) + 10;
  for (int i = 0; i < ticks; ++i) {
    const double c = f.ctl.tick(f.plant.feedback(0.0)).command_m(0);
    CHECK_TRUE(std::abs(c - c1) <= max_step);
    CHECK_TRUE(std::abs(c - 2 * c1 + c2) <= max_second);
    c2 = c1;
    c1 = c;
  }
  CHECK_TRUE(f.ctl.ramp_done());
  DOUBLES_EQUAL(f.cfg.safe_position_m, c1, 0.0);
  DOUBLES_EQUAL(t_trip, f.ctl.time_s(), 0.0);  // the integrator stopped
}

}  // namespace

TEST(ControllerStates, StaleFeedbackTrips) {
  f->arm_and_start();
  f->run(1000);
  const TickInput<1> fresh = f->plant.feedback(0.0);
  double before_last = f->ctl.tick(fresh).command_m(0);
  const double held = fresh.measured_displacement_m(0);
  TickInput<1> silent = f->plant.feedback(0.0);
  silent.feedback_fresh = false;
  double last = f->ctl.tick(silent).command_m(0);  // the loop goes on with the last feedback held ...
  for (int i = 1; i < f->cfg.stale_feedback_ticks - 1; ++i) {
    const TickOutput<1> o = f->ctl.tick(silent);
    CHECK_TRUE(o.state == State::running);
    before_last = last;
    last = o.command_m(0);
  }
  // ... until the watchdog fires: the trip tick is the ramp's first step, from the last command sent
  // (braking at the acceleration limit), whatever the position measured last.
  const double v0 = (last - before_last) / kDt;
  const TickOutput<1> out = f->ctl.tick(silent);
  CHECK_TRUE(out.state == State::tripped);
  expect_trip(*f, TripReason::stale_feedback);
  CHECK_TRUE(held != last);  // the actuator lags its command: a ramp from `held` would step
  const double a = f->cfg.envelope.acceleration_mps2, T = f->cfg.ramp_time_s;
  const double tb = std::abs(v0) / a;  // braking time; then the half cosine from where it stopped
  const double stop = last + 0.5 * v0 * tb;
  const double expected = kDt < tb ? last + v0 * kDt - std::copysign(0.5 * a * kDt * kDt, v0)
                                   : stop * (1 - 0.5 * (1 - std::cos(M_PI * (kDt - tb) / T)));
  DOUBLES_EQUAL(expected, out.command_m(0), 1e-12);
  expect_smooth_ramp(*f, last, out.command_m(0));
}

TEST(ControllerStates, ConfigureRefusesEveryBadSettingNamesItAndChangesNothing) {
  f->configure();
  const std::uint32_t before = f->ctl.transitions();
  struct Bad {
    const char* named;  // configure_error() contains this
    void (*edit)(ControllerConfig&);
  };
  const std::vector<Bad> bad = {
      {"polynomial_order", [](ControllerConfig& c) { c.polynomial_order = -1; }},
      {"polynomial_order", [](ControllerConfig& c) { c.polynomial_order = 4; }},
      {"ramp_time_s", [](ControllerConfig& c) { c.ramp_time_s = std::numeric_limits<double>::quiet_NaN(); }},
      {"envelope.stroke_m", [](ControllerConfig& c) { c.envelope.stroke_m = 0.0; }},
      {"envelope.velocity_mps", [](ControllerConfig& c) { c.envelope.velocity_mps = 0.0; }},
      {"envelope.acceleration_mps2", [](ControllerConfig& c) { c.envelope.acceleration_mps2 = -1.0; }},
      {"safe_position_m", [](ControllerConfig& c) { c.safe_position_m = 0.2; }},
      {"force_limit_N", [](ControllerConfig& c) { c.force_limit_N = -1.0; }},
      {"stale_feedback_ticks", [](ControllerConfig& c) { c.stale_feedback_ticks = 0; }},
      {"ground_underrun_ticks", [](ControllerConfig& c) { c.ground_underrun_ticks = 0; }},
      {"energy.confirm_windows", [](ControllerConfig& c) { c.energy.confirm_windows = 0; }},
      {"energy.window_s", [](ControllerConfig& c) { c.energy.window_s = 0.0; }},
      {"instability.growth", [](ControllerConfig& c) { c.instability.growth = 0.5; }},
      {"frozen_sensor.window_s", [](ControllerConfig& c) { c.frozen_sensor.window_s = -1.0; }},
      {"delay_confirm_s", [](ControllerConfig& c) { c.delay_confirm_s = -0.1; }},
      {"substeps", [](ControllerConfig& c) { c.substeps = 65; }},
      // 0.2 s at 2048 Hz is 410 samples: more than the 256 the default HistoryCapacity keeps.
      {"HistoryCapacity", [](ControllerConfig& c) { c.residual_estimator.tau_max_s = 0.2; }},
  };
  for (const Bad& b : bad) {
    ControllerConfig c = f->cfg;
    b.edit(c);
    CHECK_TEXT(f->ctl.configure(f->stories.data(), f->stories.size(), kDt, 4.0, c) == ConfigureStatus::bad_config, b.named);
    CHECK_TRUE(f->ctl.configure_error() != nullptr);
    STRCMP_CONTAINS(b.named, f->ctl.configure_error());
  }
  LONGS_EQUAL(before, f->ctl.transitions());
  CHECK_TRUE(f->ctl.state() == State::idle);
}

// A refused command is never sent, and the ramp home never starts from it. Twin controllers get
// the same feedback: B's envelope is wide open, A's limit (velocity, acceleration, then stroke) is
// below what the run commands. Until A trips both send the same commands; at A's trip, B's
// command of that tick is the one A refused. A sends the ramp's first step from its last command
// instead, inside its envelope.
TEST(ControllerStates, ARefusedCommandIsNeverSentNorTheStartOfTheRamp) {
  struct Tight {
    TripReason reason;
    void (*tighten)(CommandEnvelopeConfig&);
  };
  const Tight cases[] = {
      {TripReason::velocity_limit, [](CommandEnvelopeConfig& e) { e.velocity_mps = 0.004; }},
      {TripReason::acceleration_limit, [](CommandEnvelopeConfig& e) { e.acceleration_mps2 = 0.04; }},
      {TripReason::stroke_limit, [](CommandEnvelopeConfig& e) { e.stroke_m = 0.0004; }},
  };
  for (const Tight& t : cases) {
    Fixture a, b;
    t.tighten(a.cfg.envelope);
    b.cfg.envelope = {1.0, 1e9, 1e9};
    a.arm_and_start();
    b.arm_and_start();
    double sent1 = 0.0, sent2 = 0.0;  // A's last two commands
    bool tripped = false;
    for (int k = 0; k < 20000 && !tripped; ++k) {
      const double ag = std::sin(2 * M_PI * 2.0 * b.ctl.time_s());
      const TickInput<1> in = b.plant.feedback(ag);
      const double ca = a.ctl.tick(in).command_m(0), cb = b.ctl.tick(in).command_m(0);
      b.plant.apply(cb, ag);
      if (a.ctl.state() != State::tripped) {
        CHECK_TRUE(ca == cb);
      } else {
        tripped = true;
        expect_trip(a, t.reason);
        LONGS_EQUAL(0, a.ctl.trip_actuator());
        // B's command broke A's limit against what A had sent ...
        const CommandEnvelopeConfig& e = a.cfg.envelope;
        CHECK_TRUE(std::abs(cb) > e.stroke_m || std::abs(cb - sent1) > e.velocity_mps * kDt ||
                   std::abs(cb - 2 * sent1 + sent2) > e.acceleration_mps2 * kDt * kDt);
        // ... A did not send it: its first ramp step continues from its last command.
        CHECK_TRUE(ca != cb);
        CHECK_TRUE(std::abs(ca - sent1) <= e.velocity_mps * kDt * (1 + 1e-9));
        CHECK_TRUE(std::abs(ca - 2 * sent1 + sent2) <= e.acceleration_mps2 * kDt * kDt * (1 + 1e-6));
        DOUBLES_EQUAL(ca, a.ctl.envelope().last_sent()(0), 0.0);
        expect_smooth_ramp(a, sent1, ca);
      }
      sent2 = sent1;
      sent1 = ca;
    }
    CHECK_TRUE(tripped);
  }
}

TEST(ControllerStates, GroundUnderrunsTripAfterTheConfiguredCount) {
  f->arm_and_start();
  f->run(100);
  for (int i = 0; i < f->cfg.ground_underrun_ticks - 1; ++i) {
    TickInput<1> in = f->plant.feedback(0.0);
    in.ground_fresh = false;
    f->plant.apply(f->ctl.tick(in).command_m(0), 0.0);
  }
  CHECK_TRUE(f->ctl.state() == State::running);
  f->run(1);  // a fresh sample clears the count
  for (int i = 0; i < f->cfg.ground_underrun_ticks; ++i) {
    TickInput<1> in = f->plant.feedback(0.0);
    in.ground_fresh = false;
    f->plant.apply(f->ctl.tick(in).command_m(0), 0.0);
  }
  CHECK_TRUE(f->ctl.state() == State::tripped);
  CHECK_TRUE(f->ctl.trip_reason() == TripReason::ground_motion_underrun);
}

TEST(ControllerStates, NotFiniteForceTrips) {
  f->arm_and_start();
  f->run(100);
  TickInput<1> in = f->plant.feedback(0.0);
  in.measured_force_N(0) = std::numeric_limits<double>::quiet_NaN();
  f->ctl.tick(in);
  expect_trip(*f, TripReason::not_finite);
}

TEST(ControllerStates, ForceAndStrokeLimitsTrip) {
  f->arm_and_start();
  TickInput<1> in = f->plant.feedback(0.0);
  in.measured_force_N(0) = 2 * f->cfg.force_limit_N;
  f->ctl.tick(in);
  expect_trip(*f, TripReason::force_limit);

  Fixture g;
  g.arm_and_start();
  TickInput<1> s = g.plant.feedback(0.0);
  s.measured_displacement_m(0) = -1.5 * g.cfg.envelope.stroke_m;
  g.ctl.tick(s);
  expect_trip(g, TripReason::stroke_limit);
}

TEST(ControllerStates, DeadlineOverrunTrips) {
  f->cfg.deadline_s = 0.0002;
  f->arm_and_start();
  TickInput<1> in = f->plant.feedback(0.0);
  in.last_tick_duration_s = 0.0001;
  CHECK_TRUE(f->ctl.tick(in).state == State::running);
  in.last_tick_duration_s = 0.0003;
  f->ctl.tick(in);
  expect_trip(*f, TripReason::deadline_overrun);
}

TEST(ControllerStates, OperatorStopTripsAndResets) {
  f->arm_and_start();
  f->run(2999);
  const double before_last = f->ctl.envelope().last_sent()(0);
  const double c = f->run(1).command_m(0);
  CHECK_TRUE(f->ctl.stop());
  expect_trip(*f, TripReason::operator_stop);
  expect_smooth_ramp(*f, before_last, c);
  CHECK_TRUE(f->ctl.reset());
  CHECK_TRUE(f->ctl.state() == State::idle);
}

TEST(ControllerStates, DelayAboveTheLimitTripsAndBelowDoesNot) {
  // tau_cr (discrete, dt = 1/2048) = 6.22 ms, margin 0.5 ms: threshold 5.72 ms.
  f->plant.delay_ticks = 6;  // 2.9 ms: well below the threshold
  f->arm_and_start();
  f->run(4 * 2048, 0.5);
  CHECK_TRUE(f->ctl.state() == State::running);
  DOUBLES_EQUAL(6 * kDt, f->ctl.residual_delay_s(), 0.3e-3);

  Fixture g;
  g.plant.delay_ticks = 14;  // 6.8 ms: above tau_cr
  g.arm_and_start();
  g.run(4 * 2048, 0.5);
  expect_trip(g, TripReason::delay_limit);
  CHECK_TRUE(g.ctl.trip_time_s() < 1.0);
}

TEST(ControllerStates, InterlockOffArmsWithoutALimitAndDoesNotTripOnDelay) {
  f->cfg.interlock = false;
  f->plant.delay_ticks = 10;  // 4.9 ms: stable, but over a 4 ms "limit" if one were enforced
  f->configure();
  CHECK_TRUE(f->ctl.arm(nullptr) == ArmStatus::ok);
  CHECK_TRUE(f->ctl.start());
  f->run(2 * 2048, 0.5);
  CHECK_TRUE(f->ctl.state() == State::running);
}

TEST_GROUP(AllocationFree){};

TEST(AllocationFree, TheCounterSeesAllocations) {
  rths::test::start_counting_allocations();
  std::vector<int>* v = new std::vector<int>(100);
  const std::size_t n = rths::test::stop_counting_allocations();
  delete v;
  CHECK_TRUE(n >= 2);  // the vector object and its buffer: the hook works
}

TEST(AllocationFree, AWholeTestUsesNoHeapAfterConfigure) {
  Fixture* fx = new Fixture;
  fx->plant.delay_ticks = 14;
  fx->configure();
  rths::test::start_counting_allocations();
  const bool armed = fx->ctl.arm(&fx->limit) == ArmStatus::ok;
  const bool started = fx->ctl.start();
  TickOutput<1> out;
  double ag = 0.0;
  for (int i = 0; i < 3 * 2048; ++i) {  // runs into the delay trip, ramps, and holds
    ag = 0.5 * std::sin(2 * M_PI * 2.0 * i * kDt);
    out = fx->ctl.tick(fx->plant.feedback(ag));
    fx->plant.apply(out.command_m(0), ag);
  }
  const bool reset = fx->ctl.reset();
  const std::size_t n = rths::test::stop_counting_allocations();
  CHECK_TRUE(armed && started && reset);
  CHECK_TRUE(fx->ctl.state() == State::idle);
  LONGS_EQUAL(0, n);
  delete fx;
}
