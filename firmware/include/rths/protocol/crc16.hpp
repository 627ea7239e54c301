#pragma once
// CRC-16/CCITT-FALSE and the end-to-end CRC of the CAN FD frames.
//
// Variant: CRC-16/CCITT-FALSE (the CRC of AUTOSAR E2E profile 5), polynomial 0x1021, init
// 0xFFFF, no reflection, no final XOR. Check value: crc16_ccitt_false("123456789") == 0x29B1.
//
// Why not CRC-8 on CAN FD: the CAN FD frames are up to 48 bytes; a 400-bit codeword is longer than
// the 255 bits within which CRC-8/0x1D detects every double-bit error. 0x1021 = (x + 1) times a
// primitive polynomial of order 32767: every 1-, 2- and 3-bit error and every odd number of bit
// errors is detected in codewords below 32767 bits.
//
// Cost: table-driven, one 512-byte constant table, one lookup per byte. No allocation.

#include <cstdint>
#include <span>

namespace rths::protocol {

inline constexpr std::uint16_t kCrc16Polynomial = 0x1021;
inline constexpr std::uint16_t kCrc16Init = 0xFFFF;

// Raw register update (MSB first), no init, no final XOR.
std::uint16_t crc16_ccitt_update(std::uint16_t reg, std::span<const std::uint8_t> bytes);

// CRC-16/CCITT-FALSE (init 0xFFFF, no final XOR).
std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> bytes);

// The FD frame CRC: CRC-16/CCITT-FALSE over the data ID (low byte, high byte) followed by
// `protected_bytes` (an FD frame's bytes 2..len-1; the CRC occupies bytes 0..1, low byte first).
std::uint16_t e2e_crc16(std::uint16_t data_id, std::span<const std::uint8_t> protected_bytes);

}  // namespace rths::protocol
