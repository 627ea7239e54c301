#include "frame_decoder.hpp"

#include "rths/protocol/layout.hpp"

namespace rths::sim {

namespace {

std::string indexed(const char* base, unsigned i) { return std::string(base) + std::to_string(i + 1); }

void add_flags(DecodedMessage& m, const protocol::Feedback& fb) {
  if (!fb.flags_present) return;
  m.signals.emplace_back("LimitActive", fb.flags.limit_active);
  m.signals.emplace_back("Fault", fb.flags.fault);
  m.signals.emplace_back("CommandStale", fb.flags.command_stale);
}

}  // namespace

DecodedMessage decode_message(const hal::CanFrame& frame, const protocol::Scaling& scaling, std::uint16_t id_offset) {
  DecodedMessage m;
  if (frame.id < id_offset) return m;
  const std::uint32_t id = frame.id - id_offset;
  namespace ids = protocol::ids;
  if (id >= ids::kCommand1 && id <= ids::kFeedbackFd) {
    protocol::Config cfg;
    cfg.scaling = scaling;
    cfg.id_offset = id_offset;
    const bool fd = id >= ids::kCommandFd;
    const bool command = (id - ids::kCommand1) % 2 == 0;
    if (fd) {
      cfg.profile = protocol::Profile::fd;
      cfg.actuator_count = frame.len > 3 ? frame.data[3] : 0;  // the ActuatorCount byte
      if (cfg.actuator_count < 1 || cfg.actuator_count > protocol::kMaxFdActuators) cfg.actuator_count = 1;
    } else {
      cfg.actuator_count = static_cast<std::uint8_t>((id - ids::kCommand1) / 2 + 1);
    }
    const unsigned n = cfg.actuator_count;
    if (command) {
      m.name = fd ? "CommandFd" : indexed("Command", n - 1);
      protocol::Command c;
      m.result = protocol::decode_command(frame, cfg, c);
      if (m.result != protocol::DecodeResult::ok) return m;
      m.counter = c.counter;
      m.signals = {{"Counter", c.counter}, {"ControllerState", static_cast<double>(c.controller_state)}};
      for (unsigned i = 0; i < n; ++i) m.signals.emplace_back(indexed("Displacement", i), c.displacement_m[i]);
    } else {
      m.name = fd ? "FeedbackFd" : indexed("Feedback", n - 1);
      protocol::Feedback f;
      m.result = protocol::decode_feedback(frame, cfg, f);
      if (m.result != protocol::DecodeResult::ok) return m;
      m.counter = f.counter;
      m.signals = {{"Counter", f.counter}};
      add_flags(m, f);
      for (unsigned i = 0; i < n; ++i) {
        m.signals.emplace_back(indexed("Force", i), f.force_n[i]);
        if (f.displacement_mask & (1u << i)) m.signals.emplace_back(indexed("Displacement", i), f.displacement_m[i]);
      }
      if (fd || (n == 3 && f.flags_present)) m.signals.emplace_back("LimitMask", f.limit_mask);
    }
    return m;
  }
  if (id == ids::kStatusBase + protocol::kControllerNodeId) {
    m.name = "ControllerStatus";
    protocol::ControllerStatus s;
    m.result = protocol::decode_controller_status(frame, id_offset, s);
    if (m.result != protocol::DecodeResult::ok) return m;
    m.counter = s.counter;
    m.signals = {{"Counter", s.counter}, {"ControllerState", static_cast<double>(s.state)},
                 {"TripReason", static_cast<double>(s.trip_reason)}, {"TripActuator", s.trip_actuator}};
    return m;
  }
  if (id > ids::kStatusBase + protocol::kControllerNodeId && id <= ids::kStatusBase + protocol::kMaxNodeId) {
    const auto node = static_cast<std::uint8_t>(id - ids::kStatusBase);
    m.name = "ActuatorNodeStatus";
    protocol::NodeStatus s;
    m.result = protocol::decode_node_status(frame, node, id_offset, s);
    if (m.result != protocol::DecodeResult::ok) return m;
    m.counter = s.counter;
    m.signals = {{"Counter", s.counter},      {"NodeState", static_cast<double>(s.state)}, {"Faults", s.faults},
                 {"LimitMask", s.limit_mask}, {"CommandErrors", s.command_errors},      {"NodeId", node}};
    return m;
  }
  if (id > ids::kHeartbeatBase && id <= ids::kHeartbeatBase + protocol::kMaxNodeId) {
    const auto node = static_cast<std::uint8_t>(id - ids::kHeartbeatBase);
    m.name = node == protocol::kControllerNodeId ? "ControllerHeartbeat" : "ActuatorNodeHeartbeat";
    protocol::Heartbeat h;
    m.result = protocol::decode_heartbeat(frame, node, id_offset, h);
    if (m.result != protocol::DecodeResult::ok) return m;
    m.counter = h.counter;
    m.signals = {{"Counter", h.counter}, {node == protocol::kControllerNodeId ? "ControllerState" : "NodeState", h.state},
                 {"NodeId", node}};
    return m;
  }
  return m;
}

DecodedMessage decode_logged_frame(const hal::LoggedFrame& frame, const protocol::Scaling& scaling,
                                   std::uint16_t id_offset) {
  DecodedMessage m;
  if (frame.flags & hal::kLogError) {
    m.kind = FrameKind::error;
    m.name = "ErrorFrame";
    m.signals = {{"ErrorClass", frame.frame.id}};
    return m;
  }
  if (frame.flags & hal::kLogExtended) {
    m.kind = FrameKind::extended;
    return m;
  }
  if (frame.flags & hal::kLogRemote) {
    m.kind = FrameKind::remote;
    return m;
  }
  return decode_message(frame.frame, scaling, id_offset);
}

const char* status_name(const DecodedMessage& m) {
  switch (m.kind) {
    case FrameKind::error: return "error_frame";
    case FrameKind::remote: return "remote_frame";
    case FrameKind::extended: return "extended_id";
    case FrameKind::data: break;
  }
  switch (m.result) {
    case protocol::DecodeResult::ok: return "ok";
    case protocol::DecodeResult::wrong_id: return "not_rths";
    case protocol::DecodeResult::wrong_format: return "wrong_format";
    case protocol::DecodeResult::wrong_length: return "wrong_length";
    case protocol::DecodeResult::bad_crc: return "bad_crc";
    case protocol::DecodeResult::bad_mux: return "bad_mux";
    case protocol::DecodeResult::bad_value: return "bad_value";
    case protocol::DecodeResult::bad_config: return "bad_config";
  }
  return "?";
}

}  // namespace rths::sim
