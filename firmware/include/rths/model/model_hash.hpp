#pragma once
// A fingerprint of a shear-frame model, so a limit artifact can be tied to the exact model it
// was computed for: the firmware refuses to arm if its stories hash differently.
//
// Canonical encoding (hashed with SHA-256), independent of host endianness and struct layout:
//   bytes  0..12  ASCII "rths-model-v1" (13 bytes, no terminator)
//   4 bytes       story count, uint32 little-endian
//   then for each story, ground up, 26 bytes:
//     8 bytes     mass_kg            IEEE-754 binary64 bit pattern, little-endian
//     8 bytes     stiffness_N_per_m  likewise
//     8 bytes     damping_Ns_per_m   likewise
//     1 byte      story substructure (0 numerical, 1 physical)
//     1 byte      floor substructure (0 numerical, 1 physical)
// Doubles are hashed by their bits, so -0.0 and 0.0 (or two NaN payloads) hash differently:
// the hash says "same bits", not "numerically equal".
// Changing this layout means changing the tag ("rths-model-v2"), so old hashes never collide.

#include <cstddef>

#include "rths/crypto/sha256.hpp"
#include "rths/model/story.hpp"

namespace rths::model {

// Preconditions: stories points to count stories (may be null only if count == 0);
// count <= 0xFFFFFFFF (the count is encoded as 32 bits).
// Cost: O(count), 17 + 26 * count bytes through SHA-256; no allocation.
crypto::Sha256Digest model_hash(const Story* stories, std::size_t count);

}  // namespace rths::model
