#pragma once
// CRC-8/SAE-J1850 and the end-to-end (E2E) CRC of the classic CAN frames.
//
// Variant used everywhere in this protocol: CRC-8/SAE-J1850, polynomial 0x1D
// (x^8 + x^4 + x^3 + x^2 + 1), init 0xFF, no input/output reflection, final XOR 0xFF.
// Check value: crc8_sae_j1850("123456789") == 0x4B.
//
// The polynomial is primitive (x has order 255 modulo it), so the CRC detects every single- and
// double-bit error in a codeword of up to 255 bits. A classic frame's codeword (16-bit data ID +
// 7 payload bytes + CRC) is 80 bits.
//
// Note on AUTOSAR E2E profile 1: it uses the same polynomial and the same idea of folding a data
// ID into the CRC, but through chained Crc_CalculateCRC8 calls that net to init 0x00 and no final
// XOR (check value 0x37). These frames use the plain SAE J1850 parameters above and are therefore
// not bit-compatible with an AUTOSAR E2E P01 stack. docs/protocol.md, section "Integrity".
//
// Cost: table-driven, one 256-byte constant table in flash, one lookup per byte. No allocation.

#include <cstdint>
#include <span>

namespace rths::protocol {

inline constexpr std::uint8_t kCrc8Polynomial = 0x1D;
inline constexpr std::uint8_t kCrc8Init = 0xFF;
inline constexpr std::uint8_t kCrc8XorOut = 0xFF;

// Raw register update: feeds `bytes` into the CRC register `reg` (MSB first), no init, no final
// XOR. Lets callers chain pieces: crc = update(update(init, a), b) ^ xorout.
std::uint8_t crc8_sae_j1850_update(std::uint8_t reg, std::span<const std::uint8_t> bytes);

// CRC-8 with explicit init and final XOR; crc8_sae_j1850 is crc8(bytes, 0xFF, 0xFF).
std::uint8_t crc8(std::span<const std::uint8_t> bytes, std::uint8_t init, std::uint8_t xorout);

// CRC-8/SAE-J1850 (init 0xFF, xorout 0xFF).
std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes);

// The frame CRC: CRC-8/SAE-J1850 over the data ID (low byte first, then high byte, in the
// manner of E2E profile 1's DataIDMode "both") followed by `protected_bytes` (a classic frame's
// bytes 1..len-1, i.e. everything but the CRC byte 0). The data ID is never transmitted: a frame
// that arrives on an identifier other than the one it was built for fails the check.
std::uint8_t e2e_crc8(std::uint16_t data_id, std::span<const std::uint8_t> protected_bytes);

}  // namespace rths::protocol
