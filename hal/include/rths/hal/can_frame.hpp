#pragma once
// One CAN or CAN FD frame as the HAL carries it and the protocol codecs fill it.
//
// Plain aggregate, 72 bytes, no heap. `data` always has room for a CAN FD frame; only the first
// `len` bytes are meaningful (encoders of this library zero the rest, so frames compare equal
// byte for byte). `id` is the 11-bit standard identifier (this protocol uses no 29-bit IDs);
// `fd` tells a CAN FD frame (FDF bit set) from a classic one. Bit-rate switching and the ESI
// bit are the HAL's business and are not represented here.

#include <array>
#include <cstdint>

namespace rths::hal {

struct CanFrame {
  std::uint32_t id;
  std::uint8_t len;
  bool fd;
  std::array<std::uint8_t, 64> data;
};

inline constexpr std::uint8_t kClassicMaxLen = 8;
inline constexpr std::uint8_t kFdMaxLen = 64;
inline constexpr std::uint32_t kMaxStandardId = 0x7FF;

// True when `len` is a payload length the bus can carry: 0..8 for classic CAN; for CAN FD
// additionally 12, 16, 20, 24, 32, 48 and 64 (the lengths DLC codes 9..15 stand for).
constexpr bool is_valid_length(std::uint8_t len, bool fd) {
  if (len <= kClassicMaxLen) return true;
  if (!fd) return false;
  return len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}

}  // namespace rths::hal
