// The actuator model shared by rig-mode emulation and rths-actuator: delay, ramp, jitter and the
// first- and third-order dynamics against closed forms.

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "servo_actuator.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::sim;

namespace {
constexpr double kDt = 1.0 / 2048;

// Unit step commanded at t = 0 (reached at dt, delayed by the model's delay); returns u(t_end).
double step_response(const ActuatorModel& m, double t_end) {
  ServoActuator a(1, kDt, m);
  a.command(0.0, Eigen::VectorXd::Constant(1, 1.0));
  const double h = kDt / 16;
  double t = 0.0;
  for (; t + h / 2 < t_end; t += h) a.advance(t, h);
  Eigen::VectorXd u, du;
  a.position(t, u, du);
  return u(0);
}
}  // namespace

TEST_GROUP(ServoActuator){};

TEST(ServoActuator, PureDelayShiftsTheCommandTrajectory) {
  ActuatorModel m;
  m.delay_s = 0.002;
  ServoActuator a(1, kDt, m);
  for (int k = 0; k < 40; ++k) a.command(k * kDt, Eigen::VectorXd::Constant(1, 0.001 * k));
  Eigen::VectorXd r, dr;
  // P(t) = 0.001 (t/dt - 1) for t >= dt; r(t) = P(t - 2 ms).
  a.reference(0.010, r, dr);
  DOUBLES_EQUAL(0.001 * ((0.010 - 0.002) / kDt - 1.0), r(0), 1e-12);
  DOUBLES_EQUAL(0.001 / kDt, dr(0), 1e-9);
  a.reference(0.001, r, dr);  // before the first breakpoint is due: at rest
  DOUBLES_EQUAL(0.0, r(0), 0.0);
}

TEST(ServoActuator, FirstOrderStepReachesOneMinusOneOverEAfterTheTimeConstant) {
  ActuatorModel m;
  m.dynamics = ActuatorDynamics::first_order;
  m.time_constant_s = 0.01;
  // The reference ramps from 0 to 1 over [0, dt]; after that, u = 1 - e^{-(t - dt/2)/T} to O(dt^2).
  const double u = step_response(m, kDt + 0.01);
  DOUBLES_EQUAL(1.0 - std::exp(-(0.01 + kDt / 2) / 0.01), u, 2e-3);
}

TEST(ServoActuator, ThirdOrderHasUnitStaticGainAndTheDampedOvershoot) {
  ActuatorModel m;
  m.dynamics = ActuatorDynamics::third_order;
  m.time_constant_s = 0.001;
  m.natural_frequency_hz = 30.0;
  m.damping_ratio = 0.3;
  DOUBLES_EQUAL(1.0, step_response(m, 1.0), 1e-6);
  // The second-order part overshoots by about exp(-pi zeta / sqrt(1 - zeta^2)) = 37 % (the valve
  // lag and the 0.5 ms ramp reduce it a little); the peak time is near pi / wd = 17.5 ms.
  double peak = 0.0;
  for (double t = 0.005; t < 0.04; t += 0.0005) peak = std::max(peak, step_response(m, t));
  CHECK_TRUE(peak > 1.30 && peak < 1.38);
}

TEST(ServoActuator, DelayRampAndJitter) {
  ActuatorModel m;
  m.delay_s = 0.002;
  m.ramp_start_s = 1.0;
  m.ramp_end_s = 3.0;
  m.ramp_end_delay_s = 0.006;
  ServoActuator a(1, kDt, m);
  DOUBLES_EQUAL(0.002, a.delay_at(0.5), 0.0);
  DOUBLES_EQUAL(0.004, a.delay_at(2.0), 1e-15);
  DOUBLES_EQUAL(0.006, a.delay_at(10.0), 0.0);
  a.start_ramp_at(5.0);  // run time 0 is node time 5 s
  DOUBLES_EQUAL(0.004, a.delay_at(7.0), 1e-15);

  ActuatorModel j;
  j.jitter_s = 0.0005;
  ServoActuator b(1, kDt, j);
  for (int k = 0; k < 2000; ++k) b.command(k * kDt, Eigen::VectorXd::Constant(1, std::sin(0.01 * k)));
  // Late breakpoints: the mean extra delay is E|N(0, s)| = s sqrt(2 / pi) = 0.40 ms. Measured as
  // the lag that best aligns the jittered reference with the ideal trajectory sin(0.01 (t/dt - 1)).
  auto misfit = [&](double lag) {
    double e = 0.0;
    Eigen::VectorXd r, dr;
    for (double t = 0.1; t < 0.9; t += 1e-4) {
      b.reference(t, r, dr);
      const double ideal = std::sin(0.01 * ((t - lag) / kDt - 1.0));
      e += (r(0) - ideal) * (r(0) - ideal);
    }
    return e;
  };
  double best = 0.0;
  for (double lag = 0.0; lag < 0.002; lag += 1e-5)
    if (misfit(lag) < misfit(best)) best = lag;
  DOUBLES_EQUAL(0.0005 * std::sqrt(2.0 / M_PI), best, 1.2e-4);
  b.forget_before(0.9);
  CHECK_TRUE(b.breakpoints() < 200);
}

TEST(ServoActuator, ValidateNamesTheBadField) {
  ActuatorModel m;
  m.delay_s = -1;
  CHECK_TRUE(validate(m).find("delay_s") != std::string::npos);
  m = ActuatorModel{};
  m.dynamics = ActuatorDynamics::third_order;
  m.time_constant_s = 0.001;
  CHECK_TRUE(validate(m).find("natural_frequency_hz") != std::string::npos);
  m = ActuatorModel{};
  m.ramp_start_s = 0, m.ramp_end_s = 0.001, m.ramp_end_delay_s = 0.01;
  CHECK_TRUE(validate(m).find("ramp") != std::string::npos);
  CHECK_TRUE(validate(ActuatorModel{}).empty());
}
