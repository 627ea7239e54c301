#pragma once
// Identifiers, bit layouts and timing of the rths CAN protocol (docs/protocol.md is the prose
// version; firmware/protocol/rths.dbc the tool version, checked against message_specs() by
// tests/unit/test_protocol_layout.cpp).
//
// Bit numbering is the DBC "Intel" (little-endian, @1) convention: bit b of a frame is bit
// (b % 8) of byte (b / 8); a field's start is its least significant bit, and a field spanning
// bytes continues in the next byte's low bits. Signed fields are two's complement.

#include <cstdint>
#include <span>

namespace rths::protocol {

inline constexpr std::uint8_t kProtocolVersion = 1;

// ---- identifiers (11-bit, before the rig offset) ------------------------------------------
// Lower identifier = higher bus priority: per-tick frames first, status, heartbeats last.
namespace ids {
inline constexpr std::uint32_t kCommand1 = 0x100;   // classic, 1 actuator
inline constexpr std::uint32_t kFeedback1 = 0x101;
inline constexpr std::uint32_t kCommand2 = 0x102;   // classic, 2 actuators
inline constexpr std::uint32_t kFeedback2 = 0x103;
inline constexpr std::uint32_t kCommand3 = 0x104;   // classic, 3 actuators
inline constexpr std::uint32_t kFeedback3 = 0x105;
inline constexpr std::uint32_t kCommandFd = 0x106;  // CAN FD, 1..8 actuators
inline constexpr std::uint32_t kFeedbackFd = 0x107;
inline constexpr std::uint32_t kStatusBase = 0x180;     // + node id
inline constexpr std::uint32_t kHeartbeatBase = 0x700;  // + node id
}  // namespace ids

// Node ids 1..15. The controller is node 1; the (single) actuator node that closes the per-tick
// loop is node 2 by default; further nodes (3..15) may send heartbeats and node status.
inline constexpr std::uint8_t kControllerNodeId = 1;
inline constexpr std::uint8_t kDefaultActuatorNodeId = 2;
inline constexpr std::uint8_t kMaxNodeId = 15;

// Rig offset added to every identifier so that rigs can share a bus: 0x000, 0x020, 0x040 or
// 0x060 (rig 0..3). Per-tick IDs of all rigs stay below all status IDs, status below heartbeats.
inline constexpr std::uint16_t kIdOffsetStep = 0x20;
inline constexpr std::uint16_t kMaxIdOffset = 0x60;
constexpr bool is_valid_id_offset(std::uint16_t offset) {
  return offset % kIdOffsetStep == 0 && offset <= kMaxIdOffset;
}

// The data ID folded into a frame's CRC: the identifier on the bus (offset included) in bits
// 0..10 and the protocol version in bits 11..15. A frame built for another identifier, another
// rig or another protocol version fails the CRC check.
constexpr std::uint16_t data_id(std::uint32_t can_id) {
  return static_cast<std::uint16_t>((can_id & 0x7FFU) | (std::uint32_t{kProtocolVersion} << 11));
}

// ---- fields ------------------------------------------------------------------------------
struct Field {
  std::uint16_t start;  // LSB position, Intel numbering
  std::uint8_t length;  // bits
  bool is_signed;
};

inline constexpr std::uint8_t kMaxClassicActuators = 3;
inline constexpr std::uint8_t kMaxFdActuators = 8;

namespace layout {
// Common to every classic frame (E2E profile 1 positions): CRC in byte 0, counter in the low
// nibble of byte 1.
inline constexpr Field kCrc8{0, 8, false};
inline constexpr Field kCounter{8, 4, false};

// Command, classic, N = 1..3 actuators: DLC 2 + 2 N.
inline constexpr Field kCmdControllerState{12, 3, false};
inline constexpr Field kCmdReserved{15, 1, false};
constexpr Field cmd_displacement(unsigned i) { return {static_cast<std::uint16_t>(16 + 16 * i), 16, true}; }
constexpr std::uint8_t command_length(unsigned actuators) { return static_cast<std::uint8_t>(2 + 2 * actuators); }

// Feedback, classic, 1 actuator: DLC 6.
inline constexpr std::uint8_t kFeedback1Length = 6;
inline constexpr Field kFb1LimitActive{12, 1, false};
inline constexpr Field kFb1Fault{13, 1, false};
inline constexpr Field kFb1CommandStale{14, 1, false};
inline constexpr Field kFb1Reserved{15, 1, false};
inline constexpr Field kFb1Displacement{16, 16, true};
inline constexpr Field kFb1Force{32, 16, true};

// Feedback, classic, 2 actuators: DLC 8. Displacement multiplexed: mux = counter % 2 selects
// actuator 1 (0) or 2 (1).
inline constexpr std::uint8_t kFeedback2Length = 8;
inline constexpr Field kFb2Mux{12, 1, false};
inline constexpr Field kFb2LimitActive{13, 1, false};
inline constexpr Field kFb2Fault{14, 1, false};
inline constexpr Field kFb2CommandStale{15, 1, false};
constexpr Field fb2_force(unsigned i) { return {static_cast<std::uint16_t>(16 + 16 * i), 16, true}; }
inline constexpr Field kFb2Displacement{48, 16, true};

// Feedback, classic, 3 actuators: DLC 8. Forces 13 bit (LSB * 8); mux = counter % 4 selects the
// 11-bit slot: 0..2 displacement of actuator 1..3 (LSB * 32), 3 node flags.
inline constexpr std::uint8_t kFeedback3Length = 8;
inline constexpr Field kFb3Mux{12, 2, false};
constexpr Field fb3_force(unsigned i) { return {static_cast<std::uint16_t>(14 + 13 * i), 13, true}; }
inline constexpr Field kFb3Displacement{53, 11, true};  // mux 0, 1, 2
inline constexpr Field kFb3LimitActive{53, 1, false};   // mux 3
inline constexpr Field kFb3Fault{54, 1, false};         // mux 3
inline constexpr Field kFb3CommandStale{55, 1, false};  // mux 3
inline constexpr Field kFb3LimitMask{56, 3, false};     // mux 3, bit i: actuator i+1
inline constexpr Field kFb3Reserved{59, 5, false};      // mux 3
inline constexpr std::uint8_t kFb3StatusSlot = 3;
inline constexpr unsigned kFb3ForceShift = 3;         // 13-bit force LSB = force_lsb * 2^3
inline constexpr unsigned kFb3DisplacementShift = 5;  // 11-bit displacement LSB = lsb * 2^5

// CAN FD frames: CRC-16 in bytes 0..1 (low byte first), counter in the low nibble of byte 2.
inline constexpr Field kCrc16{0, 16, false};
inline constexpr Field kFdCounter{16, 4, false};
inline constexpr Field kFdActuatorCount{24, 8, false};

// Command, CAN FD: DLC 20, always 8 displacement slots; slots >= actuator count are zero.
inline constexpr std::uint8_t kCommandFdLength = 20;
inline constexpr Field kFdCmdControllerState{20, 3, false};
inline constexpr Field kFdCmdReserved{23, 1, false};
constexpr Field fd_cmd_displacement(unsigned i) { return {static_cast<std::uint16_t>(32 + 16 * i), 16, true}; }

// Feedback, CAN FD: DLC 48; displacement and force of every actuator every tick, 16 bit.
inline constexpr std::uint8_t kFeedbackFdLength = 48;
inline constexpr Field kFdFbLimitActive{20, 1, false};
inline constexpr Field kFdFbFault{21, 1, false};
inline constexpr Field kFdFbCommandStale{22, 1, false};
inline constexpr Field kFdFbReserved{23, 1, false};
inline constexpr Field kFdFbLimitMask{32, 8, false};
inline constexpr Field kFdFbReserved2{40, 8, false};
constexpr Field fd_fb_displacement(unsigned i) { return {static_cast<std::uint16_t>(48 + 16 * i), 16, true}; }
constexpr Field fd_fb_force(unsigned i) { return {static_cast<std::uint16_t>(176 + 16 * i), 16, true}; }
inline constexpr std::uint16_t kFdFbReservedTailStart = 304;  // bytes 38..47 are zero

// Heartbeat: DLC 2.
inline constexpr std::uint8_t kHeartbeatLength = 2;
inline constexpr Field kHbState{12, 4, false};

// Controller status (node 1): DLC 4.
inline constexpr std::uint8_t kControllerStatusLength = 4;
inline constexpr Field kCsState{12, 3, false};
inline constexpr Field kCsReserved{15, 1, false};
inline constexpr Field kCsTripReason{16, 8, false};
inline constexpr Field kCsTripActuator{24, 8, false};

// Actuator node status (nodes 2..15): DLC 6.
inline constexpr std::uint8_t kNodeStatusLength = 6;
inline constexpr Field kNsState{12, 4, false};
inline constexpr Field kNsFaults{16, 16, false};
inline constexpr Field kNsLimitMask{32, 8, false};
inline constexpr Field kNsCommandErrors{40, 8, false};
}  // namespace layout

// ---- timing (docs/protocol.md, "Timing") --------------------------------------------------
namespace timing {
inline constexpr unsigned kTickRateHz = 2048;
// The controller treats feedback as stale once this many consecutive ticks passed without a
// valid feedback frame (1.46 ms at 2048 Hz); the reaction is the safety document's.
inline constexpr unsigned kFeedbackStaleTicks = 3;
// The actuator node holds position once this many consecutive ticks passed without a valid
// command frame (1.95 ms).
inline constexpr unsigned kCommandTimeoutTicks = 4;
inline constexpr unsigned kHeartbeatPeriodMs = 100;
inline constexpr unsigned kHeartbeatTimeoutMs = 350;  // 3 periods + 50 ms jitter allowance
inline constexpr unsigned kStatusPeriodMs = 100;      // and on every change,
inline constexpr unsigned kStatusMinSpacingMs = 50;   // but never closer than this
}  // namespace timing

// ---- bus load (docs/protocol.md, "Bus load") ---------------------------------------------
namespace bus_load {
// Worst-case length in bits of a classic data frame with an 11-bit identifier and `dlc` data
// bytes, stuff bits included, from start of frame to the end of the end-of-frame field:
// 8 dlc + 44 + floor((34 + 8 dlc - 1) / 4). The 3-bit interframe space is not included.
constexpr unsigned classic_frame_bits(unsigned dlc) { return 8 * dlc + 44 + (34 + 8 * dlc - 1) / 4; }
inline constexpr unsigned kInterframeSpaceBits = 3;
inline constexpr unsigned kClassicBitRate = 1000000;
}  // namespace bus_load

// ---- machine-readable description (for the DBC consistency test and tools) -----------------
enum class Quantity : std::uint8_t { raw, displacement, force };

struct SignalSpec {
  const char* name;      // DBC signal name
  Field field;
  Quantity quantity;     // raw: factor 1; otherwise factor = default LSB * 2^lsb_shift
  std::int8_t lsb_shift;
  std::int8_t mux;       // -1: not multiplexed; -2: the multiplexor; >= 0: multiplexed value
};

struct MessageSpec {
  const char* name;  // DBC message name
  std::uint32_t id;  // offset 0; status and heartbeat for the default node ids
  std::uint8_t length;
  bool fd;
  std::span<const SignalSpec> signals;
};

// Every message of the protocol, as the DBC must describe it. Static storage.
std::span<const MessageSpec> message_specs();

}  // namespace rths::protocol
