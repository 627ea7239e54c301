#pragma once
// Feeding values to a hash in a canonical, host-independent form: integers little-endian byte by
// byte, doubles as their IEEE-754 binary64 bit pattern. The model hash and the limit artifact's
// integrity digest both use it, so the analysis tool and every firmware target agree bit for bit.

#include <bit>
#include <cstddef>
#include <cstdint>

#include "rths/crypto/sha256.hpp"

namespace rths::crypto {

template <typename UInt>
void update_le(Sha256& hasher, UInt value) {
  std::uint8_t bytes[sizeof(UInt)];
  for (std::size_t i = 0; i < sizeof(UInt); ++i) bytes[i] = static_cast<std::uint8_t>(value >> (8 * i));
  hasher.update(bytes, sizeof bytes);
}

inline void update_double(Sha256& hasher, double value) { update_le(hasher, std::bit_cast<std::uint64_t>(value)); }

}  // namespace rths::crypto
