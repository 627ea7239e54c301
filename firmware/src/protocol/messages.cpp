// Codecs of the rths CAN protocol. Layout constants: rths/protocol/layout.hpp.
#include "rths/protocol/messages.hpp"

#include <cmath>
#include <cstdint>
#include <span>

#include "bits.hpp"
#include "rths/protocol/crc16.hpp"
#include "rths/protocol/crc8.hpp"

namespace rths::protocol {
namespace {

using detail::get_signed;
using detail::get_unsigned;
using detail::put_field;
namespace L = layout;

constexpr std::uint8_t kMaxState = 4;  // ControllerState::tripped, NodeState::fault

bool is_fd(const Config& c) { return c.profile == Profile::fd; }

// Writes the E2E CRC of a frame whose id, len, fd and payload are set.
void seal(CanFrame& f) {
  const std::uint16_t id = data_id(f.id);
  if (f.fd) {
    const std::uint16_t crc = e2e_crc16(id, std::span<const std::uint8_t>(f.data.data() + 2, f.len - 2U));
    put_field(f.data, L::kCrc16, crc);
  } else {
    f.data[0] = e2e_crc8(id, std::span<const std::uint8_t>(f.data.data() + 1, f.len - 1U));
  }
}

bool crc_ok(const CanFrame& f) {
  const std::uint16_t id = data_id(f.id);
  if (f.fd) {
    return get_unsigned(f.data, L::kCrc16) ==
           e2e_crc16(id, std::span<const std::uint8_t>(f.data.data() + 2, f.len - 2U));
  }
  return f.data[0] == e2e_crc8(id, std::span<const std::uint8_t>(f.data.data() + 1, f.len - 1U));
}

// Checks 1..4 of the decode order (messages.hpp).
DecodeResult check_frame(const CanFrame& f, std::uint32_t id, bool fd, std::uint8_t len) {
  if (f.id != id) return DecodeResult::wrong_id;
  if (f.fd != fd) return DecodeResult::wrong_format;
  if (f.len != len) return DecodeResult::wrong_length;
  if (!crc_ok(f)) return DecodeResult::bad_crc;
  return DecodeResult::ok;
}

CanFrame blank(std::uint32_t id, bool fd, std::uint8_t len) {
  CanFrame f{};
  f.id = id;
  f.fd = fd;
  f.len = len;
  return f;
}

// Quantizes into `field` with LSB lsb * 2^shift; records clipping.
void put_scaled(CanFrame& f, Field field, double value, double lsb, unsigned shift, bool& clipped) {
  const Quantized q = quantize(value, lsb * static_cast<double>(1U << shift), field.length);
  clipped = clipped || q.clipped;
  put_field(f.data, field, q.raw);
}

double get_scaled(const CanFrame& f, Field field, double lsb, unsigned shift) {
  return dequantize(get_signed(f.data, field), lsb * static_cast<double>(1U << shift));
}

bool all_finite(const std::array<double, kMaxFdActuators>& v, unsigned n) {
  for (unsigned i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

bool zero_from(const CanFrame& f, unsigned first_bit, unsigned end_bit) {
  for (unsigned b = first_bit; b < end_bit; ++b) {
    if (((f.data[b / 8] >> (b % 8)) & 1U) != 0) return false;
  }
  return true;
}

void put_flags(CanFrame& f, Field limit, Field fault, Field stale, const NodeFlags& flags) {
  put_field(f.data, limit, flags.limit_active ? 1 : 0);
  put_field(f.data, fault, flags.fault ? 1 : 0);
  put_field(f.data, stale, flags.command_stale ? 1 : 0);
}

NodeFlags get_flags(const CanFrame& f, Field limit, Field fault, Field stale) {
  NodeFlags flags;
  flags.limit_active = get_unsigned(f.data, limit) != 0;
  flags.fault = get_unsigned(f.data, fault) != 0;
  flags.command_stale = get_unsigned(f.data, stale) != 0;
  return flags;
}

EncodeResult finish(CanFrame& f, bool clipped, CanFrame& out) {
  seal(f);
  out = f;
  return clipped ? EncodeResult::clipped : EncodeResult::ok;
}

}  // namespace

bool is_valid(const Config& config) {
  if (!is_valid(config.scaling) || !is_valid_id_offset(config.id_offset)) return false;
  switch (config.profile) {
    case Profile::classic:
      return config.actuator_count >= 1 && config.actuator_count <= kMaxClassicActuators;
    case Profile::fd:
      return config.actuator_count >= 1 && config.actuator_count <= kMaxFdActuators;
  }
  return false;
}

std::uint32_t command_id(const Config& config) {
  const std::uint32_t base = is_fd(config) ? ids::kCommandFd : ids::kCommand1 + 2U * (config.actuator_count - 1U);
  return base + config.id_offset;
}

std::uint32_t feedback_id(const Config& config) { return command_id(config) + 1; }

std::uint8_t command_length(const Config& config) {
  return is_fd(config) ? L::kCommandFdLength : L::command_length(config.actuator_count);
}

std::uint8_t feedback_length(const Config& config) {
  if (is_fd(config)) return L::kFeedbackFdLength;
  switch (config.actuator_count) {
    case 1: return L::kFeedback1Length;
    case 2: return L::kFeedback2Length;
    default: return L::kFeedback3Length;
  }
}

unsigned displacement_cycle(const Config& config) {
  if (is_fd(config)) return 1;
  switch (config.actuator_count) {
    case 1: return 1;
    case 2: return 2;
    default: return 4;
  }
}

FeedbackRange feedback_range(const Config& config) {
  const double f_lsb = config.scaling.force_lsb_n, d_lsb = config.scaling.displacement_lsb_m;
  if (!is_fd(config) && config.actuator_count == 3) {
    return {dequantize(field_max(L::fb3_force(0).length), f_lsb * (1U << L::kFb3ForceShift)),
            dequantize(field_max(L::kFb3Displacement.length), d_lsb * (1U << L::kFb3DisplacementShift))};
  }
  // Every other layout carries 16-bit forces and displacements.
  return {dequantize(field_max(L::kFb1Force.length), f_lsb), dequantize(field_max(L::kFb1Displacement.length), d_lsb)};
}

const char* describe(EncodeResult result) {
  switch (result) {
    case EncodeResult::ok: return "frame encoded";
    case EncodeResult::clipped: return "frame encoded; a value was saturated to its field range";
    case EncodeResult::not_finite: return "not encoded: a value was NaN or infinite";
    case EncodeResult::bad_argument: return "not encoded: counter, enum value, node id or configuration out of range";
  }
  return "unknown encode result";
}

const char* describe(DecodeResult result) {
  switch (result) {
    case DecodeResult::ok: return "frame decoded";
    case DecodeResult::wrong_id: return "frame has another identifier than this message";
    case DecodeResult::wrong_format: return "classic frame where CAN FD was expected, or vice versa";
    case DecodeResult::wrong_length: return "frame length does not match the message layout";
    case DecodeResult::bad_crc: return "E2E CRC mismatch: corrupted, or built for another identifier, rig or protocol version";
    case DecodeResult::bad_mux: return "multiplexor does not match the sequence counter";
    case DecodeResult::bad_value: return "unknown enum value, reserved bit set or actuator count mismatch";
    case DecodeResult::bad_config: return "invalid protocol configuration";
  }
  return "unknown decode result";
}

// ---- command -------------------------------------------------------------------------------

EncodeResult encode_command(const Command& command, const Config& config, CanFrame& out) {
  if (!is_valid(config) || command.counter > 15 ||
      static_cast<std::uint8_t>(command.controller_state) > kMaxState) {
    return EncodeResult::bad_argument;
  }
  const unsigned n = config.actuator_count;
  if (!all_finite(command.displacement_m, n)) return EncodeResult::not_finite;
  const double lsb = config.scaling.displacement_lsb_m;
  CanFrame f = blank(command_id(config), is_fd(config), command_length(config));
  bool clipped = false;
  if (is_fd(config)) {
    put_field(f.data, L::kFdCounter, command.counter);
    put_field(f.data, L::kFdCmdControllerState, static_cast<std::uint8_t>(command.controller_state));
    put_field(f.data, L::kFdActuatorCount, n);
    for (unsigned i = 0; i < n; ++i) put_scaled(f, L::fd_cmd_displacement(i), command.displacement_m[i], lsb, 0, clipped);
  } else {
    put_field(f.data, L::kCounter, command.counter);
    put_field(f.data, L::kCmdControllerState, static_cast<std::uint8_t>(command.controller_state));
    for (unsigned i = 0; i < n; ++i) put_scaled(f, L::cmd_displacement(i), command.displacement_m[i], lsb, 0, clipped);
  }
  return finish(f, clipped, out);
}

DecodeResult decode_command(const CanFrame& frame, const Config& config, Command& out) {
  if (!is_valid(config)) return DecodeResult::bad_config;
  const DecodeResult r = check_frame(frame, command_id(config), is_fd(config), command_length(config));
  if (r != DecodeResult::ok) return r;
  const unsigned n = config.actuator_count;
  const double lsb = config.scaling.displacement_lsb_m;
  Command c;
  if (is_fd(config)) {
    if (get_unsigned(frame.data, L::kFdCmdReserved) != 0 || get_unsigned(frame.data, L::kFdActuatorCount) != n ||
        !zero_from(frame, L::fd_cmd_displacement(n).start, 8U * L::kCommandFdLength)) {
      return DecodeResult::bad_value;
    }
    const std::uint32_t state = get_unsigned(frame.data, L::kFdCmdControllerState);
    if (state > kMaxState) return DecodeResult::bad_value;
    c.counter = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kFdCounter));
    c.controller_state = static_cast<ControllerState>(state);
    for (unsigned i = 0; i < n; ++i) c.displacement_m[i] = get_scaled(frame, L::fd_cmd_displacement(i), lsb, 0);
  } else {
    const std::uint32_t state = get_unsigned(frame.data, L::kCmdControllerState);
    if (get_unsigned(frame.data, L::kCmdReserved) != 0 || state > kMaxState) return DecodeResult::bad_value;
    c.counter = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kCounter));
    c.controller_state = static_cast<ControllerState>(state);
    for (unsigned i = 0; i < n; ++i) c.displacement_m[i] = get_scaled(frame, L::cmd_displacement(i), lsb, 0);
  }
  out = c;
  return DecodeResult::ok;
}

// ---- feedback ------------------------------------------------------------------------------

EncodeResult encode_feedback(const Feedback& feedback, const Config& config, CanFrame& out) {
  if (!is_valid(config) || feedback.counter > 15) return EncodeResult::bad_argument;
  const unsigned n = config.actuator_count;
  const bool carries_mask = is_fd(config) || n == 3;
  if (carries_mask && feedback.limit_mask >= (1U << n)) return EncodeResult::bad_argument;
  if (!all_finite(feedback.force_n, n) || !all_finite(feedback.displacement_m, n)) return EncodeResult::not_finite;
  const double d_lsb = config.scaling.displacement_lsb_m;
  const double f_lsb = config.scaling.force_lsb_n;
  CanFrame f = blank(feedback_id(config), is_fd(config), feedback_length(config));
  bool clipped = false;
  if (is_fd(config)) {
    put_field(f.data, L::kFdCounter, feedback.counter);
    put_flags(f, L::kFdFbLimitActive, L::kFdFbFault, L::kFdFbCommandStale, feedback.flags);
    put_field(f.data, L::kFdActuatorCount, n);
    put_field(f.data, L::kFdFbLimitMask, feedback.limit_mask);
    for (unsigned i = 0; i < n; ++i) {
      put_scaled(f, L::fd_fb_displacement(i), feedback.displacement_m[i], d_lsb, 0, clipped);
      put_scaled(f, L::fd_fb_force(i), feedback.force_n[i], f_lsb, 0, clipped);
    }
    return finish(f, clipped, out);
  }
  put_field(f.data, L::kCounter, feedback.counter);
  if (n == 1) {
    put_flags(f, L::kFb1LimitActive, L::kFb1Fault, L::kFb1CommandStale, feedback.flags);
    put_scaled(f, L::kFb1Displacement, feedback.displacement_m[0], d_lsb, 0, clipped);
    put_scaled(f, L::kFb1Force, feedback.force_n[0], f_lsb, 0, clipped);
  } else if (n == 2) {
    const unsigned slot = feedback.counter % 2U;
    put_field(f.data, L::kFb2Mux, slot);
    put_flags(f, L::kFb2LimitActive, L::kFb2Fault, L::kFb2CommandStale, feedback.flags);
    for (unsigned i = 0; i < 2; ++i) put_scaled(f, L::fb2_force(i), feedback.force_n[i], f_lsb, 0, clipped);
    put_scaled(f, L::kFb2Displacement, feedback.displacement_m[slot], d_lsb, 0, clipped);
  } else {
    const unsigned slot = feedback.counter % 4U;
    put_field(f.data, L::kFb3Mux, slot);
    for (unsigned i = 0; i < 3; ++i) {
      put_scaled(f, L::fb3_force(i), feedback.force_n[i], f_lsb, L::kFb3ForceShift, clipped);
    }
    if (slot < 3) {
      put_scaled(f, L::kFb3Displacement, feedback.displacement_m[slot], d_lsb, L::kFb3DisplacementShift, clipped);
    } else {
      put_flags(f, L::kFb3LimitActive, L::kFb3Fault, L::kFb3CommandStale, feedback.flags);
      put_field(f.data, L::kFb3LimitMask, feedback.limit_mask);
    }
  }
  return finish(f, clipped, out);
}

DecodeResult decode_feedback(const CanFrame& frame, const Config& config, Feedback& out) {
  if (!is_valid(config)) return DecodeResult::bad_config;
  const DecodeResult r = check_frame(frame, feedback_id(config), is_fd(config), feedback_length(config));
  if (r != DecodeResult::ok) return r;
  const unsigned n = config.actuator_count;
  const double d_lsb = config.scaling.displacement_lsb_m;
  const double f_lsb = config.scaling.force_lsb_n;
  Feedback fb;
  if (is_fd(config)) {
    const std::uint32_t mask = get_unsigned(frame.data, L::kFdFbLimitMask);
    if (get_unsigned(frame.data, L::kFdFbReserved) != 0 || get_unsigned(frame.data, L::kFdFbReserved2) != 0 ||
        get_unsigned(frame.data, L::kFdActuatorCount) != n || mask >= (1U << n) ||
        !zero_from(frame, L::fd_fb_displacement(n).start, L::fd_fb_force(0).start) ||
        !zero_from(frame, L::fd_fb_force(n).start, 8U * L::kFeedbackFdLength)) {
      return DecodeResult::bad_value;
    }
    fb.counter = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kFdCounter));
    fb.flags = get_flags(frame, L::kFdFbLimitActive, L::kFdFbFault, L::kFdFbCommandStale);
    fb.limit_mask = static_cast<std::uint8_t>(mask);
    for (unsigned i = 0; i < n; ++i) {
      fb.displacement_m[i] = get_scaled(frame, L::fd_fb_displacement(i), d_lsb, 0);
      fb.force_n[i] = get_scaled(frame, L::fd_fb_force(i), f_lsb, 0);
    }
    fb.displacement_mask = static_cast<std::uint8_t>((1U << n) - 1U);
    out = fb;
    return DecodeResult::ok;
  }
  fb.counter = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kCounter));
  if (n == 1) {
    if (get_unsigned(frame.data, L::kFb1Reserved) != 0) return DecodeResult::bad_value;
    fb.flags = get_flags(frame, L::kFb1LimitActive, L::kFb1Fault, L::kFb1CommandStale);
    fb.displacement_m[0] = get_scaled(frame, L::kFb1Displacement, d_lsb, 0);
    fb.force_n[0] = get_scaled(frame, L::kFb1Force, f_lsb, 0);
    fb.displacement_mask = 1;
  } else if (n == 2) {
    const unsigned slot = get_unsigned(frame.data, L::kFb2Mux);
    if (slot != fb.counter % 2U) return DecodeResult::bad_mux;
    fb.flags = get_flags(frame, L::kFb2LimitActive, L::kFb2Fault, L::kFb2CommandStale);
    for (unsigned i = 0; i < 2; ++i) fb.force_n[i] = get_scaled(frame, L::fb2_force(i), f_lsb, 0);
    fb.displacement_m[slot] = get_scaled(frame, L::kFb2Displacement, d_lsb, 0);
    fb.displacement_mask = static_cast<std::uint8_t>(1U << slot);
  } else {
    const unsigned slot = get_unsigned(frame.data, L::kFb3Mux);
    if (slot != fb.counter % 4U) return DecodeResult::bad_mux;
    for (unsigned i = 0; i < 3; ++i) fb.force_n[i] = get_scaled(frame, L::fb3_force(i), f_lsb, L::kFb3ForceShift);
    if (slot < 3) {
      fb.displacement_m[slot] = get_scaled(frame, L::kFb3Displacement, d_lsb, L::kFb3DisplacementShift);
      fb.displacement_mask = static_cast<std::uint8_t>(1U << slot);
      fb.flags_present = false;
    } else {
      if (get_unsigned(frame.data, L::kFb3Reserved) != 0) return DecodeResult::bad_value;
      fb.flags = get_flags(frame, L::kFb3LimitActive, L::kFb3Fault, L::kFb3CommandStale);
      fb.limit_mask = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kFb3LimitMask));
      fb.displacement_mask = 0;
    }
  }
  out = fb;
  return DecodeResult::ok;
}

// ---- heartbeat and status --------------------------------------------------------------------

EncodeResult encode_heartbeat(const Heartbeat& heartbeat, std::uint16_t id_offset, CanFrame& out) {
  if (!is_valid_id_offset(id_offset) || heartbeat.node_id < 1 || heartbeat.node_id > kMaxNodeId ||
      heartbeat.counter > 15 || heartbeat.state > kMaxState) {
    return EncodeResult::bad_argument;
  }
  CanFrame f = blank(ids::kHeartbeatBase + heartbeat.node_id + id_offset, false, L::kHeartbeatLength);
  put_field(f.data, L::kCounter, heartbeat.counter);
  put_field(f.data, L::kHbState, heartbeat.state);
  return finish(f, false, out);
}

DecodeResult decode_heartbeat(const CanFrame& frame, std::uint8_t node_id, std::uint16_t id_offset,
                              Heartbeat& out) {
  if (!is_valid_id_offset(id_offset) || node_id < 1 || node_id > kMaxNodeId) return DecodeResult::bad_config;
  const DecodeResult r = check_frame(frame, ids::kHeartbeatBase + node_id + id_offset, false, L::kHeartbeatLength);
  if (r != DecodeResult::ok) return r;
  Heartbeat hb;
  hb.node_id = node_id;
  hb.counter = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kCounter));
  hb.state = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kHbState));
  if (hb.state > kMaxState) return DecodeResult::bad_value;
  out = hb;
  return DecodeResult::ok;
}

EncodeResult encode_controller_status(const ControllerStatus& status, std::uint16_t id_offset, CanFrame& out) {
  if (!is_valid_id_offset(id_offset) || status.counter > 15 ||
      static_cast<std::uint8_t>(status.state) > kMaxState ||
      static_cast<std::uint8_t>(status.trip_reason) > kMaxTripReason || status.trip_actuator > kMaxFdActuators) {
    return EncodeResult::bad_argument;
  }
  CanFrame f = blank(ids::kStatusBase + kControllerNodeId + id_offset, false, L::kControllerStatusLength);
  put_field(f.data, L::kCounter, status.counter);
  put_field(f.data, L::kCsState, static_cast<std::uint8_t>(status.state));
  put_field(f.data, L::kCsTripReason, static_cast<std::uint8_t>(status.trip_reason));
  put_field(f.data, L::kCsTripActuator, status.trip_actuator);
  return finish(f, false, out);
}

DecodeResult decode_controller_status(const CanFrame& frame, std::uint16_t id_offset, ControllerStatus& out) {
  if (!is_valid_id_offset(id_offset)) return DecodeResult::bad_config;
  const DecodeResult r =
      check_frame(frame, ids::kStatusBase + kControllerNodeId + id_offset, false, L::kControllerStatusLength);
  if (r != DecodeResult::ok) return r;
  const std::uint32_t state = get_unsigned(frame.data, L::kCsState);
  const std::uint32_t reason = get_unsigned(frame.data, L::kCsTripReason);
  const std::uint32_t actuator = get_unsigned(frame.data, L::kCsTripActuator);
  if (get_unsigned(frame.data, L::kCsReserved) != 0 || state > kMaxState || reason > kMaxTripReason ||
      actuator > kMaxFdActuators) {
    return DecodeResult::bad_value;
  }
  ControllerStatus s;
  s.counter = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kCounter));
  s.state = static_cast<ControllerState>(state);
  s.trip_reason = static_cast<TripReason>(reason);
  s.trip_actuator = static_cast<std::uint8_t>(actuator);
  out = s;
  return DecodeResult::ok;
}

EncodeResult encode_node_status(const NodeStatus& status, std::uint16_t id_offset, CanFrame& out) {
  if (!is_valid_id_offset(id_offset) || status.node_id <= kControllerNodeId || status.node_id > kMaxNodeId ||
      status.counter > 15 || static_cast<std::uint8_t>(status.state) > kMaxState) {
    return EncodeResult::bad_argument;
  }
  CanFrame f = blank(ids::kStatusBase + status.node_id + id_offset, false, L::kNodeStatusLength);
  put_field(f.data, L::kCounter, status.counter);
  put_field(f.data, L::kNsState, static_cast<std::uint8_t>(status.state));
  put_field(f.data, L::kNsFaults, status.faults);
  put_field(f.data, L::kNsLimitMask, status.limit_mask);
  put_field(f.data, L::kNsCommandErrors, status.command_errors);
  return finish(f, false, out);
}

DecodeResult decode_node_status(const CanFrame& frame, std::uint8_t node_id, std::uint16_t id_offset,
                                NodeStatus& out) {
  if (!is_valid_id_offset(id_offset) || node_id <= kControllerNodeId || node_id > kMaxNodeId) {
    return DecodeResult::bad_config;
  }
  const DecodeResult r = check_frame(frame, ids::kStatusBase + node_id + id_offset, false, L::kNodeStatusLength);
  if (r != DecodeResult::ok) return r;
  const std::uint32_t state = get_unsigned(frame.data, L::kNsState);
  if (state > kMaxState) return DecodeResult::bad_value;
  NodeStatus s;
  s.node_id = node_id;
  s.counter = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kCounter));
  s.state = static_cast<NodeState>(state);
  s.faults = static_cast<std::uint16_t>(get_unsigned(frame.data, L::kNsFaults));
  s.limit_mask = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kNsLimitMask));
  s.command_errors = static_cast<std::uint8_t>(get_unsigned(frame.data, L::kNsCommandErrors));
  out = s;
  return DecodeResult::ok;
}

}  // namespace rths::protocol
