#pragma once
// Decodes any rths frame from its identifier alone (for logs, where no Config is at hand): the
// per-tick identifiers tell the layout (0x100/0x101 classic 1 actuator, ... 0x106/0x107 CAN FD,
// whose actuator count is in the frame), 0x181 is the controller's status, 0x182..0x18F the nodes'
// status, 0x701..0x70F heartbeats. Integrity (CRC, counter, reserved bits) is checked by the
// firmware's own decoders. A logged frame is one of ours only as an 11-bit data frame (the protocol
// uses no other): error frames, remote frames and 29-bit identifiers are reported as what they
// are, whatever their identifier. Host code: returns strings and vectors.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "rths/hal/can_frame.hpp"
#include "rths/hal/logged_frame.hpp"
#include "rths/protocol/messages.hpp"

namespace rths::sim {

// What a logged frame is on the bus (its log flags).
enum class FrameKind : std::uint8_t { data, remote, extended, error };

struct DecodedMessage {
  FrameKind kind = FrameKind::data;
  std::string name;  // the DBC message name; "" when the identifier is not one of ours
  protocol::DecodeResult result = protocol::DecodeResult::wrong_id;
  int counter = -1;  // the 4-bit sequence counter (when decoded)
  std::vector<std::pair<std::string, double>> signals;  // DBC signal names, physical values
};

DecodedMessage decode_message(const hal::CanFrame& frame, const protocol::Scaling& scaling, std::uint16_t id_offset = 0);

// A frame of a log, by its flags first: an error frame is "ErrorFrame" (signal ErrorClass, the
// CAN_ERR_* bits), a remote frame or a 29-bit identifier has no message name; a standard data
// frame is decode_message().
DecodedMessage decode_logged_frame(const hal::LoggedFrame& frame, const protocol::Scaling& scaling,
                                   std::uint16_t id_offset = 0);

// The status word of a decoded frame in the logs' outputs: "ok", "bad_crc", ... for a data frame,
// "error_frame", "remote_frame" or "extended_id" for the others.
const char* status_name(const DecodedMessage& m);

}  // namespace rths::sim
