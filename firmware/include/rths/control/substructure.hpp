#pragma once
// The numerical substructure of a hybrid test, integrated with the explicit Gui-lambda method.
//
//   M a + C v + K d = -M r ag - U f        (numerical floors only)
//
// f are the measured restoring forces of the interface stories (one per actuator). The
// displacement commanded to actuator i is a row of `command_rows` times d: the numerical floor
// the specimen stands on, or the drift of a tested column between two numerical floors.
//
// One step (CR for lambda = 4), split around the actuator exchange:
//   predict():  v+ = v + dt alpha a,  d+ = d + dt v + dt^2 alpha a   -> targets for the actuators
//   correct():  a+ = -r ag+ - M^-1 (C v+ + K d+ + U f+)              <- measured forces
// with alpha = (2 lambda M + lambda dt Ca + 2 dt^2 Ka)^-1 2 lambda M.
//
// Choice of Ca, Ka in alpha: the numerical stories' C and K plus the physical stories' part on the
// numerical floors (S C_P S, S K_P S). That is the paper's alpha (the whole frame's C and K)
// restricted to the numerical floors: the same integrator the analysis tool models, so its tau_cr
// applies; the specimen's stiffness is modelled, not measured, and only tunes the integrator.
//
// Lifecycle: configure() once (computes every coefficient in double, then casts to Scalar; the
// only place that inverts a matrix), then reset() / predict() / correct() per tick.
// Cost per tick: about 4 N^2 + 3 N R multiply-adds. No heap, no exceptions.

#include <Eigen/Core>
#include "rths/control/small_lu.hpp"
#include <cmath>

namespace rths::control {

// Plain double-valued description, built by the host from the model file (or by a generated header).
template <int N, int R>
struct SubstructureParams {
  Eigen::Matrix<double, N, N> mass = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, N> damping = Eigen::Matrix<double, N, N>::Zero();    // numerical stories
  Eigen::Matrix<double, N, N> stiffness = Eigen::Matrix<double, N, N>::Zero();  // numerical stories
  Eigen::Matrix<double, N, N> alpha_damping = Eigen::Matrix<double, N, N>::Zero();    // C used in alpha
  Eigen::Matrix<double, N, N> alpha_stiffness = Eigen::Matrix<double, N, N>::Zero();  // K used in alpha
  Eigen::Matrix<double, N, R> force_input = Eigen::Matrix<double, N, R>::Zero();      // U
  Eigen::Matrix<double, R, N> command_rows = Eigen::Matrix<double, R, N>::Zero();
  Eigen::Matrix<double, N, 1> influence = Eigen::Matrix<double, N, 1>::Ones();        // r
  // The modelled stiffness and damping of each actuator's interface story (the specimen's part
  // the actuator drives): the energy indicator's observer of the specimen, not the integrator.
  Eigen::Matrix<double, R, 1> interface_stiffness = Eigen::Matrix<double, R, 1>::Zero();
  Eigen::Matrix<double, R, 1> interface_damping = Eigen::Matrix<double, R, 1>::Zero();
  double dt_s = 0.0;
  double lambda = 4.0;
};

enum class ConfigureResult { ok, bad_time_step, bad_lambda, singular_mass, singular_alpha, not_finite };

inline const char* describe(ConfigureResult r) {
  switch (r) {
    case ConfigureResult::ok: return "ok";
    case ConfigureResult::bad_time_step: return "time step must be positive and finite";
    case ConfigureResult::bad_lambda: return "Gui-lambda parameter must be positive and finite";
    case ConfigureResult::singular_mass: return "numerical mass matrix is singular";
    case ConfigureResult::singular_alpha: return "Gui-lambda matrix 2 lambda M + lambda dt C + 2 dt^2 K is singular";
    case ConfigureResult::not_finite: return "a substructure matrix has a non-finite entry";
  }
  return "?";
}

template <int N, int R, typename Scalar>
class GuiLambdaSubstructure {
 public:
  using VecN = Eigen::Matrix<Scalar, N, 1>;
  using VecR = Eigen::Matrix<Scalar, R, 1>;
  using MatNN = Eigen::Matrix<Scalar, N, N>;

  ConfigureResult configure(const SubstructureParams<N, R>& p) {
    const double dt = p.dt_s, lam = p.lambda;
    if (!(dt > 0.0) || !std::isfinite(dt)) return ConfigureResult::bad_time_step;
    if (!(lam > 0.0) || !std::isfinite(lam)) return ConfigureResult::bad_lambda;
    if (!p.mass.allFinite() || !p.damping.allFinite() || !p.stiffness.allFinite() || !p.alpha_damping.allFinite() ||
        !p.alpha_stiffness.allFinite() || !p.force_input.allFinite() || !p.command_rows.allFinite())
      return ConfigureResult::not_finite;
    // Singular when the reciprocal condition estimate is at rounding level (or the matrix is 0).
    constexpr double kMinRcond = 1e-13;
    SmallLu<N> mass_lu;
    if (!mass_lu.factor(p.mass) || !(mass_lu.rcond() > kMinRcond)) return ConfigureResult::singular_mass;
    const Eigen::Matrix<double, N, N> X = 2.0 * lam * p.mass + lam * dt * p.alpha_damping + 2.0 * dt * dt * p.alpha_stiffness;
    SmallLu<N> x_lu;
    if (!x_lu.factor(X) || !(x_lu.rcond() > kMinRcond)) return ConfigureResult::singular_alpha;
    const Eigen::Matrix<double, N, N> rhs = 2.0 * lam * p.mass;
    const Eigen::Matrix<double, N, N> alpha = x_lu.solve(rhs);
    const Eigen::Matrix<double, N, N> minv = mass_lu.inverse();

    dt_ = Scalar(dt);
    dt_alpha_ = (dt * alpha).template cast<Scalar>();
    dt2_alpha_ = (dt * dt * alpha).template cast<Scalar>();
    minv_c_ = (minv * p.damping).template cast<Scalar>();
    minv_k_ = (minv * p.stiffness).template cast<Scalar>();
    minv_u_ = (minv * p.force_input).template cast<Scalar>();
    command_rows_ = p.command_rows.template cast<Scalar>();
    influence_ = p.influence.template cast<Scalar>();
    reset();
    return ConfigureResult::ok;
  }

  // At rest: d = v = a = 0 (the test starts from rest under zero ground motion).
  void reset() {
    d_.setZero();
    v_.setZero();
    a_.setZero();
    d_next_.setZero();
    v_next_.setZero();
    a_next_.setZero();
    force_.setZero();
  }

  // A given initial state (free-vibration tests); the acceleration follows from the equation
  // with the given ground acceleration and interface forces.
  void set_state(const VecN& d, const VecN& v, Scalar ground_accel, const VecR& force) {
    d_ = d;
    v_ = v;
    correct(ground_accel, force);
  }

  // Explicit part of the step: displacement and velocity at the next instant.
  void predict() {
    const VecN dv = dt_alpha_ * a_;
    d_ = d_ + dt_ * v_ + dt2_alpha_ * a_;
    v_ = v_ + dv;
  }

  // Displacements the actuators must reach at the instant predict() advanced to.
  VecR interface_targets() const { return command_rows_ * d_; }

  // Acceleration at that instant from the ground acceleration and the measured interface forces.
  void correct(Scalar ground_accel, const VecR& measured_force) {
    a_ = -(influence_ * ground_accel) - minv_c_ * v_ - minv_k_ * d_ - minv_u_ * measured_force;
  }

  // The same step (correct() with these inputs, then predict()) cut into slices, so that a
  // multi-rate loop can spread it over several control ticks. The step is 2N rows: rows 0..N-1
  // compute the new acceleration (2N + R + 1 multiply-adds each), rows N..2N-1 the new
  // displacement and velocity (2N + 1 each, from the whole new acceleration, so they come after).
  // Usage: begin_step(), then step_rows() over consecutive ranges that cover [0, 2N), then
  // commit_step(), which makes the new state current; until then displacement(), velocity() and
  // acceleration() keep the old one. The result equals correct() + predict() up to rounding (the
  // products are taken over row blocks).
  static constexpr int kStepRows = 2 * N;
  void begin_step(Scalar ground_accel, const VecR& measured_force) {
    ground_ = ground_accel;
    force_ = measured_force;
  }
  // Preconditions: 0 <= first <= end <= kStepRows, and every row of [0, N) done before any of [N, 2N).
  void step_rows(int first, int end) {
    // Row blocks of the column-major matrices: the same matrix-vector kernels as the whole step.
    if (first < N) {
      const int n = (end < N ? end : N) - first;
      auto a = a_next_.segment(first, n);
      a.noalias() = -(influence_.segment(first, n) * ground_);
      a.noalias() -= minv_c_.middleRows(first, n) * v_;
      a.noalias() -= minv_k_.middleRows(first, n) * d_;
      a.noalias() -= minv_u_.middleRows(first, n) * force_;
    }
    if (end > N) {
      const int r = (first > N ? first : N) - N, n = end - N - r;
      auto d = d_next_.segment(r, n);
      auto v = v_next_.segment(r, n);
      d.noalias() = d_.segment(r, n) + dt_ * v_.segment(r, n);
      d.noalias() += dt2_alpha_.middleRows(r, n) * a_next_;
      v.noalias() = v_.segment(r, n);
      v.noalias() += dt_alpha_.middleRows(r, n) * a_next_;
    }
  }
  // The acceleration of the step in progress (valid once rows 0..N-1 are done).
  const VecN& pending_acceleration() const { return a_next_; }
  void commit_step() {
    a_ = a_next_;
    d_ = d_next_;
    v_ = v_next_;
  }

  const VecN& displacement() const { return d_; }
  const VecN& velocity() const { return v_; }
  const VecN& acceleration() const { return a_; }

 private:
  Scalar dt_{};
  MatNN dt_alpha_, dt2_alpha_, minv_c_, minv_k_;
  Eigen::Matrix<Scalar, N, R> minv_u_;
  Eigen::Matrix<Scalar, R, N> command_rows_;
  VecN influence_;
  VecN d_, v_, a_;
  VecN d_next_, v_next_, a_next_;  // the step in progress (sliced form)
  Scalar ground_{};
  VecR force_;
};

}  // namespace rths::control
