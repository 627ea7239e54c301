#pragma once
// A CAN port as the controller sees it: non-blocking send and receive with receive timestamps and
// plain counters (ArduPilot AP_HAL style: return codes, never exceptions, never silent).
// Backends: LoopbackCan (in-process, for unit tests), and the Linux SocketCAN port (issue 4).

#include <cstdint>

#include "rths/hal/can_frame.hpp"

namespace rths::hal {

enum class CanStatus : std::uint8_t {
  ok,
  would_block,  // nothing to receive / the transmit queue is full right now (EAGAIN)
  no_buffer,    // the OS or the driver dropped the frame for lack of buffers (ENOBUFS)
  bus_off,      // the controller is bus-off: nothing is sent until it recovers
  error,        // any other failure of the backend
};

struct CanCounters {
  std::uint32_t sent = 0;
  std::uint32_t received = 0;
  std::uint32_t send_would_block = 0;
  std::uint32_t send_no_buffer = 0;
  std::uint32_t receive_dropped = 0;  // frames lost before they could be read (queue overflow)
  std::uint32_t error_frames = 0;
  std::uint32_t bus_off_events = 0;
};

struct ReceivedFrame {
  CanFrame frame{};
  std::uint64_t timestamp_ns = 0;  // monotonic time of reception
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
};

}  // namespace rths::hal
