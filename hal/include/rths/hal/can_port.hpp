#pragma once
// A CAN port as the controller sees it: non-blocking send and receive with receive timestamps and
// plain counters (ArduPilot AP_HAL style: return codes, never exceptions, never silent).
// Backends: LoopbackCan (in-process, for unit tests) and SocketCanPort (hal/linux, Linux only).

#include <cstdint>

#include "rths/hal/can_frame.hpp"

namespace rths::hal {

enum class CanStatus : std::uint8_t {
  ok,
  would_block,     // nothing to receive / the transmit queue is full right now (EAGAIN)
  no_buffer,       // the OS or the driver dropped the frame for lack of buffers (ENOBUFS)
  bus_off,         // the controller is bus-off: nothing is sent until it recovers
  error,           // any other failure of the backend
  invalid_frame,   // refused before sending: identifier above 0x7FF or a length the frame type cannot carry
  fd_unsupported,  // refused before sending: a CAN FD frame on a port (or interface) that is classic only
};

// The fault-confinement state of the node's CAN controller (ISO 11898-1), as far as the backend
// knows it. Backends without error reporting (LoopbackCan) always say error_active.
enum class BusState : std::uint8_t {
  error_active,   // normal operation
  error_warning,  // an error counter reached 96: still sending, the bus is degraded
  error_passive,  // an error counter reached 128: sends passive error flags only
  bus_off,        // the transmit error counter passed 255: the controller has left the bus
};

struct CanCounters {
  std::uint32_t sent = 0;
  std::uint32_t received = 0;
  std::uint32_t send_would_block = 0;
  std::uint32_t send_no_buffer = 0;
  std::uint32_t receive_dropped = 0;  // frames lost before they could be read (queue overflow)
  std::uint32_t error_frames = 0;
  std::uint32_t bus_off_events = 0;
  std::uint32_t receive_would_block = 0;  // receive() calls that found nothing (EAGAIN): the normal idle case
};

struct ReceivedFrame {
  CanFrame frame{};
  std::uint64_t timestamp_ns = 0;           // monotonic time of reception
  std::uint64_t hardware_timestamp_ns = 0;  // the controller's own clock, when the backend has one; else 0
  bool own = false;                         // this port's own frame, looped back (SocketCAN receive_own)
};

// Non-copyable: a port is one piece of hardware.
class CanPort {
 public:
  CanPort() = default;
  CanPort(const CanPort&) = delete;
  CanPort& operator=(const CanPort&) = delete;
  virtual ~CanPort() = default;

  // Queues one frame for transmission; never blocks. Cost: backend-defined, O(1) here.
  virtual CanStatus send(const CanFrame& frame) = 0;
  // Takes the oldest received frame, or returns would_block when there is none; never blocks.
  virtual CanStatus receive(ReceivedFrame& out) = 0;
  virtual const CanCounters& counters() const = 0;
  // The controller's fault-confinement state as last reported (no I/O; O(1)).
  virtual BusState bus_state() const { return BusState::error_active; }
};

constexpr const char* to_string(CanStatus s) {
  switch (s) {
    case CanStatus::ok: return "ok";
    case CanStatus::would_block: return "would block";
    case CanStatus::no_buffer: return "no buffer space";
    case CanStatus::bus_off: return "bus-off";
    case CanStatus::error: return "error";
    case CanStatus::invalid_frame: return "invalid frame";
    case CanStatus::fd_unsupported: return "CAN FD not supported on this port";
  }
  return "unknown";
}

constexpr const char* to_string(BusState s) {
  switch (s) {
    case BusState::error_active: return "error-active";
    case BusState::error_warning: return "error-warning";
    case BusState::error_passive: return "error-passive";
    case BusState::bus_off: return "bus-off";
  }
  return "unknown";
}

}  // namespace rths::hal
