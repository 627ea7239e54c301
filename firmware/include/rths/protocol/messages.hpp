#pragma once
// Encode and decode every message of the rths CAN protocol (layouts: layout.hpp and
// docs/protocol.md).
//
// All functions are allocation-free, exception-free and reentrant; each costs one table-driven
// CRC pass over the frame's bytes plus a loop step per field bit (a few hundred instructions for
// a classic frame).
//
// Encoders write the whole CanFrame (bytes past len zeroed) and return EncodeResult::ok or
// ::clipped; on any other result the frame is left unchanged and must not be sent.
// Decoders check, in this order, and return the first failure:
//   1. frame.id is the expected identifier (offset included)            else wrong_id
//   2. frame.fd matches the profile                                      else wrong_format
//   3. frame.len is the message's length                                 else wrong_length
//   4. the E2E CRC over data ID and payload matches                      else bad_crc
//   5. the multiplexor agrees with the counter (classic 2 and 3)         else bad_mux
//   6. enum values known, reserved bits zero, actuator count matches      else bad_value
// (bad_config before all of them when the Config itself is invalid). The output is written
// only on DecodeResult::ok.

#include <array>
#include <cstdint>

#include "rths/protocol/can_frame.hpp"
#include "rths/protocol/layout.hpp"
#include "rths/protocol/scaling.hpp"

namespace rths::protocol {

// Controller state machine (docs/protocol.md; the transitions belong to the safety document).
enum class ControllerState : std::uint8_t { idle = 0, armed = 1, running = 2, completed = 3, tripped = 4 };

// Actuator node state.
//   init: starting up, hydraulics off; ready: pressure on, not following commands;
//   active: following the command frames; hold: holding position (own limit, command timeout,
//   controller not RUNNING); fault: see fault bits, needs operator reset.
enum class NodeState : std::uint8_t { init = 0, ready = 1, active = 2, hold = 3, fault = 4 };

// Why the controller tripped (ControllerStatus). Codes are stable; new ones are appended.
enum class TripReason : std::uint8_t {
  none = 0,
  operator_stop = 1,
  delay_limit = 2,          // estimated loop delay reached the limit artifact's threshold
  stroke_limit = 3,         // controller's stroke monitor
  force_limit = 4,
  feedback_stale = 5,       // no valid feedback for kFeedbackStaleTicks
  feedback_integrity = 6,   // too many bad-CRC / lost feedback frames
  node_fault = 7,           // node reported fault or limit
  heartbeat_lost = 8,
  numerical = 9,            // non-finite or diverging numerical substructure
  command_saturated = 10,   // a command had to be clipped to the field range
  internal = 11,            // watchdog, overrun, assertion
  energy_injection = 12,    // the interface kept injecting energy (docs/safety.md)
  ground_motion = 13,       // the streamed ground motion ran dry (underruns)
  bus_off = 14,             // the controller's CAN controller went bus-off
  velocity_limit = 15,      // the next command broke the command envelope's velocity limit
  acceleration_limit = 16,  // ... its acceleration limit
  instability = 17,         // high-frequency growth of command - target (chatter)
  frozen_sensor = 18,       // a measured displacement froze while its command moved
};
inline constexpr std::uint8_t kMaxTripReason = 18;

// Actuator node fault bits (NodeStatus::faults).
namespace node_fault {
inline constexpr std::uint16_t kEmergencyStop = 1U << 0;
inline constexpr std::uint16_t kHydraulicPressure = 1U << 1;
inline constexpr std::uint16_t kInterlock = 1U << 2;
inline constexpr std::uint16_t kServoValve = 1U << 3;
inline constexpr std::uint16_t kDisplacementSensor = 1U << 4;
inline constexpr std::uint16_t kForceSensor = 1U << 5;
inline constexpr std::uint16_t kStrokeLimit = 1U << 6;
inline constexpr std::uint16_t kForceLimit = 1U << 7;
inline constexpr std::uint16_t kCommandTimeout = 1U << 8;
inline constexpr std::uint16_t kCommandIntegrity = 1U << 9;  // bad CRC / lost command frames
inline constexpr std::uint16_t kInternal = 1U << 10;
}  // namespace node_fault

enum class Profile : std::uint8_t { classic, fd };

// Rig configuration, identical on the controller and the actuator node.
struct Config {
  Profile profile = Profile::classic;
  std::uint8_t actuator_count = 1;  // classic 1..3, FD 1..8
  Scaling scaling{};
  std::uint16_t id_offset = 0;      // is_valid_id_offset
};

bool is_valid(const Config& config);
std::uint32_t command_id(const Config& config);   // identifier on the bus, offset included
std::uint32_t feedback_id(const Config& config);
std::uint8_t command_length(const Config& config);
std::uint8_t feedback_length(const Config& config);
// Number of ticks after which every displacement has been carried once: 1 (classic 1, FD),
// 2 (classic 2), 4 (classic 3; the 4th slot carries the node flags).
unsigned displacement_cycle(const Config& config);

// The largest magnitudes a feedback frame's fields can carry (field_max x LSB of the layout in
// use). The encoder saturates larger values to them, so a decoded value whose magnitude reaches
// them is "at least this much": the receiver cannot know the true value (docs/safety.md).
// Precondition: is_valid(config). Cost: O(1).
struct FeedbackRange {
  double force_n;
  double displacement_m;
};
FeedbackRange feedback_range(const Config& config);
// True when a decoded feedback value is at the edge of its field (|value| >= the range above).
inline bool at_range_edge(double value, double range) { return !(value < range && value > -range); }

enum class EncodeResult : std::uint8_t {
  ok,
  clipped,       // frame written; at least one value saturated to its field range
  not_finite,    // a value was NaN or infinite; no frame
  bad_argument,  // counter > 15, unknown enum value, node id out of range or invalid Config; no frame
};

enum class DecodeResult : std::uint8_t {
  ok,
  wrong_id,
  wrong_format,  // classic frame where FD expected or vice versa
  wrong_length,
  bad_crc,
  bad_mux,       // multiplexor does not match the counter
  bad_value,     // unknown enum value, reserved bit set, actuator count mismatch
  bad_config,
};

// One sentence for operators and logs. Never null; static storage.
const char* describe(EncodeResult result);
const char* describe(DecodeResult result);

// Node -> controller flags, every tick (classic 3: every 4th tick, in the status slot).
struct NodeFlags {
  bool limit_active = false;   // one of the node's own stroke/force limits is engaged
  bool fault = false;          // node in NodeState::fault
  bool command_stale = false;  // this tick's command frame was missing or rejected
};

// Controller -> actuator node, one per tick.
struct Command {
  std::uint8_t counter = 0;  // 0..15
  ControllerState controller_state = ControllerState::idle;
  std::array<double, kMaxFdActuators> displacement_m{};  // [0, actuator_count) used
};

// Actuator node -> controller, one per tick.
struct Feedback {
  std::uint8_t counter = 0;  // 0..15
  std::array<double, kMaxFdActuators> force_n{};
  // Encode: the sender fills all; the frame carries those the layout selects for this counter.
  // Decode: only entries whose bit is set in displacement_mask were carried (others are 0).
  std::array<double, kMaxFdActuators> displacement_m{};
  std::uint8_t displacement_mask = 0;  // decode output; ignored by the encoder
  // Decode: false in classic 3 displacement slots (counter % 4 != 3), where no flags travel.
  bool flags_present = true;
  NodeFlags flags{};
  std::uint8_t limit_mask = 0;  // bit i: actuator i+1 at a limit; classic 3 status slot and FD only
};

struct Heartbeat {
  std::uint8_t node_id = kControllerNodeId;  // 1..15
  std::uint8_t counter = 0;
  // ControllerState value for node 1, NodeState value for the other nodes.
  std::uint8_t state = 0;
};

struct ControllerStatus {
  std::uint8_t counter = 0;
  ControllerState state = ControllerState::idle;
  TripReason trip_reason = TripReason::none;
  std::uint8_t trip_actuator = 0;  // 1..8 when the trip concerns one actuator, else 0
};

struct NodeStatus {
  std::uint8_t node_id = kDefaultActuatorNodeId;  // 2..15
  std::uint8_t counter = 0;
  NodeState state = NodeState::init;
  std::uint16_t faults = 0;          // node_fault bits
  std::uint8_t limit_mask = 0;       // bit i: actuator i+1 at a limit
  std::uint8_t command_errors = 0;   // bad-CRC + lost command frames seen, wraps at 256
};

// Per-tick frames. The Config selects layout, identifier and scaling.
EncodeResult encode_command(const Command& command, const Config& config, CanFrame& out);
DecodeResult decode_command(const CanFrame& frame, const Config& config, Command& out);
EncodeResult encode_feedback(const Feedback& feedback, const Config& config, CanFrame& out);
DecodeResult decode_feedback(const CanFrame& frame, const Config& config, Feedback& out);

// Heartbeat 0x700 + node id + offset; classic frame on both profiles.
EncodeResult encode_heartbeat(const Heartbeat& heartbeat, std::uint16_t id_offset, CanFrame& out);
DecodeResult decode_heartbeat(const CanFrame& frame, std::uint8_t node_id, std::uint16_t id_offset,
                              Heartbeat& out);

// Status 0x180 + node id + offset; classic frames on both profiles. Controller: node 1.
EncodeResult encode_controller_status(const ControllerStatus& status, std::uint16_t id_offset, CanFrame& out);
DecodeResult decode_controller_status(const CanFrame& frame, std::uint16_t id_offset, ControllerStatus& out);
EncodeResult encode_node_status(const NodeStatus& status, std::uint16_t id_offset, CanFrame& out);
DecodeResult decode_node_status(const CanFrame& frame, std::uint8_t node_id, std::uint16_t id_offset,
                                NodeStatus& out);

}  // namespace rths::protocol
