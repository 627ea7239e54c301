#include "lifted_loop.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>

#include "matrix_functions.hpp"
#include "rths/control/command_generator.hpp"

namespace rths::analysis {
namespace {

using Eigen::MatrixXd;

constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

}  // namespace

void validate(const MultiRateLoop& loop) {
  if (loop.substeps < 1) bad("substeps must be >= 1 (got " + std::to_string(loop.substeps) + ")");
  if (loop.command_order < 1 || loop.command_order > control::kMaxCommandOrder)
    bad("command_order must be in 1.." + std::to_string(control::kMaxCommandOrder) + " (got " +
        std::to_string(loop.command_order) + ")");
  if (loop.target_latency_ticks < 0 || loop.target_latency_ticks >= loop.substeps)
    bad("target_latency_ticks must be in 0..substeps-1 = 0.." + std::to_string(loop.substeps - 1) + " (got " +
        std::to_string(loop.target_latency_ticks) + ")");
  if (!(loop.tick_s > 0.0) || !std::isfinite(loop.tick_s)) bad("tick_s must be finite and > 0");
  if (!(loop.lambda > 0.0) || !std::isfinite(loop.lambda)) bad("lambda must be finite and > 0");
}

void validate(const LoopCompensation& c) {
  if (c.mode == control::CompensationMode::none) return;
  if (c.order < 0 || c.order > control::kMaxExtrapolationOrder)
    bad("compensation order must be 0.." + std::to_string(control::kMaxExtrapolationOrder) + " (got " +
        std::to_string(c.order) + ")");
  if (c.mode == control::CompensationMode::polynomial && !(c.compensated_delay_s >= 0.0 && std::isfinite(c.compensated_delay_s)))
    bad("compensated delay must be finite and >= 0");
}

Eigen::MatrixXd command_generator_weights(const MultiRateLoop& loop) {
  validate(loop);
  const int N = loop.substeps, lat = loop.target_latency_ticks;
  using Gen = control::CommandGenerator<1, double>;
  using V1 = Gen::VecR;
  MatrixXd W(N, 5);
  for (int b = 0; b < 5; ++b) {
    auto value = [&](int i) { return V1::Constant(i == b ? 1.0 : 0.0); };  // 0..3: d_{b-i}, 4: d_{b+1}
    Gen g;
    if (!g.configure(N, loop.command_order)) bad("command_order: refused by CommandGenerator");
    g.reset(value(3));
    for (int i = 2; i >= 0; --i)  // three blocks fill the history d_{b-3} .. d_b
      for (int j = 0; j < N; ++j) {
        if (j == lat) g.set_target(value(i));
        g.next();
      }
    for (int j = 0; j < N; ++j) {
      if (j == lat) g.set_target(value(4));
      W(j, b) = g.next()(0);
    }
  }
  return W;
}

LiftedLoop::LiftedLoop(const std::vector<model::Story>& stories, const RigLoop& loop, double tau) : loop_(loop) {
  validate(loop.rates);
  validate(loop.compensation);
  if (const char* e = model::check(loop.actuator)) bad(e);
  if (!(tau >= 0.0) || !std::isfinite(tau)) bad("tau_s must be finite and >= 0");
  const MultiRateLoop& rates = loop.rates;
  frame_ = build_lifted_frame(stories, rates.substeps * rates.tick_s, rates.lambda);
  weights_ = command_generator_weights(rates);
  for (int i = 0; i < 4; ++i)
    if (weights_.col(i).cwiseAbs().maxCoeff() > 0.0) history_ = i + 1;

  // The compensator: its weights at tau_c / dt (adaptive: converged to the estimate, the pure delay
  // plus the dynamics' lag).
  const LoopCompensation& c = loop.compensation;
  const int order = c.mode == control::CompensationMode::none ? 0 : c.order;
  const double tau_c =
      c.mode == control::CompensationMode::adaptive ? tau + model::low_frequency_lag_s(loop.actuator) : c.compensated_delay_s;
  comp_ = control::extrapolation_weights(order, order == 0 ? 0.0 : tau_c / rates.tick_s);
  comp_taps_ = order;

  const double x = tau / rates.tick_s;
  double q = std::floor(x), phi = x - q;
  if (phi < 1e-12) phi = 0.0;                  // on a tick: no first piece
  if (phi > 1.0 - 1e-12) q += 1.0, phi = 0.0;  // (rounding of tau = q dt)
  if (q > 1e6) bad("tau_s is more than a million ticks");
  q_ = static_cast<int>(q);
  phi_ = phi;

  // The continuous part: the physical floors z = [x; v] and the actuators' dynamic states.
  const PhysicalPart& ph = frame_.phys;
  const int r = frame_.num.r, nz = 2 * ph.np;
  const model::Actuator& a = loop.actuator;
  act_states_ = a.dynamics == model::ActuatorDynamics::none ? 0 : a.dynamics == model::ActuatorDynamics::first_order ? 1 : 3;
  const int nw = nz + act_states_ * r;
  Continuous& k = cont_;
  k.size = nw;
  k.A = MatrixXd::Zero(nw, nw);
  k.Br = k.Bg = MatrixXd::Zero(nw, r);
  k.Cu = k.Cd = MatrixXd::Zero(r, nw);
  k.Du = k.Dd = k.Gd = MatrixXd::Zero(r, r);
  k.Fw = MatrixXd::Zero(r, nw);
  if (nz > 0) {
    k.A.topLeftCorner(nz, nz) = ph.A;
    k.Fw.leftCols(nz) = ph.Fz;
  }
  const MatrixXd I = MatrixXd::Identity(r, r);
  // The specimen is driven by u = Cu w + Du r and du = Cd w + Dd r + Gd g.
  auto drive_specimen = [&]() {
    if (nz == 0) return;
    k.A.topRows(nz) += ph.Bu * k.Cu + ph.Bd * k.Cd;
    k.Br.topRows(nz) += ph.Bu * k.Du + ph.Bd * k.Dd;
    k.Bg.topRows(nz) += ph.Bd * k.Gd;
  };
  switch (a.dynamics) {
    case model::ActuatorDynamics::none:  // u = r, du = g
      k.Du = I;
      k.Gd = I;
      break;
    case model::ActuatorDynamics::first_order: {  // T y' + y = r; u = y, du = (r - y) / T
      const double T = a.time_constant_s;
      k.A.block(nz, nz, r, r) = -I / T;
      k.Br.middleRows(nz, r) = I / T;
      k.Cu.middleCols(nz, r) = I;
      k.Cd.middleCols(nz, r) = -I / T;
      k.Dd = I / T;
      break;
    }
    case model::ActuatorDynamics::third_order: {  // valve v, position y, rate dy; u = y, du = dy
      const double T = a.time_constant_s, wn = 2.0 * kPi * a.natural_frequency_hz, z = a.damping_ratio;
      const int v0 = nz, y0 = nz + r, d0 = nz + 2 * r;
      k.A.block(v0, v0, r, r) = -I / T;
      k.Br.middleRows(v0, r) = I / T;
      k.A.block(y0, d0, r, r) = I;
      k.A.block(d0, v0, r, r) = wn * wn * I;
      k.A.block(d0, y0, r, r) = -wn * wn * I;
      k.A.block(d0, d0, r, r) = -2.0 * z * wn * I;
      k.Cu.middleCols(y0, r) = I;
      k.Cd.middleCols(d0, r) = I;
      break;
    }
  }
  drive_specimen();
  // The forces f = Fz z + Fu u + Fd du, over w, r and g.
  k.Fw += ph.Fu * k.Cu + ph.Fd * k.Cd;

  if (nw > 0) {
    if (phi_ > 0.0) first_ = piece(phi_ * rates.tick_s);
    second_ = piece((1.0 - phi_) * rates.tick_s);
  }
}

// The exact map of the continuous part over h with the reference linear, r(t) = r0 + t g.
LiftedLoop::Piece LiftedLoop::piece(double h) const {
  const int nw = cont_.size, r = frame_.num.r;
  MatrixXd aug = MatrixXd::Zero(nw + 2 * r, nw + 2 * r);
  aug.topLeftCorner(nw, nw) = cont_.A;
  aug.block(0, nw, nw, r) = cont_.Br;
  aug.block(0, nw + r, nw, r) = cont_.Bg;
  aug.block(nw, nw + r, r, r).setIdentity();  // r' = g
  const MatrixXd E = expm(aug * h);
  return {E.topLeftCorner(nw, nw), E.block(0, nw, nw, r), E.block(0, nw + r, nw, r)};
}

int LiftedLoop::states() const {
  const int r = frame_.num.r;
  return 2 * frame_.num.n + (history_ + comp_taps_ + q_ + 2) * r + cont_.size;
}

// One block applied to the columns of S (each a lifted state); the commands sent in its ticks are
// appended to `commands` when given.
MatrixXd LiftedLoop::propagate(const MatrixXd& S, std::vector<MatrixXd>* commands) const {
  const NumericalPart& num = frame_.num;
  const Continuous& k = cont_;
  const int n = num.n, r = num.r, nw = k.size;
  const int N = loop_.rates.substeps, q = q_, taps = q_ + 2;
  const double dt = loop_.rates.tick_s, phi = phi_;
  int row = 0;
  const MatrixXd D = S.middleRows(row, n);
  row += n;
  const MatrixXd V = S.middleRows(row, n);
  row += n;
  std::vector<MatrixXd> H, ref, cmd;  // H[i] = d_{b-i}, ref[i] = ref_{n-1-i}, cmd[i] = c_{n-1-i}
  for (int i = 0; i < history_; ++i, row += r) H.push_back(S.middleRows(row, r));
  for (int i = 0; i < comp_taps_; ++i, row += r) ref.push_back(S.middleRows(row, r));
  for (int i = 0; i < taps; ++i, row += r) cmd.push_back(S.middleRows(row, r));
  MatrixXd W = S.middleRows(row, nw);

  MatrixXd Dn, Vn, T;
  std::vector<MatrixXd> cc(static_cast<std::size_t>(taps) + 1);  // cc[m] = c_{n-m} after c_n
  for (int j = 0; j < N; ++j) {
    auto c_ = [&](int i) -> const MatrixXd& { return cmd[static_cast<std::size_t>(i)]; };
    // The delayed reference at t_n: r(t_n) = P(t_n - tau) and its slope (ServoActuator::reference).
    // Inside a segment (phi > 0) its slope; on a breakpoint (tau = q dt, q >= 1) the slope of the
    // segment after it; at tau = 0 the limit tau -> 0+ (the segment that ends now).
    MatrixXd rn, gn;
    if (phi > 0.0 || q == 0) {
      rn = phi * c_(q + 1) + (1.0 - phi) * c_(q);
      gn = (c_(q) - c_(q + 1)) / dt;
    } else {
      rn = c_(q);
      gn = (c_(q - 1) - c_(q)) / dt;
    }
    if (j == 0) {  // correct() with the forces measured now, predict() the block's target
      MatrixXd f = frame_.phys.Fu * (k.Du * rn) + frame_.phys.Fd * (k.Dd * rn + k.Gd * gn);
      if (nw > 0) f += k.Fw * W;
      const MatrixXd acc = -(num.minv_c * V + num.minv_k * D + num.minv_u * f);
      Dn = D + num.step * V + num.dt2_alpha * acc;
      Vn = V + num.dt_alpha * acc;
      T = num.rows * Dn;
    }
    // The tick's reference (generator), then the command (compensator).
    MatrixXd g = weights_(j, 4) * T;
    for (int i = 0; i < history_; ++i) g += weights_(j, i) * H[static_cast<std::size_t>(i)];
    MatrixXd c = comp_[0] * g;
    for (int i = 0; i < comp_taps_; ++i) c += comp_[static_cast<std::size_t>(i) + 1] * ref[static_cast<std::size_t>(i)];
    if (comp_taps_ > 0) {
      for (int i = comp_taps_ - 1; i > 0; --i) ref[static_cast<std::size_t>(i)] = ref[static_cast<std::size_t>(i - 1)];
      ref[0] = g;
    }
    if (commands != nullptr) commands->push_back(c);
    cc[0] = c;
    for (int m = 1; m <= taps; ++m) cc[static_cast<std::size_t>(m)] = cmd[static_cast<std::size_t>(m - 1)];
    if (nw > 0) {  // the continuous part over [t_n, t_{n+1}]: r = P(t - tau), linear on each piece
      auto k_ = [&](int m) -> const MatrixXd& { return cc[static_cast<std::size_t>(m)]; };
      if (phi > 0.0) W = first_.ww * W + first_.wr * rn + first_.wg * ((k_(q + 1) - k_(q + 2)) / dt);
      W = second_.ww * W + second_.wr * k_(q + 1) + second_.wg * ((k_(q) - k_(q + 1)) / dt);
    }
    for (int m = 0; m < taps; ++m) cmd[static_cast<std::size_t>(m)] = cc[static_cast<std::size_t>(m)];
  }
  MatrixXd out(S.rows(), S.cols());
  row = 0;
  out.middleRows(row, n) = Dn;
  row += n;
  out.middleRows(row, n) = Vn;
  row += n;
  for (int i = 0; i < history_; ++i, row += r) out.middleRows(row, r) = i == 0 ? T : H[static_cast<std::size_t>(i - 1)];
  for (int i = 0; i < comp_taps_; ++i, row += r) out.middleRows(row, r) = ref[static_cast<std::size_t>(i)];
  for (int i = 0; i < taps; ++i, row += r) out.middleRows(row, r) = cmd[static_cast<std::size_t>(i)];
  out.middleRows(row, nw) = W;
  return out;
}

LoopMap LiftedLoop::map() const {
  LoopMap m;
  const int s = states();
  m.phi = propagate(MatrixXd::Identity(s, s));
  m.numerical_dofs = frame_.num.n;
  m.interfaces = frame_.num.r;
  m.physical_floors = frame_.phys.np;
  m.history_taps = history_;
  m.compensator_taps = comp_taps_;
  m.command_taps = q_ + 2;
  m.actuator_states = act_states_;
  return m;
}

double LiftedLoop::spectral_radius() const {
  const int s = states();
  return analysis::spectral_radius(propagate(MatrixXd::Identity(s, s)), "lifted loop map");
}

LiftedLoop::Mode LiftedLoop::dominant_mode() const {
  const int s = states();
  MatrixXd phi = propagate(MatrixXd::Identity(s, s));
  Mode out;
  out.states = s;
  const Eigen::VectorXd d = balance(phi);
  Eigen::EigenSolver<MatrixXd> es(phi, true);
  if (es.info() != Eigen::Success) throw std::runtime_error("lifted loop map: eigenvalues did not converge");
  Eigen::Index best_k = 0;
  es.eigenvalues().cwiseAbs().maxCoeff(&best_k);
  const std::complex<double> mu = es.eigenvalues()(best_k);
  out.eigenvalue = mu;
  const Eigen::VectorXcd v = d.asDiagonal() * es.eigenvectors().col(best_k);
  const int N = loop_.rates.substeps;
  const double step = N * loop_.rates.tick_s, theta = std::arg(mu);
  int best_m = 0;
  if (N > 1) {
    MatrixXd S(v.size(), 2);
    S.col(0) = v.real();
    S.col(1) = v.imag();
    std::vector<MatrixXd> cmds;
    propagate(S, &cmds);
    const std::complex<double> log_mu = std::log(mu);
    double best = -1.0;
    for (int m = 0; m < N; ++m) {
      Eigen::VectorXcd P = Eigen::VectorXcd::Zero(frame_.num.r);
      for (int j = 0; j < N; ++j) {
        const Eigen::VectorXcd y = cmds[static_cast<std::size_t>(j)].col(0).cast<std::complex<double>>() +
                                   std::complex<double>(0.0, 1.0) * cmds[static_cast<std::size_t>(j)].col(1).cast<std::complex<double>>();
        const std::complex<double> w = std::exp(-log_mu * (static_cast<double>(j) / N) -
                                                std::complex<double>(0.0, 2.0 * kPi * m * j / N));
        P += w * y;
      }
      const double e = P.squaredNorm();
      if (e > best * (1.0 + 1e-12)) best = e, best_m = m;
    }
    if (2 * best_m > N) best_m -= N;
  }
  out.omega_rad_s = std::abs(theta + 2.0 * kPi * best_m) / step;
  return out;
}

}  // namespace rths::analysis
