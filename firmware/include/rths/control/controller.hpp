#pragma once
// The hybrid-test controller: one tick of the numerical substructure, delay compensation and the
// protections, behind an explicit state machine. The same code runs on a microcontroller, in
// rths-controller on Linux and in the offline rig-mode emulation.
//
// Lifecycle (ros2_control style; every transition is a method, none happens behind the caller):
//   configure()  any state but RUNNING -> IDLE. Builds the substructure from the story model and
//                computes every coefficient; the only step that does real work before the test.
//   arm(limit)   IDLE -> ARMED, after check_for_arming (integrity, model hash, dt, lambda, rates,
//                compensation, actuator, stable at the nominal delay); refused with the reason
//                otherwise. With the interlock off no limit is needed. Armed with a limit, the
//                actuator delay estimators start from its nominal delay plus the actuator's lag.
//   start()      ARMED -> RUNNING.
//   tick(in)     RUNNING: integrate (every `substeps` ticks), generate the command, compensate,
//                monitor. A protection trip latches TRIPPED(reason); finish() (the record
//                ended) goes to COMPLETED. Both ramp the command to the safe position from the
//                last command sent (safe_ramp.hpp: within the envelope, never a step).
//                In IDLE / ARMED the command holds the safe position.
//   stop()       RUNNING -> TRIPPED(operator_stop).
//   fault(r)     RUNNING -> TRIPPED(r), for protections outside the controller (ControllerNode).
//   reset()      COMPLETED / TRIPPED -> IDLE once the ramp has finished.
// Multi-rate loop (docs/theory.md §8): the numerical substructure is integrated with the step
// Delta t = substeps * dt (dt is the control tick), and a CommandGenerator (predictor-corrector)
// turns its targets into one command per tick. The step starts at the block's first tick with
// the forces measured then, is spread over target_latency_ticks + 1 ticks (its 2N rows in equal
// slices: the cost per tick that a microcontroller's low-priority task would see), and its
// target reaches the generator at tick target_latency_ticks of the block; the generator
// extrapolates until then. Delay compensation, the delay estimators and every protection run at
// dt. substeps = 1 is the single-rate loop, bit for bit.
// The monitors, each a class of its own (docs/safety.md):
//   CommandEnvelope      stroke, velocity and acceleration of every new command, before it is
//                        sent; a command that breaks one is never sent           (always on)
//   InstabilityDetector  high-frequency growth of command - target, in ticks       (always on)
//   FrozenSensorMonitor  a measured displacement frozen while its command moves    (always on)
//   DelayInterlock       the residual delay against the limit's threshold          (interlock)
//   DelayBandInterlock   the actuator delay against the limit's stable intervals   (interlock)
//   EnergyIndicator      energy the interface injects in the critical band against (interlock)
//                        what the damping takes out there
// plus the limits on the feedback (stroke, force, finiteness, staleness, the ground stream, the
// tick's deadline). Nothing else moves the actuator. No heap, no exceptions; Scalar = float,
// double or rths::fixed::Q (the integrator's arithmetic); the monitors work in double.
//
// Template parameters:
//   N                numerical floors (the substructure's DOFs), >= 1
//   R                actuators (interface DOFs), 1..N
//   Scalar           the integrator's arithmetic (scalar.hpp)
//   HistoryCapacity  samples of reference kept by each delay estimator: must be at least
//                    tau_max / dt + 3 (configure() refuses otherwise; the estimator would freeze)

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "rths/control/command_envelope.hpp"
#include "rths/control/command_generator.hpp"
#include "rths/control/controller_config.hpp"
#include "rths/control/delay_compensation.hpp"
#include "rths/control/delay_estimator.hpp"
#include "rths/control/delay_interlock.hpp"
#include "rths/control/energy_indicator.hpp"
#include "rths/control/frozen_sensor_monitor.hpp"
#include "rths/control/instability_detector.hpp"
#include "rths/control/precondition.hpp"
#include "rths/control/safe_ramp.hpp"
#include "rths/control/scalar.hpp"
#include "rths/control/substructure.hpp"
#include "rths/control/substructure_from_model.hpp"
#include "rths/control/trip.hpp"
#include "rths/limit/limit_artifact.hpp"
#include "rths/model/model_hash.hpp"

namespace rths::control {

template <int R>
struct TickInput {
  Eigen::Matrix<double, R, 1> measured_displacement_m = Eigen::Matrix<double, R, 1>::Zero();
  Eigen::Matrix<double, R, 1> measured_force_N = Eigen::Matrix<double, R, 1>::Zero();
  bool feedback_fresh = true;   // a new, valid feedback frame arrived since the last tick
  double ground_accel_mps2 = 0.0;
  bool ground_fresh = true;     // false: the ground stream ran dry and ground_accel_mps2 is held
  double last_tick_duration_s = 0.0;  // measured by the HAL; checked against deadline_s
};

template <int R>
struct TickOutput {
  Eigen::Matrix<double, R, 1> command_m = Eigen::Matrix<double, R, 1>::Zero();
  State state = State::idle;
  TripReason trip_reason = TripReason::none;
};

// bad_config: configure_error() names the setting.
enum class ConfigureStatus : std::uint8_t { ok, running, bad_model, bad_substructure, bad_config };

enum class ArmStatus : std::uint8_t {
  ok,
  not_idle,           // arm() only from IDLE
  limit_required,     // the interlock is on and no limit artifact was given
  artifact_rejected,  // check_for_arming refused it: see last_arm_check()
  estimator_short,    // a delay estimator's tau_max_s cannot reach the limit's upper trip edge
};

inline const char* describe(ArmStatus s) {
  switch (s) {
    case ArmStatus::ok: return "armed";
    case ArmStatus::not_idle: return "the controller is not IDLE";
    case ArmStatus::limit_required: return "the interlock is on but no limit artifact was given";
    case ArmStatus::artifact_rejected: return "the limit artifact was rejected";
    case ArmStatus::estimator_short:
      return "a delay estimator's tau_max_s lies below the limit's trip edge (tau_cr - margin, plus the actuator's "
             "lag): the estimate could never reach it (raise tau_max_s)";
  }
  return "?";
}

template <int N, int R, typename Scalar, int HistoryCapacity = 256>
class Controller {
  static_assert(N >= 1, "the numerical substructure needs at least one floor");
  static_assert(R >= 1 && R <= N, "1..N actuators: each drives an interface DOF of the numerical substructure");
  static_assert(R <= limit::kMaxActuators, "a limit artifact holds thresholds for at most kMaxActuators actuators");
  static_assert(HistoryCapacity >= 4, "the delay estimators need at least 4 samples (and tau_max / dt + 3)");

 public:
  using Sub = GuiLambdaSubstructure<N, R, Scalar>;
  using VecR = Eigen::Matrix<double, R, 1>;

  Controller() = default;
  // One controller owns one test: a copy would be a second controller of the same actuators.
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // Preconditions: stories[0..count) is the whole frame (stories non-null); dt_s is the
  // controller's tick (the integration step is cfg.substeps * dt_s).
  ConfigureStatus configure(const model::Story* stories, std::size_t count, double dt_s, double lambda,
                            const ControllerConfig& cfg) {
    if (state_ == State::running) return ConfigureStatus::running;
    if (!RTHS_EXPECT(stories != nullptr || count == 0)) return ConfigureStatus::bad_model;
    configure_error_ = check_config(cfg, dt_s, HistoryCapacity);
    if (configure_error_ != nullptr) return ConfigureStatus::bad_config;
    SubstructureParams<N, R> p;
    partition_ = model::check_partition(stories, count);
    build_result_ = build_substructure<N, R>(stories, count, dt_s * cfg.substeps, lambda, p);
    if (build_result_ != BuildResult::ok) return ConfigureStatus::bad_model;
    configure_result_ = sub_.configure(p);
    if (configure_result_ != ConfigureResult::ok) return ConfigureStatus::bad_substructure;
    generator_.configure(cfg.substeps, cfg.command_order);  // validated above
    cfg_ = cfg;
    dt_ = dt_s;
    step_s_ = dt_s * cfg.substeps;
    lambda_ = lambda;
    model_hash_ = model::model_hash(stories, count);
    VecR interface_sign;
    for (int j = 0; j < R; ++j) interface_sign(j) = p.command_rows.row(j).dot(p.force_input.col(j)) < 0.0 ? -1.0 : 1.0;
    energy_.configure(cfg.energy, dt_s, p.damping, interface_sign, p.interface_stiffness, p.interface_damping);
    DelayEstimatorConfig a = cfg.actuator_estimator;
    DelayEstimatorConfig r = cfg.residual_estimator;
    a.dt_s = dt_s;
    r.dt_s = dt_s;
    for (int i = 0; i < R; ++i) {
      actuator_est_[i].configure(a);
      residual_est_[i].configure(r);
    }
    compensator_.configure(cfg.compensation, cfg.polynomial_order, dt_s, cfg.compensated_delay_s);
    envelope_.configure(cfg.envelope, dt_s);
    instability_.configure(cfg.instability);
    frozen_sensor_.configure(cfg.frozen_sensor, dt_s);
    delay_interlock_.configure(cfg.delay_confirm_s, dt_s);
    delay_interlock_.disarm();
    delay_band_.configure(cfg.delay_confirm_s, dt_s);
    delay_band_.disarm();
    enter(State::idle);
    return ConfigureStatus::ok;
  }

  // IDLE -> ARMED. When refused, the state stays IDLE and the result says why; for a rejected
  // artifact, last_arm_check() gives check_for_arming's reason.
  ArmStatus arm(const limit::LimitArtifact* artifact) {
    if (state_ != State::idle) return ArmStatus::not_idle;
    double estimate_start_s = cfg_.actuator_estimator.initial_s;
    if (artifact == nullptr) {
      if (cfg_.interlock) return ArmStatus::limit_required;
      delay_interlock_.disarm();
      delay_band_.disarm();
    } else {
      last_arm_check_ = limit::check_for_arming(*artifact, model_hash_, dt_, lambda_, loop_setup());
      if (last_arm_check_ != limit::ArmCheck::ok) return ArmStatus::artifact_rejected;
      const double lag = model::low_frequency_lag_s(cfg_.actuator);
      // The estimates are clamped to tau_max: below the edge the interlock could never trip.
      double highest = artifact->trip_threshold_s();
      for (int j = 0; j < R; ++j) highest = std::max(highest, artifact->trip_threshold_s(j));
      if (cfg_.interlock && (cfg_.residual_estimator.tau_max_s <= highest || cfg_.actuator_estimator.tau_max_s <= highest + lag))
        return ArmStatus::estimator_short;
      delay_interlock_.arm(*artifact);
      delay_band_.arm(*artifact, lag);
      energy_.tune(artifact->omega_cr_rad_s);
      // From where the limit expects the delay: a band whose lower edge is above zero would
      // otherwise see the estimate below it until the motion lets it converge.
      if (artifact->nominal_delay_s + lag > 0.0) estimate_start_s = artifact->nominal_delay_s + lag;
    }
    for (auto& e : actuator_est_) e.start_from(estimate_start_s);
    enter(State::armed);
    return ArmStatus::ok;
  }
  limit::ArmCheck last_arm_check() const { return last_arm_check_; }

  bool start() {
    if (state_ != State::armed) return false;
    sub_.reset();
    sub_.predict();  // from rest: the first targets are zero
    generator_.reset(sub_.interface_targets());
    block_tick_ = 0;
    last_target_ = current_targets();
    last_command_ = command_from(last_target_);
    for (int i = 0; i < R; ++i) {
      actuator_est_[i].reset();
      residual_est_[i].reset();
    }
    stale_ = 0;
    ground_underruns_ = 0;
    energy_.reset();
    envelope_.reset(VecR::Constant(cfg_.safe_position_m));  // what IDLE / ARMED held
    instability_.reset();
    frozen_sensor_.reset();
    delay_interlock_.reset();
    delay_band_.reset();
    trip_actuator_ = -1;
    ticks_ = 0;
    enter(State::running);
    return true;
  }

  // RUNNING -> COMPLETED (the record has ended).
  bool finish() {
    if (state_ != State::running) return false;
    begin_ramp();
    enter(State::completed);
    return true;
  }

  // RUNNING -> TRIPPED(operator_stop).
  bool stop() {
    if (state_ != State::running) return false;
    trip(TripReason::operator_stop);
    return true;
  }

  // RUNNING -> TRIPPED(reason): a protection that lives outside the controller (the bus node:
  // node_fault, bus_off, a feedback value at the edge of its field) stops the run. Takes effect
  // before the next tick, which then only ramps. False, and nothing changes, when not RUNNING
  // or for TripReason::none.
  bool fault(TripReason reason) {
    if (state_ != State::running || reason == TripReason::none) return false;
    trip(reason);
    return true;
  }

  // COMPLETED / TRIPPED -> IDLE once the actuators are back at the safe position.
  bool reset() {
    if ((state_ != State::completed && state_ != State::tripped) || !ramp_done()) return false;
    trip_reason_ = TripReason::none;
    enter(State::idle);
    return true;
  }

  TickOutput<R> tick(const TickInput<R>& in) {
    TickOutput<R> out;
    if (state_ == State::running) run_tick(in);
    if (state_ == State::completed || state_ == State::tripped) {
      ramp_elapsed_s_ += dt_;
      for (int i = 0; i < R; ++i) last_command_(i) = ramp_[i].at(ramp_elapsed_s_);
      envelope_.record_sent(last_command_);
    } else if (state_ != State::running) {
      last_command_.setConstant(cfg_.safe_position_m);
    }
    out.command_m = last_command_;
    out.state = state_;
    out.trip_reason = trip_reason_;
    return out;
  }

  State state() const { return state_; }
  TripReason trip_reason() const { return trip_reason_; }
  double trip_time_s() const { return trip_time_s_; }
  // The actuator (0-based) a trip concerns (envelope, instability, frozen sensor); -1 otherwise.
  int trip_actuator() const { return trip_actuator_; }
  double time_s() const { return static_cast<double>(ticks_) * dt_; }
  bool ramp_done() const { return ramp_elapsed_s_ >= ramp_duration_s_; }
  // How long the ramp home in progress (or the last one) takes [s].
  double ramp_duration_s() const { return ramp_duration_s_; }
  // The setting configure() refused (ConfigureStatus::bad_config), else nullptr.
  const char* configure_error() const { return configure_error_; }
  // Largest residual (target -> measured) delay estimate over the actuators.
  double residual_delay_s() const {
    double m = -1e9;
    for (const auto& e : residual_est_) m = std::max(m, e.estimate_s());
    return m;
  }
  // Precondition: 0 <= i < R.
  double actuator_delay_s(int i) const {
    if (!RTHS_EXPECT(i >= 0 && i < R)) return 0.0;
    return actuator_est_[i].estimate_s();
  }
  double compensated_delay_s() const { return compensator_.compensated_delay_s(); }
  // The energy indicator: band-limited at the limit's omega_cr once armed with one.
  const EnergyIndicator<N, R>& energy_indicator() const { return energy_; }
  double trip_threshold_s() const { return delay_interlock_.threshold_s(); }
  // Actuator i's residual-delay trip threshold (the one threshold without per-actuator ones).
  // Precondition: 0 <= i < R.
  double trip_threshold_s(int i) const { return RTHS_EXPECT(i >= 0 && i < R) ? delay_interlock_.threshold_s(i) : 0.0; }
  // The last command sent (the ramp included) and the envelope it was checked against.
  const CommandEnvelope<R>& envelope() const { return envelope_; }
  const Sub& substructure() const { return sub_; }
  const CommandGenerator<R, Scalar>& command_generator() const { return generator_; }
  // The loop's rates as the limit artifact records them.
  limit::LoopRates loop_rates() const {
    return limit::loop_rates(cfg_.substeps, cfg_.command_order, cfg_.target_latency_ticks);
  }
  // The whole loop as the limit artifact must certify it: rates, compensation, actuator.
  limit::LoopSetup loop_setup() const { return {loop_rates(), compensation_of(cfg_), cfg_.actuator, R}; }
  VecR last_target() const { return last_target_; }
  BuildResult build_result() const { return build_result_; }
  // Which story broke the partition rule when build_result() is not_runnable (model::describe).
  const model::PartitionCheck& partition_check() const { return partition_; }
  ConfigureResult configure_result() const { return configure_result_; }
  const crypto::Sha256Digest& model_hash() const { return model_hash_; }
  // Number of state transitions so far (tests use it to prove no hidden transition happens).
  std::uint32_t transitions() const { return transitions_; }

 private:
  using VecRS = Eigen::Matrix<Scalar, R, 1>;

  static VecRS to_scalar(const VecR& v) {
    VecRS out;
    for (int i = 0; i < R; ++i) out(i) = Scalar(v(i));
    return out;
  }
  VecR current_targets() const {
    const VecRS t = sub_.interface_targets();
    VecR out;
    for (int i = 0; i < R; ++i) out(i) = as_double(t(i));
    return out;
  }
  VecR command_from(const VecR& target) {
    const VecRS c = compensator_.command(to_scalar(target));
    VecR out;
    for (int i = 0; i < R; ++i) out(i) = as_double(c(i));
    return out;
  }

  void enter(State s) {
    if (s != state_) ++transitions_;
    state_ = s;
  }
  // The ramp home starts from the last command sent, moving as it moved: the command never
  // steps, not even to where the actuator is measured (that step would be the servo's whole
  // following error at once, beyond the envelope's acceleration limit).
  void begin_ramp() {
    const CommandEnvelopeConfig& env = cfg_.envelope;
    const VecR& sent = envelope_.last_sent();
    const VecR rate = envelope_.last_velocity();
    ramp_duration_s_ = 0.0;
    for (int i = 0; i < R; ++i) {
      ramp_[i].begin(sent(i), rate(i), cfg_.safe_position_m, cfg_.ramp_time_s, env.velocity_mps, env.acceleration_mps2);
      ramp_duration_s_ = std::max(ramp_duration_s_, ramp_[i].duration_s());
    }
    ramp_elapsed_s_ = 0.0;
  }
  void trip(TripReason r, int actuator = -1) {
    trip_reason_ = r;
    trip_actuator_ = actuator;
    trip_time_s_ = time_s();
    begin_ramp();
    enter(State::tripped);
  }

  void run_tick(const TickInput<R>& in) {
    ++ticks_;
    if (cfg_.deadline_s > 0.0 && in.last_tick_duration_s > cfg_.deadline_s) return trip(TripReason::deadline_overrun);
    if (in.feedback_fresh) {
      stale_ = 0;
      feedback_ = in;
    } else if (++stale_ >= cfg_.stale_feedback_ticks) {
      return trip(TripReason::stale_feedback);
    }
    if (in.ground_fresh) {
      ground_underruns_ = 0;
    } else if (++ground_underruns_ >= cfg_.ground_underrun_ticks) {
      return trip(TripReason::ground_motion_underrun);
    }
    const VecR& x = feedback_.measured_displacement_m;
    const VecR& f = feedback_.measured_force_N;
    if (!x.allFinite() || !f.allFinite() || !std::isfinite(in.ground_accel_mps2)) return trip(TripReason::not_finite);
    for (int i = 0; i < R; ++i) {
      if (std::abs(x(i)) > cfg_.envelope.stroke_m) return trip(TripReason::stroke_limit, i);
      if (std::abs(f(i)) > cfg_.force_limit_N) return trip(TripReason::force_limit, i);
    }
    if (frozen_sensor_.update(x, last_command_)) return trip(TripReason::frozen_sensor, frozen_sensor_.actuator());

    // Delay estimates: the command sent last tick and the target were both meant for now.
    for (int i = 0; i < R; ++i) {
      actuator_est_[i].update(last_command_(i), x(i));
      residual_est_[i].update(last_target_(i), x(i));
    }
    if (cfg_.compensation == CompensationMode::adaptive) {
      double tau = 0.0;
      for (const auto& e : actuator_est_) tau = std::max(tau, e.estimate_s());
      compensator_.track_delay(tau);
    }

    // The target and the velocity meant for now, before the step moves them on.
    if (cfg_.interlock) energy_.update(x, f, last_target_, velocity());

    // Integrate: finish the step with the forces measured at the block's first tick, start the
    // next one. Whole in that tick, or in slices over target_latency_ticks + 1 ticks.
    const int last_slice = cfg_.target_latency_ticks;
    if (last_slice == 0 && block_tick_ == 0) {
      sub_.correct(Scalar(in.ground_accel_mps2), to_scalar(f));
      if (!all_healthy(sub_.acceleration())) return trip(TripReason::not_finite);
      sub_.predict();
      if (!all_healthy(sub_.displacement()) || !all_healthy(sub_.velocity())) return trip(TripReason::not_finite);
      if (cfg_.substeps > 1) generator_.set_target(sub_.interface_targets());
    } else if (block_tick_ <= last_slice && !integrate_slice(in, f)) {
      return trip(TripReason::not_finite);
    }
    block_tick_ = block_tick_ + 1 == cfg_.substeps ? 0 : block_tick_ + 1;
    // The reference for this tick: the target itself at single rate (what the generator would
    // return, bit for bit, without its Lagrange weights).
    const VecRS reference = cfg_.substeps == 1 ? sub_.interface_targets() : generator_.next();
    for (int i = 0; i < R; ++i) last_target_(i) = as_double(reference(i));

    // The new command: sent only if it passes the detector and the envelope; a refused one is
    // not sent, and the ramp starts from the command before it.
    const VecR command = command_from(last_target_);
    if (!command.allFinite()) return trip(TripReason::not_finite);
    if (instability_.update(command, last_target_)) return trip(TripReason::instability, instability_.actuator());
    const EnvelopeVerdict v = envelope_.check(command);
    if (!v.ok()) return trip(envelope_trip(v.broken), v.actuator);
    last_command_ = command;
    envelope_.record_sent(command);

    if (cfg_.interlock) monitor_interlock();
  }

  static TripReason envelope_trip(EnvelopeLimit l) {
    switch (l) {
      case EnvelopeLimit::stroke: return TripReason::stroke_limit;
      case EnvelopeLimit::velocity: return TripReason::velocity_limit;
      case EnvelopeLimit::acceleration: return TripReason::acceleration_limit;
      case EnvelopeLimit::not_finite:
      case EnvelopeLimit::none: break;
    }
    return TripReason::not_finite;
  }

  // One slice of a step spread over target_latency_ticks + 1 ticks (kept out of run_tick, which
  // stays small for the single-rate loop). False: the step produced a non-finite value.
  bool integrate_slice(const TickInput<R>& in, const VecR& f) {
    const int last_slice = cfg_.target_latency_ticks;
    if (block_tick_ == 0) {
      sub_.begin_step(Scalar(in.ground_accel_mps2), to_scalar(f));
    }
    const int slices = last_slice + 1;
    const int first = block_tick_ * Sub::kStepRows / slices, end = (block_tick_ + 1) * Sub::kStepRows / slices;
    sub_.step_rows(first, end);
    if (block_tick_ != last_slice) return true;
    if (!all_healthy(sub_.pending_acceleration())) return false;
    sub_.commit_step();
    if (!all_healthy(sub_.displacement()) || !all_healthy(sub_.velocity())) return false;
    generator_.set_target(sub_.interface_targets());
    return true;
  }

  Eigen::Matrix<double, N, 1> velocity() const {
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v(i) = as_double(sub_.velocity()(i));
    return v;
  }

  void monitor_interlock() {
    bool any_exceeded = false;
    for (int j = 0; j < R; ++j) any_exceeded = any_exceeded || delay_interlock_.exceeded(j, residual_est_[j].estimate_s());
    if (delay_interlock_.update_any(any_exceeded)) return trip(TripReason::delay_limit);
    bool all_hold = true;
    for (int j = 0; j < R; ++j) all_hold = all_hold && delay_band_.holds(j, actuator_est_[j].estimate_s());
    if (delay_band_.update(all_hold)) return trip(TripReason::delay_limit);
    if (energy_.tripped()) return trip(TripReason::energy_injection);
  }

  ControllerConfig cfg_{};
  const char* configure_error_ = nullptr;
  double dt_ = 1.0, lambda_ = 4.0, step_s_ = 1.0;
  Sub sub_;
  CommandGenerator<R, Scalar> generator_;
  int block_tick_ = 0;  // tick within the integration block, 0..substeps-1
  DelayCompensator<R, Scalar> compensator_;
  DelayEstimator<HistoryCapacity> actuator_est_[R];
  DelayEstimator<HistoryCapacity> residual_est_[R];
  CommandEnvelope<R> envelope_;
  InstabilityDetector<R> instability_;
  FrozenSensorMonitor<R> frozen_sensor_;
  DelayInterlock delay_interlock_;
  DelayBandInterlock delay_band_;
  EnergyIndicator<N, R> energy_;
  crypto::Sha256Digest model_hash_{};
  limit::ArmCheck last_arm_check_ = limit::ArmCheck::ok;
  BuildResult build_result_ = BuildResult::ok;
  model::PartitionCheck partition_{};
  ConfigureResult configure_result_ = ConfigureResult::ok;

  State state_ = State::idle;
  TripReason trip_reason_ = TripReason::none;
  int trip_actuator_ = -1;
  std::uint32_t transitions_ = 0;
  double trip_time_s_ = 0.0;
  long ticks_ = 0;
  TickInput<R> feedback_{};
  int stale_ = 0;
  int ground_underruns_ = 0;
  VecR last_target_ = VecR::Zero(), last_command_ = VecR::Zero();
  SafeRamp ramp_[R];
  double ramp_elapsed_s_ = 1e9, ramp_duration_s_ = 0.0;
};

}  // namespace rths::control
