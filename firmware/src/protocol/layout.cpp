// The machine-readable message table (layout.hpp). Built from the same Field constants the
// codecs use, so the table, the codecs and (through the unit test) the DBC cannot drift apart.
#include <array>
#include <cstdint>
#include <span>

#include "rths/protocol/layout.hpp"

namespace rths::protocol {
namespace {

namespace L = layout;
using Q = Quantity;

constexpr SignalSpec raw(const char* name, Field f, std::int8_t mux = -1) { return {name, f, Q::raw, 0, mux}; }
constexpr SignalSpec disp(const char* name, Field f, std::int8_t shift = 0, std::int8_t mux = -1) {
  return {name, f, Q::displacement, shift, mux};
}
constexpr SignalSpec force(const char* name, Field f, std::int8_t shift = 0, std::int8_t mux = -1) {
  return {name, f, Q::force, shift, mux};
}

constexpr std::array kCommand1 = {
    raw("Crc", L::kCrc8), raw("Counter", L::kCounter), raw("ControllerState", L::kCmdControllerState),
    disp("Displacement1", L::cmd_displacement(0)),
};
constexpr std::array kCommand2 = {
    raw("Crc", L::kCrc8), raw("Counter", L::kCounter), raw("ControllerState", L::kCmdControllerState),
    disp("Displacement1", L::cmd_displacement(0)), disp("Displacement2", L::cmd_displacement(1)),
};
constexpr std::array kCommand3 = {
    raw("Crc", L::kCrc8), raw("Counter", L::kCounter), raw("ControllerState", L::kCmdControllerState),
    disp("Displacement1", L::cmd_displacement(0)), disp("Displacement2", L::cmd_displacement(1)),
    disp("Displacement3", L::cmd_displacement(2)),
};
constexpr std::array kFeedback1 = {
    raw("Crc", L::kCrc8), raw("Counter", L::kCounter), raw("LimitActive", L::kFb1LimitActive),
    raw("Fault", L::kFb1Fault), raw("CommandStale", L::kFb1CommandStale),
    disp("Displacement1", L::kFb1Displacement), force("Force1", L::kFb1Force),
};
constexpr std::array kFeedback2 = {
    raw("Crc", L::kCrc8), raw("Counter", L::kCounter), raw("Mux", L::kFb2Mux, -2),
    raw("LimitActive", L::kFb2LimitActive), raw("Fault", L::kFb2Fault), raw("CommandStale", L::kFb2CommandStale),
    force("Force1", L::fb2_force(0)), force("Force2", L::fb2_force(1)),
    disp("Displacement1", L::kFb2Displacement, 0, 0), disp("Displacement2", L::kFb2Displacement, 0, 1),
};
constexpr std::array kFeedback3 = {
    raw("Crc", L::kCrc8), raw("Counter", L::kCounter), raw("Mux", L::kFb3Mux, -2),
    force("Force1", L::fb3_force(0), L::kFb3ForceShift), force("Force2", L::fb3_force(1), L::kFb3ForceShift),
    force("Force3", L::fb3_force(2), L::kFb3ForceShift),
    disp("Displacement1", L::kFb3Displacement, L::kFb3DisplacementShift, 0),
    disp("Displacement2", L::kFb3Displacement, L::kFb3DisplacementShift, 1),
    disp("Displacement3", L::kFb3Displacement, L::kFb3DisplacementShift, 2),
    raw("LimitActive", L::kFb3LimitActive, 3), raw("Fault", L::kFb3Fault, 3),
    raw("CommandStale", L::kFb3CommandStale, 3), raw("LimitMask", L::kFb3LimitMask, 3),
};
constexpr std::array kCommandFd = {
    raw("Crc", L::kCrc16), raw("Counter", L::kFdCounter), raw("ControllerState", L::kFdCmdControllerState),
    raw("ActuatorCount", L::kFdActuatorCount),
    disp("Displacement1", L::fd_cmd_displacement(0)), disp("Displacement2", L::fd_cmd_displacement(1)),
    disp("Displacement3", L::fd_cmd_displacement(2)), disp("Displacement4", L::fd_cmd_displacement(3)),
    disp("Displacement5", L::fd_cmd_displacement(4)), disp("Displacement6", L::fd_cmd_displacement(5)),
    disp("Displacement7", L::fd_cmd_displacement(6)), disp("Displacement8", L::fd_cmd_displacement(7)),
};
constexpr std::array kFeedbackFd = {
    raw("Crc", L::kCrc16), raw("Counter", L::kFdCounter), raw("LimitActive", L::kFdFbLimitActive),
    raw("Fault", L::kFdFbFault), raw("CommandStale", L::kFdFbCommandStale),
    raw("ActuatorCount", L::kFdActuatorCount), raw("LimitMask", L::kFdFbLimitMask),
    disp("Displacement1", L::fd_fb_displacement(0)), disp("Displacement2", L::fd_fb_displacement(1)),
    disp("Displacement3", L::fd_fb_displacement(2)), disp("Displacement4", L::fd_fb_displacement(3)),
    disp("Displacement5", L::fd_fb_displacement(4)), disp("Displacement6", L::fd_fb_displacement(5)),
    disp("Displacement7", L::fd_fb_displacement(6)), disp("Displacement8", L::fd_fb_displacement(7)),
    force("Force1", L::fd_fb_force(0)), force("Force2", L::fd_fb_force(1)),
    force("Force3", L::fd_fb_force(2)), force("Force4", L::fd_fb_force(3)),
    force("Force5", L::fd_fb_force(4)), force("Force6", L::fd_fb_force(5)),
    force("Force7", L::fd_fb_force(6)), force("Force8", L::fd_fb_force(7)),
};
constexpr std::array kControllerStatus = {
    raw("Crc", L::kCrc8), raw("Counter", L::kCounter), raw("ControllerState", L::kCsState),
    raw("TripReason", L::kCsTripReason), raw("TripActuator", L::kCsTripActuator),
};
constexpr std::array kNodeStatus = {
    raw("Crc", L::kCrc8), raw("Counter", L::kCounter), raw("NodeState", L::kNsState),
    raw("Faults", L::kNsFaults), raw("LimitMask", L::kNsLimitMask), raw("CommandErrors", L::kNsCommandErrors),
};
constexpr std::array kControllerHeartbeat = {
    raw("Crc", L::kCrc8), raw("Counter", L::kCounter), raw("ControllerState", L::kHbState),
};
constexpr std::array kNodeHeartbeat = {
    raw("Crc", L::kCrc8), raw("Counter", L::kCounter), raw("NodeState", L::kHbState),
};

constexpr std::array<MessageSpec, 12> kMessages = {{
    {"Command1", ids::kCommand1, L::command_length(1), false, kCommand1},
    {"Feedback1", ids::kFeedback1, L::kFeedback1Length, false, kFeedback1},
    {"Command2", ids::kCommand2, L::command_length(2), false, kCommand2},
    {"Feedback2", ids::kFeedback2, L::kFeedback2Length, false, kFeedback2},
    {"Command3", ids::kCommand3, L::command_length(3), false, kCommand3},
    {"Feedback3", ids::kFeedback3, L::kFeedback3Length, false, kFeedback3},
    {"CommandFd", ids::kCommandFd, L::kCommandFdLength, true, kCommandFd},
    {"FeedbackFd", ids::kFeedbackFd, L::kFeedbackFdLength, true, kFeedbackFd},
    {"ControllerStatus", ids::kStatusBase + kControllerNodeId, L::kControllerStatusLength, false, kControllerStatus},
    {"ActuatorNodeStatus", ids::kStatusBase + kDefaultActuatorNodeId, L::kNodeStatusLength, false, kNodeStatus},
    {"ControllerHeartbeat", ids::kHeartbeatBase + kControllerNodeId, L::kHeartbeatLength, false, kControllerHeartbeat},
    {"ActuatorNodeHeartbeat", ids::kHeartbeatBase + kDefaultActuatorNodeId, L::kHeartbeatLength, false,
     kNodeHeartbeat},
}};

}  // namespace

std::span<const MessageSpec> message_specs() { return kMessages; }

}  // namespace rths::protocol
