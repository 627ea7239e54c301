// The firmware controller core: Gui-lambda integration, compensation, delay estimation and the
// state machine.

#include <limits>
#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <vector>

#include "critical_delay.hpp"
#include "frame_matrices.hpp"
#include "loop_model.hpp"
#include "rths/control/controller.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::control;

namespace {

std::vector<rths::model::Story> paper_2dof() {
  const double k = std::pow(2.0 * M_PI * 5.0, 2.0), c = 2.0 * 0.044 * std::sqrt(k);
  using rths::model::Substructure;
  return {{1.0, k, c, Substructure::numerical, Substructure::numerical},
          {1.0, k, c, Substructure::physical, Substructure::physical}};
}

}  // namespace

TEST_GROUP(GuiLambda){};

// An SDOF (no interface force) released from x0, against two closed forms:
//  - the recursion's own: d_n = c z^n + conj(c z^n) with z the discrete pole of the analysis
//    tool's Gui-lambda model, c fitted to d_0 and d_1: equal to rounding;
//  - the continuous free vibration: CR's displacement update is exact only to O(dt^2) in its first
//    step, which leaves a phase offset of about w dt / 2, plus the (w dt)^2 / 12 period error.
TEST(GuiLambda, SdofFreeVibrationMatchesClosedForms) {
  const double m = 2.0, w = 2 * M_PI * 3.0, zeta = 0.03, k = m * w * w, c = 2 * zeta * m * w, dt = 1.0 / 2048;
  SubstructureParams<1, 1> p;
  p.mass(0, 0) = m;
  p.stiffness(0, 0) = p.alpha_stiffness(0, 0) = k;
  p.damping(0, 0) = p.alpha_damping(0, 0) = c;
  p.dt_s = dt;
  GuiLambdaSubstructure<1, 1, double> s;
  LONGS_EQUAL(static_cast<int>(ConfigureResult::ok), static_cast<int>(s.configure(p)));
  const double x0 = 0.01;
  const Eigen::Matrix<double, 1, 1> zero(0.0);
  s.set_state(Eigen::Matrix<double, 1, 1>(x0), zero, 0.0, zero);

  // The discrete pole from the analysis model of the same SDOF (no physical part).
  rths::analysis::FrameMatrices f;
  f.M = f.C1 = f.K1 = Eigen::MatrixXd::Zero(1, 1);
  f.M(0, 0) = m, f.C1(0, 0) = c, f.K1(0, 0) = k;
  f.C = f.C1, f.K = f.K1;
  f.C2 = f.K2 = Eigen::MatrixXd::Zero(1, 1);
  f.U = Eigen::MatrixXd::Zero(1, 1), f.Kr = f.Cr = Eigen::MatrixXd::Zero(1, 1);
  const std::complex<double> z = rths::analysis::inherent_mode_poles(rths::analysis::discrete_loop(f, dt, 4.0)).at(0);

  std::vector<double> d{x0};
  const int steps = 2048;
  for (int n = 1; n <= steps; ++n) {
    s.predict();
    s.correct(0.0, zero);
    d.push_back(s.displacement()(0));
  }
  // d_n = 2 Re(c z^n): c from d_0 = 2 Re c, d_1 = 2 Re(c z).
  const double a = d[0] / 2.0;                                  // Re c
  const double b = (a * z.real() - d[1] / 2.0) / z.imag();      // Im c, from Re(c z) = a Re z - b Im z
  const std::complex<double> cc(a, b);
  double worst_discrete = 0.0, worst_continuous = 0.0;
  const double wd = w * std::sqrt(1 - zeta * zeta);
  for (int n = 0; n <= steps; ++n) {
    const double t = n * dt;
    worst_discrete = std::max(worst_discrete, std::abs(d[static_cast<std::size_t>(n)] - 2.0 * (cc * std::pow(z, n)).real()));
    const double exact = x0 * std::exp(-zeta * w * t) * (std::cos(wd * t) + zeta * w / wd * std::sin(wd * t));
    worst_continuous = std::max(worst_continuous, std::abs(d[static_cast<std::size_t>(n)] - exact));
  }
  CHECK_TRUE(worst_discrete < 1e-10 * x0);  // rounding over 2048 steps
  const double bound = x0 * (w * dt / 2.0 + std::pow(w * dt, 2) / 12.0 * w * steps * dt) * 1.2;
  CHECK_TRUE(worst_continuous < bound);
  CHECK_TRUE(worst_continuous > 0.5 * x0 * w * dt / 2.0);  // the offset is really there: the check can fail
}

TEST(GuiLambda, FreeDecayRateEqualsTheDiscretePoleOfTheAnalysisModel) {
  // Whole paper frame as a numerical 2-DOF (no delay): the response envelope decays at the
  // spectral radius of the analysis tool's undelayed discrete loop.
  const auto st = paper_2dof();
  const double dt = 10.0 / 2048;
  const rths::analysis::FrameMatrices f = rths::analysis::assemble_frame(st);
  SubstructureParams<2, 1> p;
  p.mass = f.M;
  p.stiffness = p.alpha_stiffness = f.K;
  p.damping = p.alpha_damping = f.C;
  p.dt_s = dt;
  GuiLambdaSubstructure<2, 1, double> s;
  CHECK_TRUE(s.configure(p) == ConfigureResult::ok);
  // Excite mode 2 only.
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> modes(f.K, f.M);
  const Eigen::Vector2d phi = modes.eigenvectors().col(1);
  s.set_state(0.01 * phi, Eigen::Vector2d::Zero(), 0.0, Eigen::Matrix<double, 1, 1>(0.0));
  const auto L = rths::analysis::discrete_loop(f, dt, 4.0);
  const auto poles = rths::analysis::inherent_mode_poles(L);
  const double rho = std::abs(poles[1]);
  // The modal coordinate's energy-like norm after n steps falls as rho^n.
  auto modal_norm = [&] {
    const double q = phi.dot(f.M * s.displacement()), qd = phi.dot(f.M * s.velocity());
    const double wd = std::arg(poles[1]) / dt;
    return std::sqrt(q * q + qd * qd / (wd * wd));
  };
  const double n0 = modal_norm();
  const int n = 600;
  for (int i = 0; i < n; ++i) {
    s.predict();
    s.correct(0.0, Eigen::Matrix<double, 1, 1>(0.0));
  }
  const double rate = std::log(modal_norm() / n0) / n;
  DOUBLES_EQUAL(std::log(rho), rate, 2e-4 * std::abs(std::log(rho)) + 2e-5);
}

TEST(GuiLambda, ConfigureRejectsBadInputs) {
  SubstructureParams<1, 1> p;
  p.mass(0, 0) = 1.0;
  GuiLambdaSubstructure<1, 1, double> s;
  CHECK_TRUE(s.configure(p) == ConfigureResult::bad_time_step);
  p.dt_s = 0.001;
  p.lambda = -1;
  CHECK_TRUE(s.configure(p) == ConfigureResult::bad_lambda);
  p.lambda = 4;
  p.mass(0, 0) = 0.0;
  CHECK_TRUE(s.configure(p) == ConfigureResult::singular_mass);
  p.mass(0, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_TRUE(s.configure(p) == ConfigureResult::not_finite);
}

TEST_GROUP(SubstructureFromModel){};

TEST(SubstructureFromModel, PaperModelHasOneFloorAndOneActuator) {
  const auto st = paper_2dof();
  SubstructureParams<1, 1> p;
  CHECK_TRUE((build_substructure<1, 1>(st.data(), st.size(), 0.001, 4.0, p)) == BuildResult::ok);
  DOUBLES_EQUAL(1.0, p.mass(0, 0), 0.0);
  DOUBLES_EQUAL(st[0].stiffness_N_per_m, p.stiffness(0, 0), 1e-12);  // numerical story only
  DOUBLES_EQUAL(2 * st[0].stiffness_N_per_m, p.alpha_stiffness(0, 0), 1e-9);  // + the specimen
  DOUBLES_EQUAL(-1.0, p.force_input(0, 0), 0.0);  // the specimen pulls floor 1 up when it drifts
  DOUBLES_EQUAL(1.0, p.command_rows(0, 0), 0.0);  // the actuator moves floor 1
  SubstructureParams<2, 1> wrong;
  CHECK_TRUE((build_substructure<2, 1>(st.data(), st.size(), 0.001, 4.0, wrong)) == BuildResult::wrong_numerical_count);
}

TEST(SubstructureFromModel, TestedColumnCommandsTheDrift) {
  auto st = paper_2dof();
  st.push_back(st[0]);  // 3 stories: N P N with story 2 a column between numerical floors
  st[1].mass_from = rths::model::Substructure::numerical;
  SubstructureParams<3, 1> p;
  CHECK_TRUE((build_substructure<3, 1>(st.data(), st.size(), 0.001, 4.0, p)) == BuildResult::ok);
  DOUBLES_EQUAL(-1.0, p.command_rows(0, 0), 0.0);
  DOUBLES_EQUAL(1.0, p.command_rows(0, 1), 0.0);
  DOUBLES_EQUAL(-1.0, p.force_input(0, 0), 0.0);
  DOUBLES_EQUAL(1.0, p.force_input(1, 0), 0.0);
}

TEST_GROUP(DelayCompensation){};

TEST(DelayCompensation, ExtrapolationIsExactForPolynomialsOfItsOrder) {
  for (int order = 0; order <= 3; ++order) {
    DelayCompensator<1, double> c;
    const double dt = 0.001, tau = 0.0037;
    c.configure(order == 0 ? CompensationMode::none : CompensationMode::polynomial, order, dt, tau);
    auto poly = [&](double t) { double v = 0, tp = 1; for (int k = 0; k <= order; ++k, tp *= t) v += (k + 1) * tp; return v; };
    Eigen::Matrix<double, 1, 1> out;
    for (int n = 0; n < 10; ++n) out = c.command(Eigen::Matrix<double, 1, 1>(poly(n * dt)));
    const double expect = order == 0 ? poly(9 * dt) : poly(9 * dt + tau);
    DOUBLES_EQUAL(expect, out(0), 1e-9);
  }
}

TEST(DelayCompensation, WeightsSumToOne) {
  for (int order = 0; order <= 3; ++order) {
    const auto w = extrapolation_weights(order, 2.7);
    double sum = 0;
    for (double x : w) sum += x;
    DOUBLES_EQUAL(1.0, sum, 1e-12);
  }
}

TEST_GROUP(DelayEstimation){};

TEST(DelayEstimation, ConvergesToAPureDelayAndFreezesWithoutMotion) {
  DelayEstimator<512> e;
  DelayEstimatorConfig cfg;
  cfg.dt_s = 1.0 / 2048;
  cfg.gain = 0.05;
  cfg.max_rate_s_per_s = 0.1;
  e.configure(cfg);
  const double tau = 0.0123;
  // Two tones for 4 s, faded out smoothly over the next second, then rest.
  auto signal = [](double s) {
    if (s < 0.0 || s > 5.0) return 0.0;
    const double fade = s < 4.0 ? 1.0 : 0.5 * (1.0 + std::cos(M_PI * (s - 4.0)));
    return fade * (0.01 * std::sin(2 * M_PI * 2.0 * s) + 0.004 * std::sin(2 * M_PI * 5.3 * s));
  };
  double at_4s = 0.0;
  for (int n = 0; n < 6 * 2048; ++n) {
    const double t = n * cfg.dt_s;
    e.update(signal(t), signal(t - tau));
    if (n == 4 * 2048) at_4s = e.estimate_s();
  }
  DOUBLES_EQUAL(tau, at_4s, 2e-5);
  CHECK_TRUE(e.frozen());
  DOUBLES_EQUAL(tau, e.estimate_s(), 5e-5);  // frozen at rest, not dragged to zero
}

TEST(DelayEstimation, StaysWithinBoundsAndRateLimit) {
  DelayEstimator<512> e;
  DelayEstimatorConfig cfg;
  cfg.tau_max_s = 0.02;
  cfg.max_rate_s_per_s = 0.05;
  e.configure(cfg);
  double prev = e.estimate_s();
  for (int n = 0; n < 4096; ++n) {
    const double t = n * cfg.dt_s;
    e.update(std::sin(10 * t), std::sin(10 * (t - 0.05)));  // true delay beyond the bound
    CHECK_TRUE(e.estimate_s() - prev <= cfg.max_rate_s_per_s * cfg.dt_s + 1e-15);
    prev = e.estimate_s();
  }
  DOUBLES_EQUAL(0.02, e.estimate_s(), 1e-12);
}
