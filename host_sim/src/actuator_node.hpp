#pragma once
// The actuator node on the bus: the servo-hydraulic actuator (or shaking table) that carries the
// physical substructure, as rths-actuator runs it and as in-process tests run it (SITL style: the
// same class over a LoopbackCan or a SocketCAN port).
//
// Each valid command frame (received at node time t) is answered at once by one feedback frame
// with the measured actuator displacement and interface force at t + dt - sample_lead_s: the node
// behaves like a drive that samples just before the controller's next tick. The physics up to
// then are exact, because a command reaches the actuator no earlier than one tick after it is
// issued (servo_actuator.hpp), so nothing the controller sends later can act before that instant.
// With sample_lead_s = 0 the loop is, tick for tick, the offline rig-mode emulation; the bus then
// adds only its own latency to the delay.
//
// Time: node time is the caller's monotonic clock in seconds. The run (ground motion time 0)
// starts with the first command that says the controller is RUNNING; the table reproduces the
// ground motion tau(t) late, like the actuator (the specimen feels ag(t - tau)).
//
// Also: heartbeat (10 Hz) and node status (10 Hz, and at once on a change, at most 20 Hz); node
// state INIT -> READY (valid commands) -> ACTIVE (controller RUNNING) -> HOLD (controller done or
// command timeout); FAULT on a node limit or a sensor fault (a non-finite measurement: the frame
// carries 0 and the fault flag). Fault injection for the HIL and fault-matrix tests (NodeFaults).

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "rths/hal/can_port.hpp"
#include "rths/model/story.hpp"
#include "rths/protocol/messages.hpp"
#include "rths/protocol/sequence_tracker.hpp"
#include "servo_actuator.hpp"
#include "specimen.hpp"

namespace rths::sim {

struct NodeFaults {
  double feedback_drop_rate = 0.0;     // probability that a feedback frame is not sent
  double feedback_corrupt_rate = 0.0;  // probability that a feedback frame goes out with a bit flipped (bad CRC)
  double silence_at_s = -1.0;          // run time from which the node sends nothing ...
  double silence_for_s = 1e9;          // ... for this long (default: for good)
  double stuck_at_s = -1.0;            // run time from which the measured values freeze
  double restart_at_s = -1.0;          // run time of a node restart: silent for restart_for_s, then
  double restart_for_s = 0.05;         // counters and state start over (INIT); the specimen stays
  double feedback_duplicate_rate = 0.0; // probability that a feedback frame goes out twice (same counter)
  double counter_jump_at_s = -1.0;     // run time at which the feedback counter skips ...
  int counter_jump_by = 5;             // ... this many values at once (a wrong counter; nothing is lost)
  double counter_frozen_at_s = -1.0;   // run time from which the feedback counter stops advancing
  double force_nan_at_s = -1.0;        // run time from which the force sensor reads NaN (a broken sensor)
  double force_offset_at_s = -1.0;     // run time from which the force reads force_offset_N more (a
  double force_offset_N = 0.0;         // transducer fault; beyond the protocol's range it is clipped)
  std::uint32_t seed = 1;
};

struct ActuatorNodeConfig {
  protocol::Config protocol{};
  std::uint8_t node_id = protocol::kDefaultActuatorNodeId;
  double dt_s = 1.0 / 2048;  // the controller's tick (commands are due one tick after issue)
  int specimen_rk4_steps = 16;  // RK4 steps of the specimen per tick
  ActuatorModel actuator{};
  double sample_lead_s = 0.0;          // feedback sampled this long before the controller's next tick
  double displacement_noise_m = 0.0;   // standard deviation of the measurement noise
  double force_noise_N = 0.0;
  double stroke_limit_m = 0.15;        // node limits: flag LIMIT_ACTIVE, state FAULT
  double force_limit_N = 2e4;
  NodeFaults faults{};
  std::uint32_t noise_seed = 7;
};

// Empty when usable, else what is wrong.
std::string validate(const ActuatorNodeConfig& config, const std::vector<model::Story>& stories);

struct NodeCounters {
  std::uint32_t commands = 0;           // valid command frames
  std::uint32_t command_errors = 0;     // command frames that failed to decode (bad CRC, ...)
  std::uint32_t foreign_frames = 0;     // other identifiers (heartbeats, status of other nodes)
  std::uint32_t feedback_sent = 0;
  std::uint32_t feedback_dropped = 0;   // by fault injection
  std::uint32_t feedback_corrupted = 0; // by fault injection
  std::uint32_t silenced = 0;           // frames not sent because of silence or a restart
  std::uint32_t feedback_silenced = 0;  // ... of which feedback frames (their counters were used)
  std::uint32_t send_failures = 0;      // the port refused a frame
  std::uint32_t command_timeouts = 0;
  std::uint32_t restarts = 0;
  std::uint32_t feedback_duplicated = 0;  // by fault injection: extra copies sent
  std::uint32_t feedback_clipped = 0;     // feedback frames with a value saturated to its field
  std::uint32_t sensor_faults = 0;        // samples with a non-finite measurement (sent as 0, flagged)
  std::uint32_t ignored_while_restarting = 0;  // valid commands that arrived while the node rebooted
};

class ActuatorNode {
 public:
  using GroundAccel = std::function<double(double)>;  // [m/s^2] at run time t

  // Preconditions: validate(config, stories) is empty; `port` outlives the node.
  ActuatorNode(hal::CanPort& port, const std::vector<model::Story>& stories, const ActuatorNodeConfig& config,
               GroundAccel ground);
  ActuatorNode(const ActuatorNode&) = delete;
  ActuatorNode& operator=(const ActuatorNode&) = delete;

  // Handles every frame waiting on the port (rx timestamps in the port's clock are not needed:
  // `now_s` is taken as the reception time), then the timers (timeout, heartbeat, status).
  // Call it whenever frames may have arrived and at least every millisecond or so.
  void poll(double now_s);

  protocol::NodeState state() const { return state_; }
  bool running() const { return run_started_; }
  // Node time (the poll() clock) at which the run started; meaningful once running().
  double run_start_time() const { return origin_ + run_start_s_; }
  const NodeCounters& counters() const { return counters_; }
  const protocol::SequenceCounts& command_sequence() const { return commands_.counts(); }
  // The counter the next feedback frame will carry.
  std::uint8_t next_feedback_counter() const { return feedback_counter_; }
  protocol::ControllerState controller_state() const { return controller_state_; }
  const Specimen& specimen() const { return specimen_; }
  // Peak |displacement| of each physical floor since the run started.
  const Eigen::VectorXd& peak_abs_displacement() const { return peak_; }
  double physics_time() const { return origin_ + t_phys_; }

 private:
  void on_command(const protocol::Command& cmd, double now_s);
  void integrate_to(double t);
  void measure(double t, Eigen::VectorXd& x, Eigen::VectorXd& f) const;
  void send_feedback(double now_s, const Eigen::VectorXd& x, const Eigen::VectorXd& f, bool command_stale);
  void send_status(double now_s);
  bool silent(double now_s) const;
  bool send(const protocol::CanFrame& frame, double now_s);
  void set_state(protocol::NodeState s, double now_s);
  double ground_on_table(double t_local) const;
  double run_time(double t_local) const { return t_local - run_start_s_; }
  void restart(double now_s);

  hal::CanPort& port_;
  ActuatorNodeConfig cfg_;
  GroundAccel ground_;
  Specimen specimen_;
  ServoActuator actuator_;
  int r_;
  double origin_ = 0.0;  // node time of the first poll: the physics' local time 0
  double t_phys_ = 0.0;  // local time the physics have been integrated to
  bool started_ = false, run_started_ = false;
  double run_start_s_ = 0.0, last_command_s_ = 0.0, last_heartbeat_s_ = -1.0, last_status_s_ = -1.0;
  bool status_due_ = true;
  protocol::NodeState state_ = protocol::NodeState::init;
  protocol::ControllerState controller_state_ = protocol::ControllerState::idle;
  std::uint16_t faults_ = 0;
  std::uint8_t limit_mask_ = 0;
  protocol::SequenceTracker commands_;
  std::uint8_t feedback_counter_ = 0, heartbeat_counter_ = 0, status_counter_ = 0;
  bool timed_out_ = false, restarted_ = false, counter_jumped_ = false;
  Eigen::VectorXd stuck_x_, stuck_f_;
  bool stuck_ = false;
  Eigen::VectorXd peak_;
  NodeCounters counters_{};
  mutable std::mt19937 noise_rng_;
  std::mt19937 fault_rng_;
  mutable std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace rths::sim
