// Prints frames made by the rths protocol encoders, one JSON object per line, each with the values
// our own decoders read back, under the DBC's signal names:
//   {"id":257,"fd":false,"data":"a1b2...","message":"Feedback1","signals":{"Counter":3,...}}
// check_dbc_with_canmatrix.py decodes the same bytes with canmatrix (a DBC tool independent of
// this code) from firmware/protocol/rths.dbc and compares. Deterministic: a fixed random seed.

#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "rths/protocol/messages.hpp"

using namespace rths::protocol;

namespace {

struct Vector {
  CanFrame frame{};
  std::string message;
  std::vector<std::pair<std::string, double>> signals;
};

std::string hex(const CanFrame& f) {
  std::string s;
  char b[3];
  for (int i = 0; i < f.len; ++i) {
    std::snprintf(b, sizeof b, "%02x", f.data[static_cast<std::size_t>(i)]);
    s += b;
  }
  return s;
}

void print(const Vector& v) {
  std::printf("{\"id\":%u,\"fd\":%s,\"data\":\"%s\",\"message\":\"%s\",\"signals\":{", v.frame.id, v.frame.fd ? "true" : "false",
              hex(v.frame).c_str(), v.message.c_str());
  for (std::size_t i = 0; i < v.signals.size(); ++i)
    std::printf("%s\"%s\":%.17g", i ? "," : "", v.signals[i].first.c_str(), v.signals[i].second);
  std::printf("}}\n");
}

std::string indexed(const char* base, unsigned i) { return std::string(base) + std::to_string(i + 1); }

bool fail(const char* what) {
  std::fprintf(stderr, "protocol_vectors: %s\n", what);
  return false;
}

bool command_vectors(std::mt19937& rng, const Config& cfg, const char* name, std::vector<Vector>& out) {
  std::uniform_real_distribution<double> disp(-0.16, 0.16);
  for (int k = 0; k < 8; ++k) {
    Command c;
    c.counter = static_cast<std::uint8_t>(k);
    c.controller_state = static_cast<ControllerState>(k % 5);
    for (unsigned i = 0; i < cfg.actuator_count; ++i) c.displacement_m[i] = disp(rng);
    Vector v;
    v.message = name;
    if (encode_command(c, cfg, v.frame) != EncodeResult::ok) return fail("encode_command");
    Command d;
    if (decode_command(v.frame, cfg, d) != DecodeResult::ok) return fail("decode_command");
    v.signals = {{"Counter", d.counter}, {"ControllerState", static_cast<double>(d.controller_state)}};
    if (cfg.profile == Profile::fd) v.signals.emplace_back("ActuatorCount", cfg.actuator_count);
    for (unsigned i = 0; i < cfg.actuator_count; ++i) v.signals.emplace_back(indexed("Displacement", i), d.displacement_m[i]);
    // FD frames have a slot for every actuator; the unused ones are sent as zero.
    if (cfg.profile == Profile::fd)
      for (unsigned i = cfg.actuator_count; i < kMaxFdActuators; ++i) v.signals.emplace_back(indexed("Displacement", i), 0.0);
    out.push_back(v);
  }
  return true;
}

bool feedback_vectors(std::mt19937& rng, const Config& cfg, const char* name, std::vector<Vector>& out) {
  std::uniform_real_distribution<double> disp(-0.16, 0.16), force(-16000.0, 16000.0);
  for (int k = 0; k < 16; ++k) {
    Feedback fb;
    fb.counter = static_cast<std::uint8_t>(k);
    fb.flags = NodeFlags{(k & 1) != 0, (k & 2) != 0, (k & 4) != 0};
    fb.limit_mask = static_cast<std::uint8_t>(rng() & ((1u << cfg.actuator_count) - 1u));
    for (unsigned i = 0; i < cfg.actuator_count; ++i) {
      fb.displacement_m[i] = disp(rng);
      fb.force_n[i] = cfg.profile == Profile::classic && cfg.actuator_count < 3 ? force(rng) / 1.01 : force(rng);
    }
    Vector v;
    v.message = name;
    if (encode_feedback(fb, cfg, v.frame) != EncodeResult::ok) return fail("encode_feedback");
    Feedback d;
    if (decode_feedback(v.frame, cfg, d) != DecodeResult::ok) return fail("decode_feedback");
    v.signals = {{"Counter", d.counter}};
    if (d.flags_present) {
      v.signals.emplace_back("LimitActive", d.flags.limit_active);
      v.signals.emplace_back("Fault", d.flags.fault);
      v.signals.emplace_back("CommandStale", d.flags.command_stale);
    }
    const bool has_limit_mask = cfg.profile == Profile::fd || (cfg.actuator_count == 3 && d.flags_present);
    if (has_limit_mask) v.signals.emplace_back("LimitMask", d.limit_mask);
    if (cfg.profile == Profile::fd) v.signals.emplace_back("ActuatorCount", cfg.actuator_count);
    for (unsigned i = 0; i < cfg.actuator_count; ++i) {
      v.signals.emplace_back(indexed("Force", i), d.force_n[i]);
      if (d.displacement_mask & (1u << i)) v.signals.emplace_back(indexed("Displacement", i), d.displacement_m[i]);
    }
    if (cfg.profile == Profile::fd)
      for (unsigned i = cfg.actuator_count; i < kMaxFdActuators; ++i) {
        v.signals.emplace_back(indexed("Force", i), 0.0);
        v.signals.emplace_back(indexed("Displacement", i), 0.0);
      }
    out.push_back(v);
  }
  return true;
}

bool status_vectors(std::vector<Vector>& out) {
  for (int k = 0; k <= kMaxTripReason; ++k) {
    ControllerStatus st{static_cast<std::uint8_t>(k % 16), static_cast<ControllerState>(k % 5), static_cast<TripReason>(k),
                        static_cast<std::uint8_t>(k % 9)};
    Vector v;
    v.message = "ControllerStatus";
    if (encode_controller_status(st, 0, v.frame) != EncodeResult::ok) return fail("encode_controller_status");
    ControllerStatus d;
    if (decode_controller_status(v.frame, 0, d) != DecodeResult::ok) return fail("decode_controller_status");
    v.signals = {{"Counter", d.counter}, {"ControllerState", static_cast<double>(d.state)},
                 {"TripReason", static_cast<double>(d.trip_reason)}, {"TripActuator", d.trip_actuator}};
    out.push_back(v);

    NodeStatus ns;
    ns.counter = static_cast<std::uint8_t>(k % 16);
    ns.state = static_cast<NodeState>(k % 5);
    ns.faults = static_cast<std::uint16_t>((1u << (k % 11)) | (k & 1));
    ns.limit_mask = static_cast<std::uint8_t>(k * 37);
    ns.command_errors = static_cast<std::uint8_t>(k * 19);
    Vector w;
    w.message = "ActuatorNodeStatus";
    if (encode_node_status(ns, 0, w.frame) != EncodeResult::ok) return fail("encode_node_status");
    NodeStatus e;
    if (decode_node_status(w.frame, kDefaultActuatorNodeId, 0, e) != DecodeResult::ok) return fail("decode_node_status");
    w.signals = {{"Counter", e.counter}, {"NodeState", static_cast<double>(e.state)}, {"Faults", e.faults},
                 {"LimitMask", e.limit_mask}, {"CommandErrors", e.command_errors}};
    out.push_back(w);

    for (std::uint8_t node : {kControllerNodeId, kDefaultActuatorNodeId}) {
      Heartbeat hb{node, static_cast<std::uint8_t>(k % 16), static_cast<std::uint8_t>(k % 5)};
      Vector h;
      h.message = node == kControllerNodeId ? "ControllerHeartbeat" : "ActuatorNodeHeartbeat";
      if (encode_heartbeat(hb, 0, h.frame) != EncodeResult::ok) return fail("encode_heartbeat");
      Heartbeat g;
      if (decode_heartbeat(h.frame, node, 0, g) != DecodeResult::ok) return fail("decode_heartbeat");
      h.signals = {{"Counter", g.counter}, {node == kControllerNodeId ? "ControllerState" : "NodeState", g.state}};
      out.push_back(h);
    }
  }
  return true;
}

}  // namespace

int main() {
  std::mt19937 rng(20261214);
  std::vector<Vector> vectors;
  bool ok = true;
  const char* cmd_names[] = {"Command1", "Command2", "Command3"};
  const char* fb_names[] = {"Feedback1", "Feedback2", "Feedback3"};
  for (std::uint8_t n = 1; n <= 3; ++n) {
    Config cfg;
    cfg.actuator_count = n;
    ok = ok && command_vectors(rng, cfg, cmd_names[n - 1], vectors) && feedback_vectors(rng, cfg, fb_names[n - 1], vectors);
  }
  for (std::uint8_t n : {1, 5, 8}) {
    Config cfg;
    cfg.profile = Profile::fd;
    cfg.actuator_count = n;
    ok = ok && command_vectors(rng, cfg, "CommandFd", vectors) && feedback_vectors(rng, cfg, "FeedbackFd", vectors);
  }
  ok = ok && status_vectors(vectors);
  if (!ok) return 1;
  for (const Vector& v : vectors) print(v);
  return 0;
}
