// CRC-8/SAE-J1850 and CRC-16/CCITT-FALSE, table-driven. Tables are built at compile time.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "rths/protocol/crc16.hpp"
#include "rths/protocol/crc8.hpp"

namespace rths::protocol {
namespace {

constexpr std::array<std::uint8_t, 256> make_crc8_table() {
  std::array<std::uint8_t, 256> table{};
  for (std::size_t i = 0; i < table.size(); ++i) {
    auto reg = static_cast<std::uint8_t>(i);
    for (int bit = 0; bit < 8; ++bit) {
      reg = (reg & 0x80U) != 0 ? static_cast<std::uint8_t>((reg << 1) ^ kCrc8Polynomial)
                               : static_cast<std::uint8_t>(reg << 1);
    }
    table[i] = reg;
  }
  return table;
}

constexpr std::array<std::uint16_t, 256> make_crc16_table() {
  std::array<std::uint16_t, 256> table{};
  for (std::size_t i = 0; i < table.size(); ++i) {
    auto reg = static_cast<std::uint16_t>(i << 8);
    for (int bit = 0; bit < 8; ++bit) {
      reg = (reg & 0x8000U) != 0 ? static_cast<std::uint16_t>((reg << 1) ^ kCrc16Polynomial)
                                 : static_cast<std::uint16_t>(reg << 1);
    }
    table[i] = reg;
  }
  return table;
}

constexpr std::array<std::uint8_t, 256> kCrc8Table = make_crc8_table();
constexpr std::array<std::uint16_t, 256> kCrc16Table = make_crc16_table();

}  // namespace

std::uint8_t crc8_sae_j1850_update(std::uint8_t reg, std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t b : bytes) reg = kCrc8Table[static_cast<std::uint8_t>(reg ^ b)];
  return reg;
}

std::uint8_t crc8(std::span<const std::uint8_t> bytes, std::uint8_t init, std::uint8_t xorout) {
  return static_cast<std::uint8_t>(crc8_sae_j1850_update(init, bytes) ^ xorout);
}

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) {
  return crc8(bytes, kCrc8Init, kCrc8XorOut);
}

std::uint8_t e2e_crc8(std::uint16_t data_id, std::span<const std::uint8_t> protected_bytes) {
  const std::array<std::uint8_t, 2> id = {static_cast<std::uint8_t>(data_id & 0xFFU),
                                          static_cast<std::uint8_t>(data_id >> 8)};
  std::uint8_t reg = crc8_sae_j1850_update(kCrc8Init, id);
  reg = crc8_sae_j1850_update(reg, protected_bytes);
  return static_cast<std::uint8_t>(reg ^ kCrc8XorOut);
}

std::uint16_t crc16_ccitt_update(std::uint16_t reg, std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t b : bytes) {
    reg = static_cast<std::uint16_t>((reg << 8) ^ kCrc16Table[static_cast<std::uint8_t>((reg >> 8) ^ b)]);
  }
  return reg;
}

std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> bytes) {
  return crc16_ccitt_update(kCrc16Init, bytes);
}

std::uint16_t e2e_crc16(std::uint16_t data_id, std::span<const std::uint8_t> protected_bytes) {
  const std::array<std::uint8_t, 2> id = {static_cast<std::uint8_t>(data_id & 0xFFU),
                                          static_cast<std::uint8_t>(data_id >> 8)};
  return crc16_ccitt_update(crc16_ccitt_update(kCrc16Init, id), protected_bytes);
}

}  // namespace rths::protocol
