#pragma once
// Internal: little-endian ("Intel", DBC @1) bit fields in a frame's data bytes.
#include <array>
#include <cstdint>

#include "rths/protocol/layout.hpp"

namespace rths::protocol::detail {

using Bytes = std::array<std::uint8_t, 64>;

// Writes the low field.length bits of `value` (two's complement for negative values).
// Precondition: field lies within the 64 bytes; length <= 32. Cost: one loop step per bit.
inline void put_field(Bytes& data, Field field, std::int64_t value) {
  const auto bits = static_cast<std::uint64_t>(value);
  for (unsigned i = 0; i < field.length; ++i) {
    const unsigned pos = field.start + i;
    const auto mask = static_cast<std::uint8_t>(1U << (pos % 8));
    if (((bits >> i) & 1U) != 0) {
      data[pos / 8] = static_cast<std::uint8_t>(data[pos / 8] | mask);
    } else {
      data[pos / 8] = static_cast<std::uint8_t>(data[pos / 8] & ~mask);
    }
  }
}

inline std::uint32_t get_unsigned(const Bytes& data, Field field) {
  std::uint32_t value = 0;
  for (unsigned i = 0; i < field.length; ++i) {
    const unsigned pos = field.start + i;
    if (((data[pos / 8] >> (pos % 8)) & 1U) != 0) value |= std::uint32_t{1} << i;
  }
  return value;
}

inline std::int32_t get_signed(const Bytes& data, Field field) {
  const std::uint32_t raw = get_unsigned(data, field);
  const std::uint32_t sign = std::uint32_t{1} << (field.length - 1);
  return raw & sign ? static_cast<std::int32_t>(raw) - static_cast<std::int32_t>(sign << 1)
                    : static_cast<std::int32_t>(raw);
}

}  // namespace rths::protocol::detail
