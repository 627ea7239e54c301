#include "rths/model/model_hash.hpp"

#include <bit>
#include <cstdint>

namespace rths::model {
namespace {

// Writes value little-endian byte by byte, so the encoding does not depend on the host.
template <typename UInt>
void update_le(crypto::Sha256& hasher, UInt value) {
  std::uint8_t bytes[sizeof(UInt)];
  for (std::size_t i = 0; i < sizeof(UInt); ++i) {
    bytes[i] = static_cast<std::uint8_t>(value >> (8 * i));
  }
  hasher.update(bytes, sizeof bytes);
}

void update_double(crypto::Sha256& hasher, double value) {
  update_le(hasher, std::bit_cast<std::uint64_t>(value));
}

}  // namespace

crypto::Sha256Digest model_hash(const Story* stories, std::size_t count) {
  static constexpr char kTag[] = "rths-model-v1";
  crypto::Sha256 hasher;
  hasher.update(kTag, sizeof kTag - 1);  // without the NUL
  update_le(hasher, static_cast<std::uint32_t>(count));
  for (std::size_t i = 0; i < count; ++i) {
    const Story& s = stories[i];
    update_double(hasher, s.mass_kg);
    update_double(hasher, s.stiffness_N_per_m);
    update_double(hasher, s.damping_Ns_per_m);
    update_le(hasher, static_cast<std::uint8_t>(s.story));
    update_le(hasher, static_cast<std::uint8_t>(s.floor));
  }
  return hasher.finish();
}

}  // namespace rths::model
