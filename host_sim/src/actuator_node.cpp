#include "actuator_node.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rths::sim {

namespace {
bool in_window(double t, double from, double length) { return from >= 0.0 && t >= from && t < from + length; }
}  // namespace

std::string validate(const ActuatorNodeConfig& c, const std::vector<model::Story>& stories) {
  if (!protocol::is_valid(c.protocol)) return "protocol configuration is invalid (profile, actuator count, scaling or id offset)";
  if (c.node_id < 2 || c.node_id > protocol::kMaxNodeId) return "node_id must be 2..15";
  if (!(std::isfinite(c.dt_s) && c.dt_s > 0.0)) return "dt_s must be > 0";
  if (c.specimen_rk4_steps < 1) return "specimen_rk4_steps (RK4 steps of the specimen per tick) must be >= 1";
  if (const std::string a = validate(c.actuator); !a.empty()) return a;
  if (!(std::isfinite(c.sample_lead_s) && c.sample_lead_s >= 0.0 && c.sample_lead_s < c.dt_s))
    return "sample_lead_s must be in [0, dt)";
  if (!(c.displacement_noise_m >= 0.0) || !(c.force_noise_N >= 0.0)) return "noise levels must be >= 0";
  if (!(c.stroke_limit_m > 0.0) || !(c.force_limit_N > 0.0)) return "node stroke and force limits must be > 0";
  auto rate = [](double p) { return p >= 0.0 && p <= 1.0; };
  if (!rate(c.faults.feedback_drop_rate) || !rate(c.faults.feedback_corrupt_rate) || !rate(c.faults.feedback_duplicate_rate))
    return "fault rates must be in [0, 1]";
  if (c.faults.counter_jump_by < 1 || c.faults.counter_jump_by > 15) return "counter_jump_by must be 1..15";
  if (!std::isfinite(c.faults.force_offset_N)) return "force_offset_N must be finite";
  if (!(c.faults.silence_for_s >= 0.0) || !(c.faults.restart_for_s >= 0.0)) return "fault durations must be >= 0";
  const Specimen sp(stories);
  if (sp.interface_stories() != c.protocol.actuator_count)
    return "the model has " + std::to_string(sp.interface_stories()) + " interface stories but the protocol carries " +
           std::to_string(c.protocol.actuator_count) + " actuators";
  return {};
}

ActuatorNode::ActuatorNode(hal::CanPort& port, const std::vector<model::Story>& stories, const ActuatorNodeConfig& config,
                           GroundAccel ground)
    : port_(port), cfg_(config), ground_(std::move(ground)), specimen_(stories),
      actuator_(config.protocol.actuator_count, config.dt_s, config.actuator), r_(config.protocol.actuator_count),
      peak_(Eigen::VectorXd::Zero(specimen_.physical_floors())), noise_rng_(config.noise_seed), fault_rng_(config.faults.seed) {}

double ActuatorNode::ground_on_table(double t_local) const {
  if (!run_started_ || !ground_) return 0.0;
  const double s = t_local - run_start_s_ - actuator_.delay_at(t_local);
  return s < 0.0 ? 0.0 : ground_(s);
}

void ActuatorNode::integrate_to(double t) {
  const double h_max = cfg_.dt_s / cfg_.specimen_rk4_steps;
  auto positions = [this](double tt, Eigen::VectorXd& u, Eigen::VectorXd& du) { actuator_.position(tt, u, du); };
  auto ag = [this](double tt) { return ground_on_table(tt); };
  while (t - t_phys_ > 1e-12) {
    const double h = std::min(h_max, t - t_phys_);
    actuator_.advance(t_phys_, h);
    specimen_.step(t_phys_, h, positions, ag);
    t_phys_ += h;
  }
  if (run_started_) peak_ = peak_.cwiseMax(specimen_.displacement().cwiseAbs());
  actuator_.forget_before(t_phys_);
}

void ActuatorNode::measure(double t, Eigen::VectorXd& x, Eigen::VectorXd& f) const {
  Eigen::VectorXd du;
  actuator_.position(t, x, du);
  f = specimen_.forces(x, du);
  for (int j = 0; j < r_; ++j) {
    if (cfg_.displacement_noise_m > 0.0) x(j) += cfg_.displacement_noise_m * normal_(noise_rng_);
    if (cfg_.force_noise_N > 0.0) f(j) += cfg_.force_noise_N * normal_(noise_rng_);
  }
}

bool ActuatorNode::silent(double now_s) const {
  if (!run_started_) return false;
  const double t = run_time(now_s);
  return in_window(t, cfg_.faults.silence_at_s, cfg_.faults.silence_for_s) ||
         in_window(t, cfg_.faults.restart_at_s, cfg_.faults.restart_for_s);
}

bool ActuatorNode::send(const protocol::CanFrame& frame, double now_s) {
  if (silent(now_s)) {
    ++counters_.silenced;
    return false;
  }
  if (port_.send(frame) != hal::CanStatus::ok) {
    ++counters_.send_failures;
    return false;
  }
  return true;
}

void ActuatorNode::set_state(protocol::NodeState s, double) {
  if (s != state_) status_due_ = true;
  state_ = s;
}

void ActuatorNode::restart(double now_s) {
  // The node comes back as after power-up: counters from 0, state INIT, no fault latched; the
  // actuator holds its last position meanwhile and the specimen keeps moving.
  restarted_ = true;
  ++counters_.restarts;
  feedback_counter_ = heartbeat_counter_ = status_counter_ = 0;
  commands_.resync();
  faults_ = 0;
  limit_mask_ = 0;
  state_ = protocol::NodeState::init;
  status_due_ = true;
  last_heartbeat_s_ = last_status_s_ = -1.0;
  (void)now_s;
}

void ActuatorNode::poll(double now_s) {
  if (!started_) {
    started_ = true;
    origin_ = now_s;
  }
  const double t = now_s - origin_;
  if (run_started_ && !restarted_ && cfg_.faults.restart_at_s >= 0.0 &&
      run_time(t) >= cfg_.faults.restart_at_s + cfg_.faults.restart_for_s)
    restart(t);

  hal::ReceivedFrame rx;
  while (port_.receive(rx) == hal::CanStatus::ok) {
    if (rx.frame.id != protocol::command_id(cfg_.protocol)) {
      ++counters_.foreign_frames;
      continue;
    }
    protocol::Command cmd;
    if (protocol::decode_command(rx.frame, cfg_.protocol, cmd) != protocol::DecodeResult::ok) {
      ++counters_.command_errors;
      continue;
    }
    if (in_window(run_time(t), cfg_.faults.restart_at_s, cfg_.faults.restart_for_s) && run_started_) {
      ++counters_.ignored_while_restarting;  // rebooting: nobody reads the bus
      continue;
    }
    on_command(cmd, t);
  }

  // Command timeout: hold the last position (no new breakpoints) and say so.
  if (counters_.commands > 0 && !timed_out_ && t - last_command_s_ > protocol::timing::kCommandTimeoutTicks * cfg_.dt_s) {
    timed_out_ = true;
    ++counters_.command_timeouts;
    faults_ |= protocol::node_fault::kCommandTimeout;
    if (state_ != protocol::NodeState::fault) set_state(protocol::NodeState::hold, t);
    status_due_ = true;
  }
  if (timed_out_) integrate_to(t);  // the specimen keeps moving while the actuator holds

  if (last_heartbeat_s_ < 0.0 || t - last_heartbeat_s_ >= protocol::timing::kHeartbeatPeriodMs * 1e-3) {
    protocol::Heartbeat hb;
    hb.node_id = cfg_.node_id;
    hb.counter = heartbeat_counter_;
    hb.state = static_cast<std::uint8_t>(state_);
    protocol::CanFrame f{};
    if (protocol::encode_heartbeat(hb, cfg_.protocol.id_offset, f) == protocol::EncodeResult::ok && send(f, t))
      heartbeat_counter_ = static_cast<std::uint8_t>((heartbeat_counter_ + 1) % protocol::SequenceTracker::kModulus);
    last_heartbeat_s_ = t;
  }
  const bool periodic = last_status_s_ < 0.0 || t - last_status_s_ >= protocol::timing::kStatusPeriodMs * 1e-3;
  const bool spaced = last_status_s_ < 0.0 || t - last_status_s_ >= protocol::timing::kStatusMinSpacingMs * 1e-3;
  if (periodic || (status_due_ && spaced)) send_status(t);
}

void ActuatorNode::on_command(const protocol::Command& cmd, double t) {
  commands_.update(cmd.counter);
  ++counters_.commands;
  last_command_s_ = t;
  if (timed_out_) {
    timed_out_ = false;
    faults_ &= static_cast<std::uint16_t>(~protocol::node_fault::kCommandTimeout);
    status_due_ = true;
  }
  controller_state_ = cmd.controller_state;
  if (cmd.controller_state == protocol::ControllerState::running && !run_started_) {
    run_started_ = true;
    run_start_s_ = t;
    actuator_.start_ramp_at(t);
  }
  if (state_ != protocol::NodeState::fault) {
    switch (cmd.controller_state) {
      case protocol::ControllerState::running: set_state(protocol::NodeState::active, t); break;
      case protocol::ControllerState::completed:
      case protocol::ControllerState::tripped: set_state(protocol::NodeState::hold, t); break;
      default: set_state(protocol::NodeState::ready, t); break;
    }
  }

  integrate_to(t);
  Eigen::VectorXd c(r_);
  for (int j = 0; j < r_; ++j) c(j) = cmd.displacement_m[static_cast<std::size_t>(j)];
  actuator_.command(t, c);
  integrate_to(t + cfg_.dt_s - cfg_.sample_lead_s);  // the instant the controller reads it

  Eigen::VectorXd x, f;
  measure(t_phys_, x, f);
  if (!stuck_ && run_started_ && cfg_.faults.stuck_at_s >= 0.0 && run_time(t) >= cfg_.faults.stuck_at_s) {
    stuck_ = true;
    stuck_x_ = x;
    stuck_f_ = f;
  }
  if (stuck_) {
    x = stuck_x_;
    f = stuck_f_;
  }
  const double rt = run_time(t);
  if (run_started_ && cfg_.faults.force_offset_at_s >= 0.0 && rt >= cfg_.faults.force_offset_at_s)
    f.array() += cfg_.faults.force_offset_N;
  if (run_started_ && cfg_.faults.force_nan_at_s >= 0.0 && rt >= cfg_.faults.force_nan_at_s)
    f.setConstant(std::numeric_limits<double>::quiet_NaN());

  // A sensor that reads NaN or infinity: latch the sensor fault and FAULT, send 0 with the fault
  // flag (a non-finite value cannot be encoded), and let the controller decide (node_fault).
  bool sensor_fault = false;
  for (int j = 0; j < r_; ++j) {
    if (!std::isfinite(x(j))) {
      x(j) = 0.0;
      faults_ |= protocol::node_fault::kDisplacementSensor;
      sensor_fault = true;
    }
    if (!std::isfinite(f(j))) {
      f(j) = 0.0;
      faults_ |= protocol::node_fault::kForceSensor;
      sensor_fault = true;
    }
  }
  if (sensor_fault) {
    ++counters_.sensor_faults;
    set_state(protocol::NodeState::fault, t);
  }

  std::uint8_t mask = 0;
  for (int j = 0; j < r_; ++j) {
    const bool stroke = std::abs(x(j)) > cfg_.stroke_limit_m, force = std::abs(f(j)) > cfg_.force_limit_N;
    if (stroke) faults_ |= protocol::node_fault::kStrokeLimit;
    if (force) faults_ |= protocol::node_fault::kForceLimit;
    if (stroke || force) mask = static_cast<std::uint8_t>(mask | (1u << j));
  }
  if (mask != limit_mask_) status_due_ = true;
  limit_mask_ = mask;
  if (mask != 0) set_state(protocol::NodeState::fault, t);
  send_feedback(t, x, f, false);
}

void ActuatorNode::send_feedback(double now_s, const Eigen::VectorXd& x, const Eigen::VectorXd& f, bool command_stale) {
  protocol::Feedback fb;
  fb.counter = feedback_counter_;
  for (int j = 0; j < r_; ++j) {
    fb.displacement_m[static_cast<std::size_t>(j)] = x(j);
    fb.force_n[static_cast<std::size_t>(j)] = f(j);
  }
  fb.flags.limit_active = limit_mask_ != 0;
  fb.flags.fault = state_ == protocol::NodeState::fault;
  fb.flags.command_stale = command_stale;
  fb.limit_mask = limit_mask_;
  protocol::CanFrame frame{};
  const protocol::EncodeResult e = protocol::encode_feedback(fb, cfg_.protocol, frame);
  if (e != protocol::EncodeResult::ok && e != protocol::EncodeResult::clipped) {
    ++counters_.send_failures;  // not finite: nothing sensible to send
    return;
  }
  if (e == protocol::EncodeResult::clipped) ++counters_.feedback_clipped;
  // The counter advances for every frame the node means to send, so the controller's sequence
  // check sees drops as gaps (unless a fault freezes it or makes it jump).
  const double rt = run_started_ ? run_time(now_s) : -1.0;
  const bool frozen = cfg_.faults.counter_frozen_at_s >= 0.0 && rt >= cfg_.faults.counter_frozen_at_s;
  int advance = frozen ? 0 : 1;
  if (!counter_jumped_ && cfg_.faults.counter_jump_at_s >= 0.0 && rt >= cfg_.faults.counter_jump_at_s) {
    counter_jumped_ = true;
    advance = cfg_.faults.counter_jump_by;
  }
  feedback_counter_ = static_cast<std::uint8_t>((feedback_counter_ + advance) % protocol::SequenceTracker::kModulus);
  if (cfg_.faults.feedback_drop_rate > 0.0 && uniform_(fault_rng_) < cfg_.faults.feedback_drop_rate) {
    ++counters_.feedback_dropped;
    return;
  }
  const bool corrupt = cfg_.faults.feedback_corrupt_rate > 0.0 && uniform_(fault_rng_) < cfg_.faults.feedback_corrupt_rate;
  if (corrupt) frame.data[frame.len - 1] ^= 0x10;  // a payload bit: the CRC no longer matches
  if (silent(now_s)) ++counters_.feedback_silenced;
  if (send(frame, now_s)) {
    ++counters_.feedback_sent;
    if (corrupt) ++counters_.feedback_corrupted;  // counted only when it went out
    if (cfg_.faults.feedback_duplicate_rate > 0.0 && uniform_(fault_rng_) < cfg_.faults.feedback_duplicate_rate &&
        send(frame, now_s))
      ++counters_.feedback_duplicated;
  }
}

void ActuatorNode::send_status(double t) {
  protocol::NodeStatus st;
  st.node_id = cfg_.node_id;
  st.counter = status_counter_;
  st.state = state_;
  st.faults = faults_;
  st.limit_mask = limit_mask_;
  st.command_errors = static_cast<std::uint8_t>((counters_.command_errors + commands_.counts().lost_frames) & 0xFF);
  protocol::CanFrame f{};
  if (protocol::encode_node_status(st, cfg_.protocol.id_offset, f) == protocol::EncodeResult::ok && send(f, t))
    status_counter_ = static_cast<std::uint8_t>((status_counter_ + 1) % protocol::SequenceTracker::kModulus);
  last_status_s_ = t;
  status_due_ = false;
}

}  // namespace rths::sim
