// The CAN frame decoders on arbitrary frames: the firmware's (rths/protocol/messages.hpp), for
// every rig configuration and node, and the log decoder built on them (host_sim frame_decoder).
// Input: byte 0 = flags (bit 0 FD), bytes 1-2 = identifier (little-endian, 11 bits), the rest =
// payload (cut to a valid length). Properties: a decoder never reads past the frame and always
// answers with a defined result; a frame it accepts is exactly what the encoder makes of the
// decoded values (so no two different frames decode to the same message, and nothing in an
// accepted frame is ignored).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "frame_decoder.hpp"
#include "fuzz_check.hpp"
#include "rths/protocol/messages.hpp"

namespace {

using rths::hal::CanFrame;
namespace p = rths::protocol;

bool same_frame(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.len == b.len && a.fd == b.fd && std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
}

void check_config(const CanFrame& f, const p::Config& c) {
  p::Command cmd{};
  if (p::decode_command(f, c, cmd) == p::DecodeResult::ok) {
    CanFrame again{};
    RTHS_FUZZ_CHECK(p::encode_command(cmd, c, again) == p::EncodeResult::ok);
    RTHS_FUZZ_CHECK(same_frame(f, again));
  }
  p::Feedback fb{};
  if (p::decode_feedback(f, c, fb) == p::DecodeResult::ok) {
    CanFrame again{};
    RTHS_FUZZ_CHECK(p::encode_feedback(fb, c, again) == p::EncodeResult::ok);
    RTHS_FUZZ_CHECK(same_frame(f, again));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  CanFrame f{};
  f.fd = (data[0] & 1U) != 0;
  f.id = (static_cast<std::uint32_t>(data[1]) | (static_cast<std::uint32_t>(data[2]) << 8)) & 0x7FFU;
  std::size_t len = size - 3;
  if (len > (f.fd ? 64U : 8U)) len = f.fd ? 64U : 8U;
  while (!rths::hal::is_valid_length(static_cast<std::uint8_t>(len), f.fd)) --len;
  f.len = static_cast<std::uint8_t>(len);
  std::memcpy(f.data.data(), data + 3, len);

  for (const std::uint16_t offset : {std::uint16_t{0}, std::uint16_t{0x20}}) {
    for (std::uint8_t n = 1; n <= 3; ++n) check_config(f, p::Config{p::Profile::classic, n, p::Scaling{}, offset});
    for (std::uint8_t n = 1; n <= 8; ++n) check_config(f, p::Config{p::Profile::fd, n, p::Scaling{}, offset});

    p::ControllerStatus cs{};
    if (p::decode_controller_status(f, offset, cs) == p::DecodeResult::ok) {
      CanFrame again{};
      RTHS_FUZZ_CHECK(p::encode_controller_status(cs, offset, again) == p::EncodeResult::ok);
      RTHS_FUZZ_CHECK(same_frame(f, again));
    }
    for (std::uint8_t node = 1; node <= 15; ++node) {
      p::Heartbeat hb{};
      if (p::decode_heartbeat(f, node, offset, hb) == p::DecodeResult::ok) {
        CanFrame again{};
        RTHS_FUZZ_CHECK(p::encode_heartbeat(hb, offset, again) == p::EncodeResult::ok);
        RTHS_FUZZ_CHECK(same_frame(f, again));
      }
      p::NodeStatus ns{};
      if (node >= 2 && p::decode_node_status(f, node, offset, ns) == p::DecodeResult::ok) {
        CanFrame again{};
        RTHS_FUZZ_CHECK(p::encode_node_status(ns, offset, again) == p::EncodeResult::ok);
        RTHS_FUZZ_CHECK(same_frame(f, again));
      }
    }
    const rths::sim::DecodedMessage m = rths::sim::decode_message(f, p::Scaling{}, offset);
    RTHS_FUZZ_CHECK(p::describe(m.result) != nullptr);
    if (m.result == p::DecodeResult::ok) RTHS_FUZZ_CHECK(!m.name.empty() && m.counter >= 0 && m.counter <= 15);
  }
  return 0;
}
