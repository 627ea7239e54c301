#pragma once
// The controller on the bus: one tick through a HAL CAN port with the rths protocol.
//
//   tick(ground, ...): while RUNNING, ends the run (Controller::finish()) once the ground source's
//            record has ended, and otherwise takes its next sample; then the steps below.
//   tick(ag, ...): the same with the ground acceleration given by the caller (no record end).
//   Both:    drain the receive queue (keep the newest valid feedback frame, count the rest),
//            check its sequence counter, run the bus-level protections below, tick the
//            Controller with it (fresh only if a valid new frame arrived), encode and send the
//            command frame, and at 10 Hz the heartbeat and at 20 Hz the status frame.
// Multiplexed layouts (classic, 2-3 actuators) carry some displacements only every few ticks:
// the last value received for each actuator is kept. A frame that fails to decode (bad CRC,
// wrong length, wrong multiplexor ...) is counted and ignored; the controller's stale-feedback
// watchdog reacts when no valid frame has arrived for stale_feedback_ticks.
// Bus-level protections (docs/safety.md, "Fault matrix"), each a Controller::fault() trip:
//   - a frame whose counter repeats the previous one is a duplicate, or comes from a sender that
//     stopped counting: it is counted (feedback_sequence().repeated) and not used, so a frozen
//     counter ends in stale_feedback;
//   - the node's fault flag in a feedback frame: node_fault;
//   - a force or displacement at the edge of its field (protocol::feedback_range: the sender
//     clipped it, the true value is unknown): force_limit / stroke_limit;
//   - the port reports bus-off: bus_off, on the first tick that sees it.
// No heap; Cost: O(frames received + R) per tick plus the controller's tick.

#include <cstdint>

#include "rths/control/controller.hpp"
#include "rths/control/ground_source.hpp"
#include "rths/hal/can_port.hpp"
#include "rths/protocol/messages.hpp"
#include "rths/protocol/sequence_tracker.hpp"

namespace rths::control {

inline protocol::TripReason to_protocol(TripReason r) {
  switch (r) {
    case TripReason::none: return protocol::TripReason::none;
    case TripReason::delay_limit: return protocol::TripReason::delay_limit;
    case TripReason::energy_injection: return protocol::TripReason::energy_injection;
    case TripReason::stroke_limit: return protocol::TripReason::stroke_limit;
    case TripReason::force_limit: return protocol::TripReason::force_limit;
    case TripReason::not_finite: return protocol::TripReason::numerical;
    case TripReason::stale_feedback: return protocol::TripReason::feedback_stale;
    case TripReason::deadline_overrun: return protocol::TripReason::internal;
    case TripReason::operator_stop: return protocol::TripReason::operator_stop;
    case TripReason::ground_motion_underrun: return protocol::TripReason::ground_motion;
    case TripReason::node_fault: return protocol::TripReason::node_fault;
    case TripReason::bus_off: return protocol::TripReason::bus_off;
    case TripReason::velocity_limit: return protocol::TripReason::velocity_limit;
    case TripReason::acceleration_limit: return protocol::TripReason::acceleration_limit;
    case TripReason::instability: return protocol::TripReason::instability;
    case TripReason::frozen_sensor: return protocol::TripReason::frozen_sensor;
  }
  return protocol::TripReason::internal;
}

inline protocol::ControllerState to_protocol(State s) { return static_cast<protocol::ControllerState>(static_cast<std::uint8_t>(s)); }

struct NodeCounters {
  protocol::DecodeCounts feedback_decode{};
  std::uint32_t foreign_frames = 0;      // other identifiers on the bus (ignored)
  std::uint32_t superseded_feedback = 0; // valid frames replaced by a newer one in the same tick
  std::uint32_t repeated_ignored = 0;    // valid frames not used because their counter repeated
  std::uint32_t node_fault_frames = 0;   // valid frames with the node's fault flag set
  std::uint32_t range_edge_frames = 0;   // valid frames with a value at the edge of its field
  std::uint32_t bus_off_ticks = 0;       // ticks on which the port reported bus-off
  std::uint32_t send_failures = 0;       // command / heartbeat / status frames the port refused
  std::uint32_t command_clipped = 0;     // commands saturated to the field range
};

template <int N, int R, typename Scalar, int HistoryCapacity = 256>
class ControllerNode {
 public:
  using Ctl = Controller<N, R, Scalar, HistoryCapacity>;

  // Preconditions: config.actuator_count == R and protocol::is_valid(config); `port` outlives this.
  ControllerNode(hal::CanPort& port, const protocol::Config& config, double dt_s)
      : port_(port), cfg_(config), dt_(dt_s), range_(protocol::feedback_range(config)) {
    RTHS_EXPECT(config.actuator_count == R);
  }
  ControllerNode(const ControllerNode&) = delete;
  ControllerNode& operator=(const ControllerNode&) = delete;

  Ctl& controller() { return ctl_; }
  const NodeCounters& counters() const { return counters_; }
  const protocol::SequenceCounts& feedback_sequence() const { return sequence_.counts(); }
  const protocol::SequenceTracker& feedback_sequence_tracker() const { return sequence_; }
  // Receive timestamp (the port's monotonic clock) of the newest valid feedback frame, and
  // whether the last tick had one (for command-to-feedback latency statistics).
  std::uint64_t last_feedback_timestamp_ns() const { return last_feedback_ns_; }
  bool last_tick_had_feedback() const { return input_.feedback_fresh; }
  // What the last tick gave the controller: the newest decoded feedback per actuator (a frame
  // whose counter repeats is ignored), the ground sample, the tick's duration.
  const TickInput<R>& last_input() const { return input_; }

  // Precondition: `ground` is the same source for the whole run (it is read in tick order).
  TickOutput<R> tick(GroundSource& ground, double last_tick_duration_s) {
    GroundSample g{0.0, true};
    if (ctl_.state() == State::running) {
      const double t = ctl_.time_s();  // run time of the step this tick computes
      if (ground.ended(t)) {
        ctl_.finish();
      } else {
        g = ground.next(t);
      }
    }
    return step(g, last_tick_duration_s);
  }

  TickOutput<R> tick(double ground_accel_mps2, double last_tick_duration_s) {
    return step(GroundSample{ground_accel_mps2, true}, last_tick_duration_s);
  }

 private:
  TickOutput<R> step(const GroundSample& ground, double last_tick_duration_s) {
    bool fresh = false;
    TripReason fault = TripReason::none;  // a bus-level protection that fired this tick
    hal::ReceivedFrame rx;
    while (port_.receive(rx) == hal::CanStatus::ok) {
      if (rx.frame.id != protocol::feedback_id(cfg_)) {
        ++counters_.foreign_frames;  // heartbeats, node status: for the log and the operator
        continue;
      }
      protocol::Feedback fb;
      const protocol::DecodeResult d = protocol::decode_feedback(rx.frame, cfg_, fb);
      counters_.feedback_decode.count(d);
      if (d != protocol::DecodeResult::ok) continue;
      if (sequence_.update(fb.counter).status == protocol::SequenceStatus::repeated) {
        ++counters_.repeated_ignored;
        continue;
      }
      if (fresh) ++counters_.superseded_feedback;
      fresh = true;
      last_feedback_ns_ = rx.timestamp_ns;
      bool edge = false;
      for (int j = 0; j < R; ++j) {
        const auto i = static_cast<std::size_t>(j);
        input_.measured_force_N(j) = fb.force_n[i];
        if (protocol::at_range_edge(fb.force_n[i], range_.force_n)) {
          edge = true;
          fault = TripReason::force_limit;
        }
        if (fb.displacement_mask & (1u << j)) {
          input_.measured_displacement_m(j) = fb.displacement_m[i];
          if (protocol::at_range_edge(fb.displacement_m[i], range_.displacement_m)) {
            edge = true;
            fault = TripReason::stroke_limit;
          }
        }
      }
      if (edge) ++counters_.range_edge_frames;
      if (fb.flags_present && fb.flags.fault) {
        ++counters_.node_fault_frames;
        fault = TripReason::node_fault;
      }
    }
    if (port_.bus_state() == hal::BusState::bus_off) {
      ++counters_.bus_off_ticks;
      fault = TripReason::bus_off;
    }
    ctl_.fault(fault);  // no-op unless RUNNING and a protection fired
    input_.feedback_fresh = fresh;
    input_.ground_accel_mps2 = ground.accel_mps2;
    input_.ground_fresh = ground.fresh;
    input_.last_tick_duration_s = last_tick_duration_s;
    const TickOutput<R> out = ctl_.tick(input_);

    protocol::Command cmd;
    cmd.counter = counter_;
    cmd.controller_state = to_protocol(out.state);
    for (int j = 0; j < R; ++j) cmd.displacement_m[static_cast<std::size_t>(j)] = out.command_m(j);
    send(protocol::encode_command(cmd, cfg_, frame_));
    counter_ = static_cast<std::uint8_t>((counter_ + 1) % protocol::SequenceTracker::kModulus);

    ++ticks_;
    if (ticks_ % every(0.1) == 0) {
      protocol::Heartbeat hb;
      hb.counter = heartbeat_counter_++ % protocol::SequenceTracker::kModulus;
      hb.state = static_cast<std::uint8_t>(to_protocol(out.state));
      send(protocol::encode_heartbeat(hb, cfg_.id_offset, frame_));
    }
    if (ticks_ % every(0.05) == 0) {
      protocol::ControllerStatus st;
      st.counter = status_counter_++ % protocol::SequenceTracker::kModulus;
      st.state = to_protocol(out.state);
      st.trip_reason = to_protocol(out.trip_reason);
      st.trip_actuator = ctl_.trip_actuator() >= 0 ? static_cast<std::uint8_t>(ctl_.trip_actuator() + 1) : 0;
      send(protocol::encode_controller_status(st, cfg_.id_offset, frame_));
    }
    return out;
  }

  long every(double period_s) const {
    const long n = static_cast<long>(period_s / dt_ + 0.5);
    return n < 1 ? 1 : n;
  }
  void send(protocol::EncodeResult e) {
    if (e == protocol::EncodeResult::clipped) ++counters_.command_clipped;
    if (e != protocol::EncodeResult::ok && e != protocol::EncodeResult::clipped) {
      ++counters_.send_failures;
      return;
    }
    if (port_.send(frame_) != hal::CanStatus::ok) ++counters_.send_failures;
  }

  hal::CanPort& port_;
  protocol::Config cfg_;
  double dt_;
  protocol::FeedbackRange range_;
  Ctl ctl_;
  TickInput<R> input_{};
  protocol::CanFrame frame_{};
  protocol::SequenceTracker sequence_;
  NodeCounters counters_{};
  std::uint8_t counter_ = 0, heartbeat_counter_ = 0, status_counter_ = 0;
  long ticks_ = 0;
  std::uint64_t last_feedback_ns_ = 0;
};

}  // namespace rths::control
