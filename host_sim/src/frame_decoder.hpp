#pragma once
// Decodes any rths frame from its identifier alone (for logs, where no Config is at hand): the
// per-tick identifiers tell the layout (0x100/0x101 classic 1 actuator, ... 0x106/0x107 CAN FD,
// whose actuator count is in the frame), 0x181 is the controller's status, 0x182..0x18F the nodes'
// status, 0x701..0x70F heartbeats. Integrity (CRC, counter, reserved bits) is checked by the
// firmware's own decoders. Host code: returns strings and vectors.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "rths/hal/can_frame.hpp"
#include "rths/protocol/messages.hpp"

namespace rths::sim {

struct DecodedMessage {
  std::string name;  // the DBC message name; "" when the identifier is not one of ours
  protocol::DecodeResult result = protocol::DecodeResult::wrong_id;
  int counter = -1;  // the 4-bit sequence counter (when decoded)
  std::vector<std::pair<std::string, double>> signals;  // DBC signal names, physical values
};

DecodedMessage decode_message(const hal::CanFrame& frame, const protocol::Scaling& scaling, std::uint16_t id_offset = 0);

}  // namespace rths::sim
