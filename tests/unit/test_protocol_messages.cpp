// The protocol's messages (rths/protocol/messages.hpp): round trips of every message, every
// DecodeResult, and corruption and wrong-data-ID detection.
#include <limits>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "protocol_samples.hpp"

using namespace rths::protocol;
using namespace rths::test;

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolCommand){};

TEST(ProtocolCommand, IdentifiersAndLengths) {
  LONGS_EQUAL(0x100, command_id(config(Profile::classic, 1)));
  LONGS_EQUAL(0x101, feedback_id(config(Profile::classic, 1)));
  LONGS_EQUAL(0x102, command_id(config(Profile::classic, 2)));
  LONGS_EQUAL(0x105, feedback_id(config(Profile::classic, 3)));
  LONGS_EQUAL(0x106, command_id(config(Profile::fd, 5)));
  LONGS_EQUAL(0x107, feedback_id(config(Profile::fd, 8)));
  LONGS_EQUAL(0x164, command_id(config(Profile::classic, 3, 0x60)));
  LONGS_EQUAL(4, command_length(config(Profile::classic, 1)));
  LONGS_EQUAL(6, command_length(config(Profile::classic, 2)));
  LONGS_EQUAL(8, command_length(config(Profile::classic, 3)));
  LONGS_EQUAL(6, feedback_length(config(Profile::classic, 1)));
  LONGS_EQUAL(8, feedback_length(config(Profile::classic, 2)));
  LONGS_EQUAL(8, feedback_length(config(Profile::classic, 3)));
  LONGS_EQUAL(20, command_length(config(Profile::fd, 1)));
  LONGS_EQUAL(48, feedback_length(config(Profile::fd, 1)));
  CHECK(is_valid_length(20, true));
  CHECK(is_valid_length(48, true));
  CHECK_FALSE(is_valid_length(20, false));
  CHECK_FALSE(is_valid_length(36, true));
}

TEST(ProtocolCommand, ConfigValidity) {
  CHECK(is_valid(config(Profile::classic, 3)));
  CHECK_FALSE(is_valid(config(Profile::classic, 0)));
  CHECK_FALSE(is_valid(config(Profile::classic, 4)));
  CHECK(is_valid(config(Profile::fd, 8)));
  CHECK_FALSE(is_valid(config(Profile::fd, 9)));
  CHECK(is_valid(config(Profile::classic, 1, 0x40)));
  CHECK_FALSE(is_valid(config(Profile::classic, 1, 0x10)));
  CHECK_FALSE(is_valid(config(Profile::classic, 1, 0x80)));
}

TEST(ProtocolCommand, RoundTripEveryLayout) {
  const std::array<Config, 8> configs = {config(Profile::classic, 1), config(Profile::classic, 2),
                                         config(Profile::classic, 3), config(Profile::classic, 3, 0x20),
                                         config(Profile::fd, 1),      config(Profile::fd, 3),
                                         config(Profile::fd, 8),      config(Profile::fd, 8, 0x60)};
  for (const Config& cfg : configs) {
    for (std::uint8_t counter = 0; counter < 16; ++counter) {
      const Command in = sample_command(counter, cfg.actuator_count);
      CanFrame frame{};
      LONGS_EQUAL(static_cast<int>(EncodeResult::ok), static_cast<int>(encode_command(in, cfg, frame)));
      LONGS_EQUAL(command_id(cfg), frame.id);
      LONGS_EQUAL(command_length(cfg), frame.len);
      CHECK_EQUAL(cfg.profile == Profile::fd, frame.fd);
      Command out;
      out.displacement_m.fill(99.0);
      LONGS_EQUAL(static_cast<int>(DecodeResult::ok), static_cast<int>(decode_command(frame, cfg, out)));
      LONGS_EQUAL(counter, out.counter);
      LONGS_EQUAL(static_cast<int>(ControllerState::running), static_cast<int>(out.controller_state));
      for (unsigned i = 0; i < kMaxFdActuators; ++i) {
        const double expected = i < cfg.actuator_count ? in.displacement_m[i] : 0.0;
        DOUBLES_EQUAL(expected, out.displacement_m[i], kD / 2);
      }
    }
  }
}

TEST(ProtocolCommand, EveryControllerStateRoundTrips) {
  const Config cfg = config(Profile::classic, 2);
  for (std::uint8_t s = 0; s <= 4; ++s) {
    Command in = sample_command(3, 2);
    in.controller_state = static_cast<ControllerState>(s);
    CanFrame frame{};
    CHECK(encode_command(in, cfg, frame) == EncodeResult::ok);
    Command out;
    CHECK(decode_command(frame, cfg, out) == DecodeResult::ok);
    LONGS_EQUAL(s, static_cast<int>(out.controller_state));
  }
}

TEST(ProtocolCommand, ExtremesAndSaturation) {
  for (const Config& cfg : {config(Profile::classic, 3), config(Profile::fd, 8)}) {
    Command in;
    in.counter = 15;
    in.controller_state = ControllerState::tripped;
    in.displacement_m[0] = 32767 * kD;
    in.displacement_m[1] = -32768 * kD;
    in.displacement_m[2] = 0.0;
    CanFrame frame{};
    CHECK(encode_command(in, cfg, frame) == EncodeResult::ok);
    Command out;
    CHECK(decode_command(frame, cfg, out) == DecodeResult::ok);
    DOUBLES_EQUAL(32767 * kD, out.displacement_m[0], 1e-15);
    DOUBLES_EQUAL(-32768 * kD, out.displacement_m[1], 1e-15);
    LONGS_EQUAL(15, out.counter);

    in.displacement_m[0] = 0.5;    // beyond +163.835 mm
    in.displacement_m[2] = -1e30;  // far beyond -163.84 mm
    CHECK(encode_command(in, cfg, frame) == EncodeResult::clipped);
    CHECK(decode_command(frame, cfg, out) == DecodeResult::ok);
    DOUBLES_EQUAL(32767 * kD, out.displacement_m[0], 1e-15);
    DOUBLES_EQUAL(-32768 * kD, out.displacement_m[2], 1e-15);
  }
}

TEST(ProtocolCommand, RefusesNonFiniteAndBadArguments) {
  const Config cfg = config(Profile::classic, 2);
  CanFrame frame{};
  frame.id = 0x555;
  Command in = sample_command(1, 2);
  in.displacement_m[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK(encode_command(in, cfg, frame) == EncodeResult::not_finite);
  LONGS_EQUAL(0x555, frame.id);  // untouched
  in.displacement_m[1] = std::numeric_limits<double>::infinity();
  CHECK(encode_command(in, cfg, frame) == EncodeResult::not_finite);
  in.displacement_m[1] = 0.0;
  in.displacement_m[2] = std::numeric_limits<double>::quiet_NaN();  // beyond the actuator count: not looked at
  CHECK(encode_command(in, cfg, frame) == EncodeResult::ok);
  in.counter = 16;
  CHECK(encode_command(in, cfg, frame) == EncodeResult::bad_argument);
  in.counter = 0;
  in.controller_state = static_cast<ControllerState>(5);
  CHECK(encode_command(in, cfg, frame) == EncodeResult::bad_argument);
  in.controller_state = ControllerState::idle;
  CHECK(encode_command(in, config(Profile::classic, 4), frame) == EncodeResult::bad_argument);
  Config bad_scale = cfg;
  bad_scale.scaling.force_lsb_n = 0.0;
  CHECK(encode_command(in, bad_scale, frame) == EncodeResult::bad_argument);
  STRCMP_CONTAINS("NaN", describe(EncodeResult::not_finite));
}

TEST(ProtocolCommand, CustomScaling) {
  Config cfg = config(Profile::classic, 1);
  cfg.scaling.displacement_lsb_m = 1e-5;  // +-327.68 mm
  Command in = sample_command(0, 1);
  in.displacement_m[0] = 0.300;
  CanFrame frame{};
  CHECK(encode_command(in, cfg, frame) == EncodeResult::ok);
  Command out;
  CHECK(decode_command(frame, cfg, out) == DecodeResult::ok);
  DOUBLES_EQUAL(0.300, out.displacement_m[0], 5e-6);
  CHECK(encode_command(in, config(Profile::classic, 1), frame) == EncodeResult::clipped);
}

TEST(ProtocolCommand, KnownBytes) {
  // Command1, counter 5, RUNNING, +10 mm = 2000 LSB = 0x07D0.
  Command in;
  in.counter = 5;
  in.controller_state = ControllerState::running;
  in.displacement_m[0] = 0.010;
  CanFrame frame{};
  CHECK(encode_command(in, config(Profile::classic, 1), frame) == EncodeResult::ok);
  LONGS_EQUAL(0x25, frame.data[1]);
  LONGS_EQUAL(0xD0, frame.data[2]);
  LONGS_EQUAL(0x07, frame.data[3]);
  const std::array<std::uint8_t, 5> crc_input = {0x00, 0x09, 0x25, 0xD0, 0x07};  // data ID 0x0900
  LONGS_EQUAL(crc8_sae_j1850(crc_input), frame.data[0]);
  for (unsigned i = 4; i < frame.data.size(); ++i) LONGS_EQUAL(0, frame.data[i]);
}

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolFeedback){};

TEST(ProtocolFeedback, OneActuatorEveryTick) {
  const Config cfg = config(Profile::classic, 1);
  const Feedback in = sample_feedback(9, 1);
  CanFrame frame{};
  CHECK(encode_feedback(in, cfg, frame) == EncodeResult::ok);
  Feedback out;
  CHECK(decode_feedback(frame, cfg, out) == DecodeResult::ok);
  LONGS_EQUAL(9, out.counter);
  LONGS_EQUAL(1, out.displacement_mask);
  CHECK(out.flags_present);
  CHECK(out.flags.limit_active);
  CHECK_FALSE(out.flags.fault);
  CHECK(out.flags.command_stale);
  DOUBLES_EQUAL(in.displacement_m[0], out.displacement_m[0], kD / 2);
  DOUBLES_EQUAL(in.force_n[0], out.force_n[0], kF / 2);
}

TEST(ProtocolFeedback, TwoActuatorsAlternateDisplacements) {
  const Config cfg = config(Profile::classic, 2);
  LONGS_EQUAL(2, displacement_cycle(cfg));
  for (std::uint8_t counter = 0; counter < 16; ++counter) {
    Feedback in = sample_feedback(counter, 2);
    in.flags.fault = counter % 3 == 0;
    CanFrame frame{};
    CHECK(encode_feedback(in, cfg, frame) == EncodeResult::ok);
    Feedback out;
    CHECK(decode_feedback(frame, cfg, out) == DecodeResult::ok);
    const unsigned slot = counter % 2U;
    LONGS_EQUAL(1U << slot, out.displacement_mask);
    DOUBLES_EQUAL(in.displacement_m[slot], out.displacement_m[slot], kD / 2);
    DOUBLES_EQUAL(0.0, out.displacement_m[1 - slot], 0.0);
    DOUBLES_EQUAL(in.force_n[0], out.force_n[0], kF / 2);
    DOUBLES_EQUAL(in.force_n[1], out.force_n[1], kF / 2);
    CHECK(out.flags_present);
    CHECK_EQUAL(in.flags.fault, out.flags.fault);
    CHECK(out.flags.limit_active);
  }
}

TEST(ProtocolFeedback, ThreeActuatorsCycleDisplacementsAndFlags) {
  const Config cfg = config(Profile::classic, 3);
  LONGS_EQUAL(4, displacement_cycle(cfg));
  std::array<unsigned, 3> seen{};
  unsigned flag_slots = 0;
  for (unsigned tick = 0; tick < 32; ++tick) {
    const auto counter = static_cast<std::uint8_t>(tick % 16);
    Feedback in = sample_feedback(counter, 3);
    in.limit_mask = 0x5;
    CanFrame frame{};
    CHECK(encode_feedback(in, cfg, frame) == EncodeResult::ok);
    Feedback out;
    CHECK(decode_feedback(frame, cfg, out) == DecodeResult::ok);
    for (unsigned i = 0; i < 3; ++i) DOUBLES_EQUAL(in.force_n[i], out.force_n[i], 8 * kF / 2);
    const unsigned slot = counter % 4U;
    if (slot < 3) {
      LONGS_EQUAL(1U << slot, out.displacement_mask);
      DOUBLES_EQUAL(in.displacement_m[slot], out.displacement_m[slot], 32 * kD / 2);
      CHECK_FALSE(out.flags_present);
      CHECK_FALSE(out.flags.limit_active);
      LONGS_EQUAL(0, out.limit_mask);
      ++seen[slot];
    } else {
      LONGS_EQUAL(0, out.displacement_mask);
      CHECK(out.flags_present);
      CHECK(out.flags.limit_active);
      CHECK(out.flags.command_stale);
      LONGS_EQUAL(0x5, out.limit_mask);
      ++flag_slots;
    }
  }
  // Every displacement once per 4 ticks (512 Hz at 2048 Hz), the flags too.
  LONGS_EQUAL(8, seen[0]);
  LONGS_EQUAL(8, seen[1]);
  LONGS_EQUAL(8, seen[2]);
  LONGS_EQUAL(8, flag_slots);
}

TEST(ProtocolFeedback, ThreeActuatorExtremesAndSaturation) {
  const Config cfg = config(Profile::classic, 3);
  Feedback in;
  in.counter = 0;
  in.force_n = {4095 * 4.0, -4096 * 4.0, 0.0};
  in.displacement_m[0] = -1024 * 160e-6;
  CanFrame frame{};
  CHECK(encode_feedback(in, cfg, frame) == EncodeResult::ok);
  Feedback out;
  CHECK(decode_feedback(frame, cfg, out) == DecodeResult::ok);
  DOUBLES_EQUAL(16380.0, out.force_n[0], 0.0);
  DOUBLES_EQUAL(-16384.0, out.force_n[1], 0.0);
  DOUBLES_EQUAL(-0.16384, out.displacement_m[0], 1e-15);
  in.force_n[2] = 20000.0;
  in.displacement_m[0] = 0.2;
  CHECK(encode_feedback(in, cfg, frame) == EncodeResult::clipped);
  CHECK(decode_feedback(frame, cfg, out) == DecodeResult::ok);
  DOUBLES_EQUAL(16380.0, out.force_n[2], 0.0);
  DOUBLES_EQUAL(1023 * 160e-6, out.displacement_m[0], 1e-15);
  // A displacement the frame does not carry this tick still has to be finite.
  in.displacement_m[0] = 0.0;
  in.displacement_m[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK(encode_feedback(in, cfg, frame) == EncodeResult::not_finite);
  in.displacement_m[2] = 0.0;
  in.limit_mask = 0x8;  // actuator 4 does not exist
  CHECK(encode_feedback(in, cfg, frame) == EncodeResult::bad_argument);
}

TEST(ProtocolFeedback, SixteenBitExtremesAndSaturation) {
  for (const Config& cfg : {config(Profile::classic, 1), config(Profile::classic, 2), config(Profile::fd, 8)}) {
    Feedback in;
    in.counter = 0;
    in.force_n.fill(-16384.0);
    in.force_n[0] = 16383.5;
    in.displacement_m.fill(32767 * kD);
    CanFrame frame{};
    CHECK(encode_feedback(in, cfg, frame) == EncodeResult::ok);
    Feedback out;
    CHECK(decode_feedback(frame, cfg, out) == DecodeResult::ok);
    DOUBLES_EQUAL(16383.5, out.force_n[0], 0.0);
    DOUBLES_EQUAL(32767 * kD, out.displacement_m[0], 1e-15);
    if (cfg.actuator_count > 1) DOUBLES_EQUAL(-16384.0, out.force_n[1], 0.0);
    in.force_n[0] = 1e6;
    CHECK(encode_feedback(in, cfg, frame) == EncodeResult::clipped);
    CHECK(decode_feedback(frame, cfg, out) == DecodeResult::ok);
    DOUBLES_EQUAL(16383.5, out.force_n[0], 0.0);
    in.force_n[0] = -std::numeric_limits<double>::infinity();
    CHECK(encode_feedback(in, cfg, frame) == EncodeResult::not_finite);
  }
}

TEST(ProtocolFeedback, FdRoundTripsEveryActuatorCount) {
  for (std::uint8_t n = 1; n <= kMaxFdActuators; ++n) {
    const Config cfg = config(Profile::fd, n);
    LONGS_EQUAL(1, displacement_cycle(cfg));
    Feedback in = sample_feedback(static_cast<std::uint8_t>(n + 6), n);
    in.limit_mask = static_cast<std::uint8_t>((1U << n) - 1U);
    in.flags.fault = true;
    CanFrame frame{};
    CHECK(encode_feedback(in, cfg, frame) == EncodeResult::ok);
    CHECK(frame.fd);
    LONGS_EQUAL(48, frame.len);
    Feedback out;
    CHECK(decode_feedback(frame, cfg, out) == DecodeResult::ok);
    LONGS_EQUAL((n + 6) % 16, out.counter);
    LONGS_EQUAL((1U << n) - 1U, out.displacement_mask);
    LONGS_EQUAL(in.limit_mask, out.limit_mask);
    CHECK(out.flags.fault && out.flags.limit_active && out.flags.command_stale);
    for (unsigned i = 0; i < kMaxFdActuators; ++i) {
      DOUBLES_EQUAL(i < n ? in.displacement_m[i] : 0.0, out.displacement_m[i], kD / 2);
      DOUBLES_EQUAL(i < n ? in.force_n[i] : 0.0, out.force_n[i], kF / 2);
    }
  }
}

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolDecode){};

TEST(ProtocolDecode, WrongIdFormatLengthAndConfig) {
  const Config cfg = config(Profile::classic, 2);
  CanFrame frame{};
  CHECK(encode_command(sample_command(1, 2), cfg, frame) == EncodeResult::ok);
  Command out;
  out.counter = 7;
  CanFrame f = frame;
  f.id = 0x104;
  CHECK(decode_command(f, cfg, out) == DecodeResult::wrong_id);
  f = frame;
  f.fd = true;
  CHECK(decode_command(f, cfg, out) == DecodeResult::wrong_format);
  f = frame;
  f.len = 8;
  CHECK(decode_command(f, cfg, out) == DecodeResult::wrong_length);
  CHECK(decode_command(frame, config(Profile::classic, 0), out) == DecodeResult::bad_config);
  // A frame of another rig (offset) is another identifier.
  CHECK(decode_command(frame, config(Profile::classic, 2, 0x20), out) == DecodeResult::wrong_id);
  // Same identifier but FD config: 0x102 is not the FD command.
  CHECK(decode_command(frame, config(Profile::fd, 2), out) == DecodeResult::wrong_id);
  LONGS_EQUAL(7, out.counter);  // untouched on failure
  STRCMP_CONTAINS("identifier", describe(DecodeResult::wrong_id));
  for (int r = 0; r <= static_cast<int>(DecodeResult::bad_config); ++r) {
    CHECK(std::strlen(describe(static_cast<DecodeResult>(r))) > 10);
  }
  for (int r = 0; r <= static_cast<int>(EncodeResult::bad_argument); ++r) {
    CHECK(std::strlen(describe(static_cast<EncodeResult>(r))) > 10);
  }
}

TEST(ProtocolDecode, BadCrc) {
  for (const Config& cfg : {config(Profile::classic, 1), config(Profile::fd, 4)}) {
    CanFrame frame{};
    CHECK(encode_feedback(sample_feedback(2, cfg.actuator_count), cfg, frame) == EncodeResult::ok);
    frame.data[0] = static_cast<std::uint8_t>(frame.data[0] ^ 0x01);
    Feedback out;
    CHECK(decode_feedback(frame, cfg, out) == DecodeResult::bad_crc);
  }
}

TEST(ProtocolDecode, BadMux) {
  for (const Config& cfg : {config(Profile::classic, 2), config(Profile::classic, 3)}) {
    CanFrame frame{};
    CHECK(encode_feedback(sample_feedback(6, cfg.actuator_count), cfg, frame) == EncodeResult::ok);
    flip_bit(frame, 12);  // lowest mux bit: no longer counter % k
    reseal(frame);
    Feedback out;
    CHECK(decode_feedback(frame, cfg, out) == DecodeResult::bad_mux);
  }
}

TEST(ProtocolDecode, BadValues) {
  Command cmd;
  Feedback fb;
  CanFrame frame{};
  // Reserved bit of the classic command.
  CHECK(encode_command(sample_command(1, 3), config(Profile::classic, 3), frame) == EncodeResult::ok);
  set_bit(frame, 15, true);
  reseal(frame);
  CHECK(decode_command(frame, config(Profile::classic, 3), cmd) == DecodeResult::bad_value);
  // Unknown controller state 7.
  CHECK(encode_command(sample_command(1, 3), config(Profile::classic, 3), frame) == EncodeResult::ok);
  set_bit(frame, 12, true);
  set_bit(frame, 13, true);
  set_bit(frame, 14, true);
  reseal(frame);
  CHECK(decode_command(frame, config(Profile::classic, 3), cmd) == DecodeResult::bad_value);
  // FD actuator count mismatch between controller and node.
  CHECK(encode_command(sample_command(1, 4), config(Profile::fd, 4), frame) == EncodeResult::ok);
  CHECK(decode_command(frame, config(Profile::fd, 5), cmd) == DecodeResult::bad_value);
  CHECK(encode_feedback(sample_feedback(1, 4), config(Profile::fd, 4), frame) == EncodeResult::ok);
  CHECK(decode_feedback(frame, config(Profile::fd, 3), fb) == DecodeResult::bad_value);
  // FD: unused slot not zero; reserved tail not zero; limit mask beyond the actuator count.
  CHECK(encode_command(sample_command(1, 4), config(Profile::fd, 4), frame) == EncodeResult::ok);
  set_bit(frame, layout::fd_cmd_displacement(6).start, true);
  reseal(frame);
  CHECK(decode_command(frame, config(Profile::fd, 4), cmd) == DecodeResult::bad_value);
  CHECK(encode_feedback(sample_feedback(1, 4), config(Profile::fd, 4), frame) == EncodeResult::ok);
  set_bit(frame, 8 * 47 + 7, true);
  reseal(frame);
  CHECK(decode_feedback(frame, config(Profile::fd, 4), fb) == DecodeResult::bad_value);
  CHECK(encode_feedback(sample_feedback(1, 4), config(Profile::fd, 4), frame) == EncodeResult::ok);
  set_bit(frame, layout::kFdFbLimitMask.start + 5, true);
  reseal(frame);
  CHECK(decode_feedback(frame, config(Profile::fd, 4), fb) == DecodeResult::bad_value);
  // Classic feedback: reserved bits of Feedback1 and of the Feedback3 status slot.
  CHECK(encode_feedback(sample_feedback(1, 1), config(Profile::classic, 1), frame) == EncodeResult::ok);
  set_bit(frame, 15, true);
  reseal(frame);
  CHECK(decode_feedback(frame, config(Profile::classic, 1), fb) == DecodeResult::bad_value);
  CHECK(encode_feedback(sample_feedback(3, 3), config(Profile::classic, 3), frame) == EncodeResult::ok);
  set_bit(frame, 63, true);
  reseal(frame);
  CHECK(decode_feedback(frame, config(Profile::classic, 3), fb) == DecodeResult::bad_value);
  // Bit 63 in a displacement slot is the displacement's sign bit, not reserved.
  CHECK(encode_feedback(sample_feedback(2, 3), config(Profile::classic, 3), frame) == EncodeResult::ok);
  flip_bit(frame, 63);
  reseal(frame);
  CHECK(decode_feedback(frame, config(Profile::classic, 3), fb) == DecodeResult::ok);
}

TEST_GROUP(ProtocolCorruption){};

TEST(ProtocolCorruption, EveryCaseDecodesUncorrupted) {
  LONGS_EQUAL(34, all_cases().size());  // docs/protocol.md quotes this number
  for (const Case& c : all_cases()) CHECK_TEXT(c.decode(c.frame) == DecodeResult::ok, c.name.c_str());
}

TEST(ProtocolCorruption, EverySingleBitErrorIsDetected) {
  unsigned flips = 0;
  for (const Case& c : all_cases()) {
    for (unsigned bit = 0; bit < 8U * c.frame.len; ++bit) {
      CanFrame f = c.frame;
      flip_bit(f, bit);
      CHECK_TEXT(c.decode(f) == DecodeResult::bad_crc, c.name.c_str());
      ++flips;
    }
  }
  CHECK(flips > 2000);
}

TEST(ProtocolCorruption, EveryDoubleBitErrorIsDetected) {
  // CRC-8/0x1D: codeword <= 255 bits (classic: 80); CRC-16/0x1021 for the FD frames.
  for (const Case& c : all_cases()) {
    const unsigned bits = 8U * c.frame.len;
    bool all = true;
    for (unsigned a = 0; a < bits && all; ++a) {
      for (unsigned b = a + 1; b < bits; ++b) {
        CanFrame f = c.frame;
        flip_bit(f, a);
        flip_bit(f, b);
        if (c.decode(f) != DecodeResult::bad_crc) {
          all = false;
          break;
        }
      }
    }
    CHECK_TEXT(all, c.name.c_str());
  }
}

TEST(ProtocolCorruption, FrameOnAnotherIdentifierFailsTheCrc) {
  // Same length, valid CRC for its own identifier, relabelled onto another one.
  CanFrame cmd3{};
  CHECK(encode_command(sample_command(1, 3), config(Profile::classic, 3), cmd3) == EncodeResult::ok);
  CanFrame f = cmd3;
  f.id = feedback_id(config(Profile::classic, 3));
  Feedback fb;
  CHECK(decode_feedback(f, config(Profile::classic, 3), fb) == DecodeResult::bad_crc);
  f.id = feedback_id(config(Profile::classic, 2));
  CHECK(decode_feedback(f, config(Profile::classic, 2), fb) == DecodeResult::bad_crc);
  // Another rig's offset.
  f = cmd3;
  f.id += 0x20;
  Command c;
  CHECK(decode_command(f, config(Profile::classic, 3, 0x20), c) == DecodeResult::bad_crc);
  // Heartbeat of node 1 presented as node 2's.
  CanFrame hb{};
  CHECK(encode_heartbeat({1, 0, 0}, 0, hb) == EncodeResult::ok);
  hb.id = ids::kHeartbeatBase + 2;
  Heartbeat h;
  CHECK(decode_heartbeat(hb, 2, 0, h) == DecodeResult::bad_crc);
  // FD command (20 bytes) with a payload built for the FD feedback's identifier.
  CanFrame fd{};
  CHECK(encode_command(sample_command(1, 8), config(Profile::fd, 8), fd) == EncodeResult::ok);
  fd.id = ids::kFeedbackFd;
  reseal(fd);
  fd.id = ids::kCommandFd;
  CHECK(decode_command(fd, config(Profile::fd, 8), c) == DecodeResult::bad_crc);
  // A sender of another protocol version: its data ID differs in bits 11..15.
  CanFrame v2 = cmd3;
  v2.data[0] = e2e_crc8(static_cast<std::uint16_t>(v2.id | (2U << 11)),
                        std::span<const std::uint8_t>(v2.data.data() + 1, 7));
  CHECK(decode_command(v2, config(Profile::classic, 3), c) == DecodeResult::bad_crc);
}

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolStatus){};

TEST(ProtocolStatus, HeartbeatRoundTrip) {
  for (std::uint8_t node = 1; node <= kMaxNodeId; ++node) {
    for (std::uint8_t state = 0; state <= 4; ++state) {
      CanFrame f{};
      CHECK(encode_heartbeat({node, static_cast<std::uint8_t>(node % 16), state}, 0x20, f) == EncodeResult::ok);
      LONGS_EQUAL(0x720 + node, f.id);
      LONGS_EQUAL(2, f.len);
      CHECK_FALSE(f.fd);
      Heartbeat h;
      CHECK(decode_heartbeat(f, node, 0x20, h) == DecodeResult::ok);
      LONGS_EQUAL(node, h.node_id);
      LONGS_EQUAL(node % 16, h.counter);
      LONGS_EQUAL(state, h.state);
    }
  }
  CanFrame f{};
  CHECK(encode_heartbeat({0, 0, 0}, 0, f) == EncodeResult::bad_argument);
  CHECK(encode_heartbeat({16, 0, 0}, 0, f) == EncodeResult::bad_argument);
  CHECK(encode_heartbeat({1, 0, 5}, 0, f) == EncodeResult::bad_argument);
  CHECK(encode_heartbeat({1, 0, 0}, 0x21, f) == EncodeResult::bad_argument);
  Heartbeat h;
  CHECK(decode_heartbeat(f, 0, 0, h) == DecodeResult::bad_config);
  CHECK(encode_heartbeat({1, 0, 0}, 0, f) == EncodeResult::ok);
  set_bit(f, 15, true);  // state 8
  reseal(f);
  CHECK(decode_heartbeat(f, 1, 0, h) == DecodeResult::bad_value);
}

TEST(ProtocolStatus, ControllerStatusRoundTrip) {
  for (std::uint8_t reason = 0; reason <= kMaxTripReason; ++reason) {
    ControllerStatus in{static_cast<std::uint8_t>(reason % 16), ControllerState::tripped, static_cast<TripReason>(reason),
                        static_cast<std::uint8_t>(reason % 9)};
    CanFrame f{};
    CHECK(encode_controller_status(in, 0, f) == EncodeResult::ok);
    LONGS_EQUAL(0x181, f.id);
    LONGS_EQUAL(4, f.len);
    ControllerStatus out;
    CHECK(decode_controller_status(f, 0, out) == DecodeResult::ok);
    LONGS_EQUAL(reason % 16, out.counter);
    LONGS_EQUAL(static_cast<int>(ControllerState::tripped), static_cast<int>(out.state));
    LONGS_EQUAL(reason, static_cast<int>(out.trip_reason));
    LONGS_EQUAL(reason % 9, out.trip_actuator);
  }
  CanFrame f{};
  ControllerStatus bad{0, ControllerState::idle, static_cast<TripReason>(kMaxTripReason + 1), 0};
  CHECK(encode_controller_status(bad, 0, f) == EncodeResult::bad_argument);
  bad.trip_reason = TripReason::none;
  bad.trip_actuator = 9;
  CHECK(encode_controller_status(bad, 0, f) == EncodeResult::bad_argument);
  bad.trip_actuator = 0;
  CHECK(encode_controller_status(bad, 0, f) == EncodeResult::ok);
  f.data[2] = 200;  // unknown trip reason
  reseal(f);
  ControllerStatus out;
  CHECK(decode_controller_status(f, 0, out) == DecodeResult::bad_value);
  CHECK(decode_controller_status(f, 0x30, out) == DecodeResult::bad_config);
}

TEST(ProtocolStatus, NodeStatusRoundTrip) {
  NodeStatus in;
  in.node_id = 5;
  in.counter = 15;
  in.state = NodeState::hold;
  in.faults = 0xFFFF;
  in.limit_mask = 0xFF;
  in.command_errors = 255;
  CanFrame f{};
  CHECK(encode_node_status(in, 0x60, f) == EncodeResult::ok);
  LONGS_EQUAL(0x180 + 5 + 0x60, f.id);
  LONGS_EQUAL(6, f.len);
  NodeStatus out;
  CHECK(decode_node_status(f, 5, 0x60, out) == DecodeResult::ok);
  LONGS_EQUAL(5, out.node_id);
  LONGS_EQUAL(15, out.counter);
  LONGS_EQUAL(static_cast<int>(NodeState::hold), static_cast<int>(out.state));
  LONGS_EQUAL(0xFFFF, out.faults);
  LONGS_EQUAL(0xFF, out.limit_mask);
  LONGS_EQUAL(255, out.command_errors);
  CHECK(decode_node_status(f, 4, 0x60, out) == DecodeResult::wrong_id);
  CHECK(decode_node_status(f, 1, 0x60, out) == DecodeResult::bad_config);  // node 1 is the controller
  in.node_id = 1;
  CHECK(encode_node_status(in, 0, f) == EncodeResult::bad_argument);
  in.node_id = 2;
  in.state = static_cast<NodeState>(9);
  CHECK(encode_node_status(in, 0, f) == EncodeResult::bad_argument);
}

