// SHA-256 against FIPS 180-4 / NIST example vectors, hex conversion, and the model hash.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "rths/crypto/sha256.hpp"
#include "rths/model/model_hash.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using rths::crypto::Sha256;
using rths::crypto::Sha256Digest;

std::string hex_of(const Sha256Digest& d) {
  char text[65];
  rths::crypto::to_hex(d, text);
  return text;
}

std::string sha_hex(const std::string& message) {
  return hex_of(rths::crypto::sha256(message.data(), message.size()));
}

}  // namespace

TEST_GROUP(Sha256){};

TEST(Sha256, EmptyMessage) {
  STRCMP_EQUAL("e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855",
               hex_of(rths::crypto::sha256(nullptr, 0)).c_str());
}

TEST(Sha256, Abc) {
  STRCMP_EQUAL("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad",
               sha_hex("abc").c_str());
}

TEST(Sha256, TwoBlockMessage448Bits) {
  STRCMP_EQUAL("248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1",
               sha_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq").c_str());
}

TEST(Sha256, Message896Bits) {
  STRCMP_EQUAL("cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1",
               sha_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmno"
                       "ijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu")
                   .c_str());
}

TEST(Sha256, OneMillionAInUnevenChunks) {
  // Chunk sizes 1, 2, ..., 150 cycling: they straddle block boundaries in every way.
  static constexpr std::size_t kTotal = 1000000;
  std::array<char, 150> chunk;
  chunk.fill('a');
  Sha256 hasher;
  std::size_t fed = 0;
  for (std::size_t size = 1; fed < kTotal; size = size % chunk.size() + 1) {
    const std::size_t n = (kTotal - fed < size) ? kTotal - fed : size;
    hasher.update(chunk.data(), n);
    fed += n;
  }
  STRCMP_EQUAL("cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0",
               hex_of(hasher.finish()).c_str());
}

TEST(Sha256, PaddingBoundaries) {
  // Lengths around the 55/56-byte point where the length field no longer fits in the block.
  // Expected values from python3 hashlib.sha256(b"a" * n).
  struct Case {
    std::size_t n;
    const char* hex;
  };
  const Case cases[] = {
      {55, "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318"},
      {56, "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a"},
      {63, "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34"},
      {64, "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb"},
      {65, "635361c48bb9eab14198e76ea8ab7f1a41685d6ad62aa9146d301d4f17eb0ae0"},
  };
  for (const Case& c : cases) {
    STRCMP_EQUAL(c.hex, sha_hex(std::string(c.n, 'a')).c_str());
    // Byte by byte must agree with one shot.
    Sha256 hasher;
    for (std::size_t i = 0; i < c.n; ++i) hasher.update("a", 1);
    STRCMP_EQUAL(c.hex, hex_of(hasher.finish()).c_str());
  }
}

TEST(Sha256, ResetStartsAFreshMessage) {
  Sha256 hasher;
  hasher.update("garbage", 7);
  (void)hasher.finish();
  hasher.reset();
  hasher.update("abc", 3);
  STRCMP_EQUAL("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad",
               hex_of(hasher.finish()).c_str());
}

TEST(Sha256, HexIsLowercaseAndTerminated) {
  Sha256Digest d{};
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<std::uint8_t>(0xa0 + i);
  char text[65];
  std::memset(text, 'x', sizeof text);
  rths::crypto::to_hex(d, text);
  LONGS_EQUAL('\0', text[64]);
  STRNCMP_EQUAL("a0a1a2a3a4a5a6a7a8a9aaabacadaeaf", text, 32);
}

TEST(Sha256, HexRoundTripInEitherCase) {
  const Sha256Digest d = rths::crypto::sha256("abc", 3);
  char text[65];
  rths::crypto::to_hex(d, text);
  Sha256Digest back{};
  CHECK_TRUE(rths::crypto::from_hex(text, 64, back));
  CHECK_TRUE(back == d);

  std::string upper(text);
  for (char& c : upper) c = (c >= 'a' && c <= 'f') ? static_cast<char>(c - 'a' + 'A') : c;
  Sha256Digest back_upper{};
  CHECK_TRUE(rths::crypto::from_hex(upper.data(), upper.size(), back_upper));
  CHECK_TRUE(back_upper == d);
}

TEST(Sha256, HexRejectsBadInputAndLeavesOutputUntouched) {
  const std::string good(64, 'f');
  Sha256Digest sentinel{};
  sentinel.fill(0x5a);
  const auto rejects = [&](const char* text, std::size_t len) {
    Sha256Digest out = sentinel;
    const bool ok = rths::crypto::from_hex(text, len, out);
    return !ok && out == sentinel;
  };
  CHECK_TRUE(rejects(good.data(), 63));
  CHECK_TRUE(rejects((good + "f").data(), 65));
  CHECK_TRUE(rejects(nullptr, 0));
  CHECK_TRUE(rejects(nullptr, 64));
  for (const char bad : {'g', 'G', ' ', 'x', '\0', '-'}) {
    std::string last_bad = good;
    last_bad[63] = bad;  // late error: the first 63 digits must not leak into out
    CHECK_TRUE(rejects(last_bad.data(), last_bad.size()));
    std::string first_bad = good;
    first_bad[0] = bad;
    CHECK_TRUE(rejects(first_bad.data(), first_bad.size()));
  }
}

// --- model hash -----------------------------------------------------------------------------

namespace {

using rths::model::Story;
using rths::model::Substructure;

std::array<Story, 3> reference_model() {
  return {{
      {2.5e5, 1.2e8, 3.4e5, Substructure::numerical, Substructure::numerical},
      {2.0e5, 1.0e8, 2.9e5, Substructure::physical, Substructure::physical},
      {1.5e5, 0.8e8, 2.1e5, Substructure::numerical, Substructure::physical},
  }};
}

Sha256Digest hash_of(const std::array<Story, 3>& stories) {
  return rths::model::model_hash(stories.data(), stories.size());
}

double flip_lowest_bit(double value) {
  return std::bit_cast<double>(std::bit_cast<std::uint64_t>(value) ^ 1u);
}

}  // namespace

TEST_GROUP(ModelHash){};

TEST(ModelHash, KnownDigest) {
  // Independently computed: python3 hashlib.sha256(b"rths-model-v1" + struct.pack("<I", 3) +
  // b"".join(struct.pack("<dddBB", *s) for s in stories)).hexdigest()
  STRCMP_EQUAL("9963da19ca13a259b7f73a0e8f06902b3b980743b157a0ce3f23c20dd9416741",
               hex_of(hash_of(reference_model())).c_str());
}

TEST(ModelHash, EmptyModel) {
  // python3: hashlib.sha256(b"rths-model-v1" + struct.pack("<I", 0)).hexdigest()
  STRCMP_EQUAL("87ecdc535e9493b28b58f7baceecc59773960f8cbf104c6b8487e4fbda324c9d",
               hex_of(rths::model::model_hash(nullptr, 0)).c_str());
}

TEST(ModelHash, StableForAFixedInput) {
  CHECK_TRUE(hash_of(reference_model()) == hash_of(reference_model()));
}

TEST(ModelHash, EveryFieldOfEveryStoryMatters) {
  const Sha256Digest reference = hash_of(reference_model());
  for (std::size_t i = 0; i < 3; ++i) {
    auto m = reference_model();
    m[i].mass_kg = flip_lowest_bit(m[i].mass_kg);
    CHECK_FALSE(hash_of(m) == reference);

    m = reference_model();
    m[i].stiffness_N_per_m = flip_lowest_bit(m[i].stiffness_N_per_m);
    CHECK_FALSE(hash_of(m) == reference);

    m = reference_model();
    m[i].damping_Ns_per_m = flip_lowest_bit(m[i].damping_Ns_per_m);
    CHECK_FALSE(hash_of(m) == reference);

    m = reference_model();
    m[i].force_from = m[i].force_from == Substructure::physical ? Substructure::numerical
                                                      : Substructure::physical;
    CHECK_FALSE(hash_of(m) == reference);

    m = reference_model();
    m[i].mass_from = m[i].mass_from == Substructure::physical ? Substructure::numerical
                                                      : Substructure::physical;
    CHECK_FALSE(hash_of(m) == reference);
  }
}

TEST(ModelHash, StoryOrderMatters) {
  auto m = reference_model();
  std::swap(m[0], m[2]);
  CHECK_FALSE(hash_of(m) == hash_of(reference_model()));
}

TEST(ModelHash, CountMatters) {
  const auto m = reference_model();
  CHECK_FALSE(rths::model::model_hash(m.data(), 2) == hash_of(m));
}

TEST(ModelHash, HashesBitsNotNumericValue) {
  // Documented behaviour: -0.0 == 0.0 numerically but the model is stored by its bits.
  auto a = reference_model();
  auto b = reference_model();
  a[0].damping_Ns_per_m = 0.0;
  b[0].damping_Ns_per_m = -0.0;
  CHECK_FALSE(hash_of(a) == hash_of(b));
}
