#pragma once
// One CAN bus event as it is logged: a frame sent or received, with its wall-clock time.
//
// A log records more than the controller's CanFrame carries, because a log is a record of the bus,
// not of the protocol: 29-bit identifiers, remote frames, CAN FD bit-rate switch / error state
// indicator, and the SocketCAN error frames (CAN_ERR_FLAG) that report the controller's state.
//
//   frame.id   11-bit identifier, 29-bit identifier (kLogExtended) or, for an error frame
//              (kLogError), the error class bits (linux/can/error.h CAN_ERR_*, at most 29 bits).
//   frame.len  payload length; for a remote frame the requested length (0..8), no payload.
//   frame.fd   CAN FD frame (kLogBrs / kLogEsi only mean something then).
//   timestamp_ns  nanoseconds since the Unix epoch (CLOCK_REALTIME), the time base candump logs
//              with, so a log from rths and one from `candump -L` on the same host line up.
//
// Plain aggregate, 88 bytes, no heap.

#include <cstdint>

#include "rths/hal/can_frame.hpp"

namespace rths::hal {

enum class Direction : std::uint8_t { rx, tx };

inline constexpr std::uint8_t kLogExtended = 0x01;  // 29-bit identifier
inline constexpr std::uint8_t kLogRemote = 0x02;    // remote transmission request (classic only)
inline constexpr std::uint8_t kLogError = 0x04;     // SocketCAN error frame (classic, CAN_ERR_FLAG)
inline constexpr std::uint8_t kLogBrs = 0x08;       // CAN FD bit-rate switch
inline constexpr std::uint8_t kLogEsi = 0x10;       // CAN FD error state indicator

inline constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;
inline constexpr std::uint32_t kMaxErrorClass = 0x1FFFFFFF;

struct LoggedFrame {
  std::uint64_t timestamp_ns = 0;
  CanFrame frame{};
  std::uint8_t flags = 0;
  Direction direction = Direction::rx;
};

// True when the logged frame is one the bus (and the candump format) can carry: identifier in range
// for its kind, a valid length, no remote or error flag on a CAN FD frame, no FD flags on a classic
// frame, a remote frame's requested length 0..8, error frames never also extended or remote.
constexpr bool is_valid(const LoggedFrame& f) {
  const bool ext = (f.flags & kLogExtended) != 0, rtr = (f.flags & kLogRemote) != 0;
  const bool err = (f.flags & kLogError) != 0, fdflags = (f.flags & (kLogBrs | kLogEsi)) != 0;
  if ((f.flags & ~(kLogExtended | kLogRemote | kLogError | kLogBrs | kLogEsi)) != 0) return false;
  if (err) {
    if (ext || rtr || f.frame.fd || fdflags) return false;
    if (f.frame.id > kMaxErrorClass || f.frame.len > kClassicMaxLen) return false;
    return true;
  }
  if (f.frame.id > (ext ? kMaxExtendedId : kMaxStandardId)) return false;
  if (f.frame.fd) return !rtr && is_valid_length(f.frame.len, true);
  if (fdflags) return false;
  return f.frame.len <= kClassicMaxLen;
}

}  // namespace rths::hal
