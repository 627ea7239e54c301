// The CAN protocol (firmware/include/rths/protocol): CRCs against their check values, scaling and
// saturation, round trips of every message, every DecodeResult, corruption and wrong-data-ID
// detection, sequence tracking, the multiplexed displacement schedule, and the DBC file against
// the layout table.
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

#include "rths/protocol/can_frame.hpp"
#include "rths/protocol/crc16.hpp"
#include "rths/protocol/crc8.hpp"
#include "rths/protocol/layout.hpp"
#include "rths/protocol/messages.hpp"
#include "rths/protocol/scaling.hpp"
#include "rths/protocol/sequence_tracker.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using namespace rths::protocol;

constexpr double kD = 5.0e-6;  // default displacement LSB
constexpr double kF = 0.5;     // default force LSB

std::span<const std::uint8_t> bytes_of(const char* s) {
  return {reinterpret_cast<const std::uint8_t*>(s), std::strlen(s)};
}

Config config(Profile profile, std::uint8_t actuators, std::uint16_t offset = 0) {
  Config c;
  c.profile = profile;
  c.actuator_count = actuators;
  c.id_offset = offset;
  return c;
}

// Recomputes the E2E CRC after a test changed a frame on purpose.
void reseal(CanFrame& f) {
  const std::uint16_t id = data_id(f.id);
  if (f.fd) {
    const std::uint16_t crc = e2e_crc16(id, std::span<const std::uint8_t>(f.data.data() + 2, f.len - 2U));
    f.data[0] = static_cast<std::uint8_t>(crc & 0xFF);
    f.data[1] = static_cast<std::uint8_t>(crc >> 8);
  } else {
    f.data[0] = e2e_crc8(id, std::span<const std::uint8_t>(f.data.data() + 1, f.len - 1U));
  }
}

void set_bit(CanFrame& f, unsigned bit, bool value) {
  const auto mask = static_cast<std::uint8_t>(1U << (bit % 8));
  f.data[bit / 8] = static_cast<std::uint8_t>(value ? (f.data[bit / 8] | mask) : (f.data[bit / 8] & ~mask));
}

void flip_bit(CanFrame& f, unsigned bit) { f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1U << (bit % 8))); }

Command sample_command(std::uint8_t counter, unsigned n) {
  Command c;
  c.counter = counter;
  c.controller_state = ControllerState::running;
  for (unsigned i = 0; i < n; ++i) c.displacement_m[i] = 0.0123 * (i % 2 == 0 ? 1.0 : -1.0) + 0.001 * i;
  return c;
}

Feedback sample_feedback(std::uint8_t counter, unsigned n) {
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

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolCrc){};

TEST(ProtocolCrc, Crc8SaeJ1850CheckValue) {
  // CRC-8/SAE-J1850: poly 0x1D, init 0xFF, xorout 0xFF -> "123456789" gives 0x4B.
  LONGS_EQUAL(0x4B, crc8_sae_j1850(bytes_of("123456789")));
  LONGS_EQUAL(0x4B, crc8(bytes_of("123456789"), 0xFF, 0xFF));
  // Same polynomial, init 0 and no final XOR (what E2E profile 1's chained calls net to): 0x37.
  LONGS_EQUAL(0x37, crc8(bytes_of("123456789"), 0x00, 0x00));
  LONGS_EQUAL(0x00, crc8_sae_j1850({}));  // 0xFF ^ 0xFF
}

TEST(ProtocolCrc, Crc8ChainingMatchesOneShot) {
  const auto all = bytes_of("123456789");
  const std::uint8_t reg = crc8_sae_j1850_update(crc8_sae_j1850_update(0xFF, all.first(4)), all.subspan(4));
  LONGS_EQUAL(0x4B, reg ^ 0xFF);
}

TEST(ProtocolCrc, E2eCrc8FoldsDataIdLowByteFirst) {
  const std::array<std::uint8_t, 3> payload = {0x12, 0x34, 0x56};
  const std::array<std::uint8_t, 5> joined = {0x04, 0x09, 0x12, 0x34, 0x56};  // data ID 0x0904
  LONGS_EQUAL(crc8_sae_j1850(joined), e2e_crc8(0x0904, payload));
  CHECK(e2e_crc8(0x0904, payload) != e2e_crc8(0x0905, payload));
}

TEST(ProtocolCrc, Crc16CcittFalseCheckValue) {
  LONGS_EQUAL(0x29B1, crc16_ccitt_false(bytes_of("123456789")));
  LONGS_EQUAL(0xFFFF, crc16_ccitt_false({}));
  const std::array<std::uint8_t, 4> joined = {0x07, 0x09, 0xAB, 0xCD};
  const std::array<std::uint8_t, 2> payload = {0xAB, 0xCD};
  LONGS_EQUAL(crc16_ccitt_false(joined), e2e_crc16(0x0907, payload));
}

TEST(ProtocolCrc, DataIdCarriesIdentifierAndProtocolVersion) {
  LONGS_EQUAL(0x0904, data_id(0x104));  // version 1 in bits 11..15
  LONGS_EQUAL(0x0FFF, data_id(0x7FF));
  LONGS_EQUAL(1, kProtocolVersion);
}

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolScaling){};

TEST(ProtocolScaling, DefaultsAndRanges) {
  const Scaling s;
  DOUBLES_EQUAL(5.0e-6, s.displacement_lsb_m, 0.0);
  DOUBLES_EQUAL(0.5, s.force_lsb_n, 0.0);
  CHECK(is_valid(s));
  LONGS_EQUAL(-32768, field_min(16));
  LONGS_EQUAL(32767, field_max(16));
  LONGS_EQUAL(-1024, field_min(11));
  LONGS_EQUAL(4095, field_max(13));
  DOUBLES_EQUAL(0.16384, -dequantize(field_min(16), s.displacement_lsb_m), 1e-15);
  DOUBLES_EQUAL(16384.0, -dequantize(field_min(16), s.force_lsb_n), 0.0);
  CHECK_FALSE(is_valid(Scaling{0.0, 0.5}));
  CHECK_FALSE(is_valid(Scaling{5e-6, -1.0}));
  CHECK_FALSE(is_valid(Scaling{NAN, 0.5}));
}

TEST(ProtocolScaling, RoundsToNearestTiesAwayFromZero) {
  LONGS_EQUAL(3, quantize(1.4, 0.5, 16).raw);   // 2.8 -> 3
  LONGS_EQUAL(3, quantize(1.25, 0.5, 16).raw);  // 2.5 -> 3
  LONGS_EQUAL(-3, quantize(-1.25, 0.5, 16).raw);
  LONGS_EQUAL(0, quantize(-0.2, 0.5, 16).raw);
  CHECK_FALSE(quantize(1.4, 0.5, 16).clipped);
}

TEST(ProtocolScaling, SaturatesAndFlags) {
  const Quantized hi = quantize(1.0, kD, 16);
  LONGS_EQUAL(32767, hi.raw);
  CHECK(hi.clipped);
  const Quantized lo = quantize(-1.0, kD, 16);
  LONGS_EQUAL(-32768, lo.raw);
  CHECK(lo.clipped);
  // Exactly representable extremes are not clipped; half an LSB beyond rounds out of range.
  CHECK_FALSE(quantize(32767 * 0.5, 0.5, 16).clipped);
  CHECK_FALSE(quantize(-32768 * 0.5, 0.5, 16).clipped);
  CHECK(quantize(32767.5 * 0.5, 0.5, 16).clipped);
  CHECK_FALSE(quantize(32767.49 * 0.5, 0.5, 16).clipped);
  CHECK(quantize(-32768.5 * 0.5, 0.5, 16).clipped);
  const Quantized inf = quantize(-INFINITY, 0.5, 13);
  LONGS_EQUAL(-4096, inf.raw);
  CHECK(inf.clipped);
  const Quantized nan = quantize(NAN, 0.5, 16);
  LONGS_EQUAL(0, nan.raw);
  CHECK(nan.clipped);
}

TEST(ProtocolScaling, FloatOverload) {
  const Quantized q = quantize(0.0123f, kD, 16);
  LONGS_EQUAL(2460, q.raw);
  CHECK_FALSE(q.clipped);
  CHECK(quantize(1.0e9f, 0.5, 16).clipped);
}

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
  in.displacement_m[1] = NAN;
  CHECK(encode_command(in, cfg, frame) == EncodeResult::not_finite);
  LONGS_EQUAL(0x555, frame.id);  // untouched
  in.displacement_m[1] = INFINITY;
  CHECK(encode_command(in, cfg, frame) == EncodeResult::not_finite);
  in.displacement_m[1] = 0.0;
  in.displacement_m[2] = NAN;  // beyond the actuator count: not looked at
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
  in.displacement_m[2] = NAN;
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
    in.force_n[0] = -INFINITY;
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

// Every frame kind with the decoder that must accept it.
struct Case {
  std::string name;
  CanFrame frame;
  std::function<DecodeResult(const CanFrame&)> decode;
};

static std::vector<Case> all_cases() {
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
    ControllerStatus in{static_cast<std::uint8_t>(reason), ControllerState::tripped, static_cast<TripReason>(reason),
                        static_cast<std::uint8_t>(reason % 9)};
    CanFrame f{};
    CHECK(encode_controller_status(in, 0, f) == EncodeResult::ok);
    LONGS_EQUAL(0x181, f.id);
    LONGS_EQUAL(4, f.len);
    ControllerStatus out;
    CHECK(decode_controller_status(f, 0, out) == DecodeResult::ok);
    LONGS_EQUAL(reason, out.counter);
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

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolSequence){};

TEST(ProtocolSequence, InOrderAcrossWrapAround) {
  SequenceTracker t;
  CHECK_FALSE(t.synced());
  CHECK(t.update(14).status == SequenceStatus::first);
  CHECK(t.synced());
  for (unsigned i = 0; i < 40; ++i) {
    const SequenceUpdate u = t.update(static_cast<std::uint8_t>((15 + i) % 16));
    CHECK(u.status == SequenceStatus::in_order);
    LONGS_EQUAL(0, u.lost);
  }
  LONGS_EQUAL(41, t.counts().frames);
  LONGS_EQUAL(1, t.counts().first);
  LONGS_EQUAL(40, t.counts().in_order);
  LONGS_EQUAL(0, t.counts().lost_frames);
}

TEST(ProtocolSequence, RepeatedAndLost) {
  SequenceTracker t;
  t.update(3);
  CHECK(t.update(3).status == SequenceStatus::repeated);
  SequenceUpdate u = t.update(6);  // 4, 5 missing
  CHECK(u.status == SequenceStatus::lost);
  LONGS_EQUAL(2, u.lost);
  u = t.update(1);  // 7..15, 0 missing, across the wrap
  CHECK(u.status == SequenceStatus::lost);
  LONGS_EQUAL(10, u.lost);
  u = t.update(0);  // d = 15: 14 lost (CAN does not reorder one identifier)
  CHECK(u.status == SequenceStatus::lost);
  LONGS_EQUAL(14, u.lost);
  CHECK(t.update(1).status == SequenceStatus::in_order);
  CHECK(t.update(0x21).status == SequenceStatus::repeated);  // only the low 4 bits count
  const SequenceCounts& c = t.counts();
  LONGS_EQUAL(7, c.frames);
  LONGS_EQUAL(1, c.first);
  LONGS_EQUAL(1, c.in_order);
  LONGS_EQUAL(2, c.repeated);
  LONGS_EQUAL(3, c.lost_events);
  LONGS_EQUAL(26, c.lost_frames);
}

TEST(ProtocolSequence, GapOfSixteenAliasesToInOrder) {
  // Documented limit of a 4-bit counter; the staleness timeout catches such gaps.
  SequenceTracker t;
  t.update(5);
  CHECK(t.update(static_cast<std::uint8_t>((5 + 17) % 16)).status == SequenceStatus::in_order);
}

TEST(ProtocolSequence, ResyncAndClear) {
  SequenceTracker t;
  t.update(1);
  t.update(9);
  t.resync();
  CHECK_FALSE(t.synced());
  CHECK(t.update(4).status == SequenceStatus::first);
  LONGS_EQUAL(2, t.counts().first);
  LONGS_EQUAL(1, t.counts().lost_events);
  t.clear_counts();
  LONGS_EQUAL(0, t.counts().frames);
  CHECK(t.update(5).status == SequenceStatus::in_order);
}

TEST(ProtocolSequence, TracksDecodedFeedbackStream) {
  // Node sends 0..15, 0..15; the bus drops two frames and one is corrupted.
  const Config cfg = config(Profile::classic, 3);
  SequenceTracker t;
  DecodeCounts d;
  for (unsigned tick = 0; tick < 32; ++tick) {
    CanFrame f{};
    CHECK(encode_feedback(sample_feedback(static_cast<std::uint8_t>(tick % 16), 3), cfg, f) == EncodeResult::ok);
    if (tick == 7 || tick == 8) continue;  // lost on the bus
    if (tick == 20) flip_bit(f, 33);
    Feedback fb;
    const DecodeResult r = decode_feedback(f, cfg, fb);
    d.count(r);
    if (r == DecodeResult::ok) t.update(fb.counter);
  }
  LONGS_EQUAL(29, d[DecodeResult::ok]);
  LONGS_EQUAL(1, d[DecodeResult::bad_crc]);
  LONGS_EQUAL(0, d[DecodeResult::bad_mux]);
  LONGS_EQUAL(2, t.counts().lost_events);
  LONGS_EQUAL(3, t.counts().lost_frames);
  LONGS_EQUAL(26, t.counts().in_order);
}

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolLayout){};

TEST(ProtocolLayout, FieldsFitAndDoNotOverlap) {
  for (const MessageSpec& m : message_specs()) {
    CHECK_TEXT(is_valid_length(m.length, m.fd), m.name);
    CHECK_TEXT(m.fd || m.length <= kClassicMaxLen, m.name);
    std::set<int> mux_values = {-1};
    for (const SignalSpec& s : m.signals) {
      if (s.mux >= 0) mux_values.insert(s.mux);
    }
    for (int mux : mux_values) {
      std::vector<int> owner(8U * m.length, 0);
      for (const SignalSpec& s : m.signals) {
        if (s.mux >= 0 && s.mux != mux) continue;
        CHECK_TEXT(s.field.start + s.field.length <= 8U * m.length, s.name);
        for (unsigned b = s.field.start; b < s.field.start + s.field.length; ++b) {
          CHECK_TEXT(owner[b] == 0, s.name);
          owner[b] = 1;
        }
      }
    }
  }
}

TEST(ProtocolLayout, SpecIdentifiersMatchTheCodecs) {
  const auto specs = message_specs();
  auto find = [&](const char* name) -> const MessageSpec& {
    for (const MessageSpec& m : specs) {
      if (std::strcmp(m.name, name) == 0) return m;
    }
    FAIL(name);
    return specs[0];
  };
  for (std::uint8_t n = 1; n <= 3; ++n) {
    const Config cfg = config(Profile::classic, n);
    std::string c = "Command";
    c.append(std::to_string(n));
    std::string f = "Feedback";
    f.append(std::to_string(n));
    LONGS_EQUAL(command_id(cfg), find(c.c_str()).id);
    LONGS_EQUAL(command_length(cfg), find(c.c_str()).length);
    LONGS_EQUAL(feedback_id(cfg), find(f.c_str()).id);
    LONGS_EQUAL(feedback_length(cfg), find(f.c_str()).length);
  }
  LONGS_EQUAL(command_id(config(Profile::fd, 8)), find("CommandFd").id);
  LONGS_EQUAL(feedback_length(config(Profile::fd, 8)), find("FeedbackFd").length);
  // Every encoder's frame has the spec's identifier and length.
  for (const Case& c : all_cases()) {
    if (c.frame.id >= 0x120 && c.frame.id < 0x180) continue;  // offset rig
    bool found = false;
    for (const MessageSpec& m : specs) {
      if (m.id == c.frame.id) {
        found = true;
        LONGS_EQUAL(m.length, c.frame.len);
        CHECK_EQUAL(m.fd, c.frame.fd);
      }
    }
    CHECK_TEXT(found, c.name.c_str());
  }
}

TEST(ProtocolLayout, OffsetsKeepPriorityOrder) {
  // Highest per-tick ID of the last rig below the lowest status ID; statuses below heartbeats.
  CHECK(ids::kFeedbackFd + kMaxIdOffset < ids::kStatusBase + kControllerNodeId);
  CHECK(ids::kStatusBase + kMaxNodeId + kMaxIdOffset < ids::kHeartbeatBase + kControllerNodeId);
  CHECK(ids::kHeartbeatBase + kMaxNodeId + kMaxIdOffset <= kMaxStandardId);
  CHECK(ids::kFeedbackFd - ids::kCommand1 < kIdOffsetStep);
}

// ---------------------------------------------------------------------------------------------
namespace {

struct DbcSignal {
  std::string mux;  // "", "M" or "m<k>"
  unsigned start = 0;
  unsigned length = 0;
  bool little_endian = false;
  bool is_signed = false;
  double factor = 0;
  double offset = 0;
  double min = 0;
  double max = 0;
};

struct DbcMessage {
  std::string name;
  unsigned length = 0;
  bool fd = false;
  std::map<std::string, DbcSignal> signals;
};

std::map<std::uint32_t, DbcMessage> parse_dbc(const std::string& path) {
  std::ifstream in(path);
  CHECK_TEXT(in.good(), path.c_str());
  const std::regex bo(R"(^BO_ (\d+) (\w+) *: *(\d+) (\w+)\s*$)");
  const std::regex sg(
      R"(^ +SG_ (\w+) *(M|m\d+)? *: *(\d+)\|(\d+)@([01])([+-]) *\(([^,]+),([^)]+)\) *\[([^|]+)\|([^\]]+)\] *"[^"]*" +.*$)");
  const std::regex vff(R"(^BA_ "VFrameFormat" BO_ (\d+) (\d+);\s*$)");
  std::map<std::uint32_t, DbcMessage> out;
  std::uint32_t current = 0;
  bool in_message = false;
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, bo)) {
      current = static_cast<std::uint32_t>(std::stoul(m[1]));
      CHECK_TEXT(out.count(current) == 0, line.c_str());
      out[current].name = m[2];
      out[current].length = static_cast<unsigned>(std::stoul(m[3]));
      in_message = true;
    } else if (line.rfind(" SG_", 0) == 0) {
      CHECK_TEXT(in_message, line.c_str());
      CHECK_TEXT(std::regex_match(line, m, sg), line.c_str());
      DbcSignal s;
      s.mux = m[2];
      s.start = static_cast<unsigned>(std::stoul(m[3]));
      s.length = static_cast<unsigned>(std::stoul(m[4]));
      s.little_endian = m[5] == "1";
      s.is_signed = m[6] == "-";
      s.factor = std::stod(m[7]);
      s.offset = std::stod(m[8]);
      s.min = std::stod(m[9]);
      s.max = std::stod(m[10]);
      CHECK_TEXT(out[current].signals.count(m[1]) == 0, line.c_str());
      out[current].signals[m[1]] = s;
    } else if (std::regex_match(line, m, vff)) {
      const auto id = static_cast<std::uint32_t>(std::stoul(m[1]));
      CHECK_TEXT(out.count(id) == 1, line.c_str());
      out[id].fd = std::stoul(m[2]) == 14;  // StandardCAN_FD
    } else if (line.empty()) {
      in_message = false;
    }
  }
  return out;
}

double expected_factor(const SignalSpec& s) {
  const Scaling defaults;
  double base = 1.0;
  if (s.quantity == Quantity::displacement) base = defaults.displacement_lsb_m;
  if (s.quantity == Quantity::force) base = defaults.force_lsb_n;
  return std::ldexp(base, s.lsb_shift);
}

}  // namespace

TEST_GROUP(ProtocolDbc){};

TEST(ProtocolDbc, MatchesTheLayoutTable) {
  const auto dbc = parse_dbc(std::string(RTHS_SOURCE_DIR) + "/firmware/protocol/rths.dbc");
  const auto specs = message_specs();
  LONGS_EQUAL(specs.size(), dbc.size());
  unsigned checked = 0;
  unsigned expected = 0;
  for (const MessageSpec& spec : specs) {
    expected += static_cast<unsigned>(spec.signals.size());
    const auto it = dbc.find(spec.id);
    CHECK_TEXT(it != dbc.end(), spec.name);
    if (it == dbc.end()) continue;
    const DbcMessage& msg = it->second;
    STRCMP_EQUAL(spec.name, msg.name.c_str());
    LONGS_EQUAL_TEXT(spec.length, msg.length, spec.name);
    CHECK_EQUAL_TEXT(spec.fd, msg.fd, spec.name);
    LONGS_EQUAL_TEXT(spec.signals.size(), msg.signals.size(), spec.name);
    for (const SignalSpec& s : spec.signals) {
      const std::string where = std::string(spec.name) + "." + s.name;
      const auto sit = msg.signals.find(s.name);
      CHECK_TEXT(sit != msg.signals.end(), where.c_str());
      if (sit == msg.signals.end()) continue;
      const DbcSignal& d = sit->second;
      LONGS_EQUAL_TEXT(s.field.start, d.start, where.c_str());
      LONGS_EQUAL_TEXT(s.field.length, d.length, where.c_str());
      CHECK_TEXT(d.little_endian, where.c_str());
      CHECK_EQUAL_TEXT(s.field.is_signed, d.is_signed, where.c_str());
      const double factor = expected_factor(s);
      DOUBLES_EQUAL_TEXT(factor, d.factor, factor * 1e-9, where.c_str());
      DOUBLES_EQUAL_TEXT(0.0, d.offset, 0.0, where.c_str());
      std::string mux;  // (built by append: GCC 12 -Wrestrict misfires on "m" + std::to_string)
      if (s.mux == -2) mux = "M";
      if (s.mux >= 0) mux.append("m").append(std::to_string(s.mux));
      STRCMP_EQUAL_TEXT(mux.c_str(), d.mux.c_str(), where.c_str());
      if (s.quantity != Quantity::raw) {
        DOUBLES_EQUAL_TEXT(field_min(s.field.length) * factor, d.min, factor * 1e-6, where.c_str());
        DOUBLES_EQUAL_TEXT(field_max(s.field.length) * factor, d.max, factor * 1e-6, where.c_str());
      }
      ++checked;
    }
  }
  LONGS_EQUAL(expected, checked);
  LONGS_EQUAL(97, checked);
}

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolBusLoad){};

TEST(ProtocolBusLoad, WorstCaseArithmeticOfTheDoc) {
  using bus_load::classic_frame_bits;
  LONGS_EQUAL(72, classic_frame_bits(2));
  LONGS_EQUAL(92, classic_frame_bits(4));
  LONGS_EQUAL(112, classic_frame_bits(6));
  LONGS_EQUAL(132, classic_frame_bits(8));
  const unsigned ifs = bus_load::kInterframeSpaceBits;
  const double rate = timing::kTickRateHz;
  // Heartbeats: 2 nodes at 10 Hz. Status: controller (DLC 4) and node (DLC 6) at most every 50 ms.
  const double hb = 2 * (1000.0 / timing::kHeartbeatPeriodMs);
  const double st = 1000.0 / timing::kStatusMinSpacingMs;
  auto load = [&](unsigned n, unsigned extra) {
    const Config cfg = config(Profile::classic, static_cast<std::uint8_t>(n));
    const double tick_bits = classic_frame_bits(command_length(cfg)) + classic_frame_bits(feedback_length(cfg)) + 2.0 * extra;
    const double other = hb * (classic_frame_bits(2) + extra) +
                         st * (classic_frame_bits(4) + extra + classic_frame_bits(6) + extra);
    return (tick_bits * rate + other) / bus_load::kClassicBitRate;
  };
  DOUBLES_EQUAL(0.42331, load(1, 0), 1e-5);
  DOUBLES_EQUAL(0.50523, load(2, 0), 1e-5);
  DOUBLES_EQUAL(0.54619, load(3, 0), 1e-5);  // the requirement: <= 55 %, interframe space not counted
  CHECK(load(3, 0) <= 0.55);
  DOUBLES_EQUAL(0.43578, load(1, ifs), 1e-5);
  DOUBLES_EQUAL(0.51770, load(2, ifs), 1e-5);
  DOUBLES_EQUAL(0.55866, load(3, ifs), 1e-5);  // counting it: above 55 % (docs/protocol.md)
}
