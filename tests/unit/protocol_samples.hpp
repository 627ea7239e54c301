#pragma once
// Sample configurations and frames for the CAN protocol tests (test_protocol_*.cpp), and the frame
// edits they make: resealing the CRC, setting and flipping bits; every frame kind with its decoder.
#include <array>
#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "rths/protocol/can_frame.hpp"
#include "rths/protocol/crc16.hpp"
#include "rths/protocol/crc8.hpp"
#include "rths/protocol/layout.hpp"
#include "rths/protocol/messages.hpp"
#include "rths/protocol/scaling.hpp"
#include "rths/protocol/sequence_tracker.hpp"

// CppUTest last (and this header last in a test file): its leak-detector macros redefine `new`.
#include <CppUTest/TestHarness.h>

namespace rths::test {

using namespace rths::protocol;

inline constexpr double kD = 5.0e-6;  // default displacement LSB
inline constexpr double kF = 0.5;     // default force LSB

inline std::span<const std::uint8_t> bytes_of(const char* s) {
  return {reinterpret_cast<const std::uint8_t*>(s), std::strlen(s)};
}

inline Config config(Profile profile, std::uint8_t actuators, std::uint16_t offset = 0) {
  Config c;
  c.profile = profile;
  c.actuator_count = actuators;
  c.id_offset = offset;
  return c;
}

// Recomputes the E2E CRC after a test changed a frame on purpose.
inline void reseal(CanFrame& f) {
  const std::uint16_t id = data_id(f.id);
  if (f.fd) {
    const std::uint16_t crc = e2e_crc16(id, std::span<const std::uint8_t>(f.data.data() + 2, f.len - 2U));
    f.data[0] = static_cast<std::uint8_t>(crc & 0xFF);
    f.data[1] = static_cast<std::uint8_t>(crc >> 8);
  } else {
    f.data[0] = e2e_crc8(id, std::span<const std::uint8_t>(f.data.data() + 1, f.len - 1U));
  }
}

inline void set_bit(CanFrame& f, unsigned bit, bool value) {
  const auto mask = static_cast<std::uint8_t>(1U << (bit % 8));
  f.data[bit / 8] = static_cast<std::uint8_t>(value ? (f.data[bit / 8] | mask) : (f.data[bit / 8] & ~mask));
}

inline void flip_bit(CanFrame& f, unsigned bit) { f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1U << (bit % 8))); }

inline Command sample_command(std::uint8_t counter, unsigned n) {
  Command c;
  c.counter = counter;
  c.controller_state = ControllerState::running;
  for (unsigned i = 0; i < n; ++i) c.displacement_m[i] = 0.0123 * (i % 2 == 0 ? 1.0 : -1.0) + 0.001 * i;
  return c;
}

inline Feedback sample_feedback(std::uint8_t counter, unsigned n) {
  Feedback fb;
  fb.counter = counter;
  for (unsigned i = 0; i < n; ++i) {
    fb.displacement_m[i] = -0.0456 + 0.0101 * i;
    fb.force_n[i] = 1234.5 - 987.0 * i;
  }
  fb.flags.limit_active = true;
  fb.flags.command_stale = true;
  return fb;
}

// Every frame kind with the decoder that must accept it.
struct Case {
  std::string name;
  CanFrame frame;
  std::function<DecodeResult(const CanFrame&)> decode;
};

inline std::vector<Case> all_cases() {
  std::vector<Case> cases;
  const std::array<Config, 6> configs = {config(Profile::classic, 1), config(Profile::classic, 2),
                                         config(Profile::classic, 3), config(Profile::fd, 1),
                                         config(Profile::fd, 8),      config(Profile::classic, 3, 0x40)};
  for (const Config& cfg : configs) {
    CanFrame f{};
    CHECK(encode_command(sample_command(4, cfg.actuator_count), cfg, f) == EncodeResult::ok);
    cases.push_back({"command", f, [cfg](const CanFrame& x) { Command c; return decode_command(x, cfg, c); }});
    for (std::uint8_t counter = 0; counter < 4; ++counter) {
      Feedback fb = sample_feedback(counter, cfg.actuator_count);
      if (cfg.profile == Profile::fd || cfg.actuator_count == 3) fb.limit_mask = 1;
      CHECK(encode_feedback(fb, cfg, f) == EncodeResult::ok);
      cases.push_back({"feedback", f, [cfg](const CanFrame& x) { Feedback o; return decode_feedback(x, cfg, o); }});
    }
  }
  for (std::uint8_t node = 1; node <= 2; ++node) {
    CanFrame f{};
    CHECK(encode_heartbeat({node, 3, 2}, 0, f) == EncodeResult::ok);
    cases.push_back({"heartbeat", f, [node](const CanFrame& x) { Heartbeat h; return decode_heartbeat(x, node, 0, h); }});
  }
  CanFrame f{};
  CHECK(encode_controller_status({9, ControllerState::tripped, TripReason::delay_limit, 0}, 0, f) == EncodeResult::ok);
  cases.push_back({"controller status", f, [](const CanFrame& x) { ControllerStatus s; return decode_controller_status(x, 0, s); }});
  NodeStatus ns;
  ns.counter = 1;
  ns.state = NodeState::fault;
  ns.faults = node_fault::kHydraulicPressure | node_fault::kInterlock;
  ns.limit_mask = 2;
  ns.command_errors = 17;
  CHECK(encode_node_status(ns, 0, f) == EncodeResult::ok);
  cases.push_back({"node status", f, [](const CanFrame& x) { NodeStatus s; return decode_node_status(x, 2, 0, s); }});
  return cases;
}

}  // namespace rths::test
