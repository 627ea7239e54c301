#include "rths/model/model_hash.hpp"

#include "rths/crypto/canonical_encoding.hpp"

#include <cstdint>

namespace rths::model {
namespace {

using crypto::update_double;
using crypto::update_le;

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
    update_le(hasher, static_cast<std::uint8_t>(s.force_from));
    update_le(hasher, static_cast<std::uint8_t>(s.mass_from));
  }
  return hasher.finish();
}

}  // namespace rths::model
