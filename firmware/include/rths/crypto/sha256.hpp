#pragma once
// SHA-256 (FIPS 180-4) for the firmware and the tools.
//
// Used to bind a limit artifact to the model it was computed for and to detect corruption of
// the artifact itself. Not constant-time and not meant to resist an attacker who can rewrite
// the firmware; it guards against mix-ups and bit rot.
//
// No allocation, no exceptions: the whole state lives in the object (112 bytes on 64-bit
// hosts); each compression also uses 256 bytes of stack for the message schedule.
// Cost: one 64-round compression per 64 input bytes, plus one or two for padding in finish().

#include <array>
#include <cstddef>
#include <cstdint>

namespace rths::crypto {

using Sha256Digest = std::array<std::uint8_t, 32>;

// Incremental hasher: update() any number of times with any chunk sizes, then finish() once.
class Sha256 {
 public:
  Sha256() = default;

  // Feeds n bytes. Precondition: data points to n readable bytes (may be null only if n == 0);
  // finish() has not been called yet.
  void update(const void* data, std::size_t n);

  // Pads, processes the last block(s) and returns the digest. The hasher is then spent: call
  // reset() before hashing another message.
  Sha256Digest finish();

  // Returns the hasher to its initial state.
  void reset();

 private:
  void compress(const std::uint8_t* block);

  std::array<std::uint32_t, 8> state_ = kInitialState;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;      // bytes waiting in buffer_ (always < 64 between calls)
  std::uint64_t total_bytes_ = 0; // message length so far; FIPS 180-4 limits it to 2^64 bits

  // FIPS 180-4 section 5.3.3: first 32 bits of the fractional parts of the square roots of
  // the first eight primes.
  static constexpr std::array<std::uint32_t, 8> kInitialState = {
      0x6a09e667u, 0xbb67ae85u, 0x3c6ef372u, 0xa54ff53au,
      0x510e527fu, 0x9b05688cu, 0x1f83d9abu, 0x5be0cd19u};
};

// One-shot digest of n bytes. Precondition as for Sha256::update.
Sha256Digest sha256(const void* data, std::size_t n);

// Writes the digest as 64 lowercase hex characters followed by a NUL.
void to_hex(const Sha256Digest& digest, char (&out)[65]);

// Parses exactly 64 hex characters (either case) from text[0..len). Returns false, leaving out
// untouched, if len != 64 or any character is not a hex digit. text may be null only if len == 0.
bool from_hex(const char* text, std::size_t len, Sha256Digest& out);

}  // namespace rths::crypto
