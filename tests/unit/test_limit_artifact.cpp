// The limit artifact (rths/limit/limit_artifact.hpp): sealing and the arming checks in order. Its
// JSON and C++ header forms, written by the analysis tool: test_limit_file.cpp.
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <string>

#include "limit_artifact_samples.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::test;

// --- LimitArtifact --------------------------------------------------------------------------

TEST_GROUP(LimitArtifact){};

TEST(LimitArtifact, IsConstexprAggregate) {
  constexpr LimitArtifact a = {.format_version = 1,
                               .tool_version = {{'0', '.', '1'}},
                               .method = Method::discrete_exact,
                               .pade_order = 0,
                               .critical_mode = 2,
                               .story_count = 4,
                               .tau_cr_s = 0.5,
                               .omega_cr_rad_s = 10.0,
                               .margin_s = 0.125,
                               .dt_s = 0.001,
                               .lambda = 4.0,
                               .substeps = 1,
                               .command_order = 0,
                               .target_latency_ticks = 0,
                               .model_sha256 = {},
                               .integrity_sha256 = {}};
  static_assert(a.trip_threshold_s() == 0.375);
  CHECK_EQUAL(0.375, a.trip_threshold_s());
}

TEST(LimitArtifact, KnownIntegrityDigest) {
  // python3: hashlib.sha256(b"rths-limit-v2" + struct.pack("<I", 2) + b"0.1.0".ljust(16, b"\0")
  //   + struct.pack("<BBHI", 1, 2, 1, 3) + struct.pack("<ddddd", 0.0123, 37.5, 0.002, 1/1024, 4.0)
  //   + struct.pack("<HBB", 1, 0, 0) + model_digest).hexdigest()
  STRCMP_EQUAL("edc33a33ae30e49ca552c99ed8c18b203273e119272332c14281cb130aba88bf",
               hex_of(rths::limit::compute_integrity(unsealed_artifact())).c_str());
}

TEST(LimitArtifact, SealIgnoresOldIntegrityAndVerifies) {
  LimitArtifact a = unsealed_artifact();
  a.integrity_sha256.fill(0xee);  // integrity does not cover itself
  rths::limit::seal(a);
  CHECK_TRUE(a.integrity_sha256 == rths::limit::compute_integrity(unsealed_artifact()));
  CHECK_TRUE(arm(a) == ArmCheck::ok);
}

TEST(LimitArtifact, UnsealedIsIntegrityMismatch) {
  CHECK_TRUE(arm(unsealed_artifact()) == ArmCheck::integrity_mismatch);
}

TEST(LimitArtifact, BadFormatVersion) {
  for (std::uint32_t v : {0u, 1u, 3u, 0xffffffffu}) {
    LimitArtifact a = unsealed_artifact();
    a.format_version = v;
    rths::limit::seal(a);
    CHECK_TRUE(arm(a) == ArmCheck::bad_format_version);
  }
}

TEST(LimitArtifact, OneBitFlipOfAnyDoubleBreaksIntegrity) {
  for (DoubleField field : kDoubleFields) {
    for (unsigned bit = 0; bit < 64; ++bit) {
      LimitArtifact a = valid_artifact();
      a.*field = with_bit_flipped(a.*field, bit);
      CHECK_TRUE(arm(a) == ArmCheck::integrity_mismatch);
    }
  }
}

TEST(LimitArtifact, OneBitFlipOfModelOrIntegrityDigestBreaksIntegrity) {
  for (unsigned bit = 0; bit < 256; ++bit) {
    LimitArtifact a = valid_artifact();
    a.model_sha256[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    CHECK_TRUE(arm(a) == ArmCheck::integrity_mismatch);

    LimitArtifact b = valid_artifact();
    b.integrity_sha256[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    CHECK_TRUE(arm(b) == ArmCheck::integrity_mismatch);
  }
}

TEST(LimitArtifact, EveryOtherFieldIsCoveredByIntegrity) {
  const auto tampered = [](auto change) {
    LimitArtifact a = valid_artifact();
    change(a);
    return arm(a) == ArmCheck::integrity_mismatch;
  };
  for (std::size_t i = 0; i < 16; ++i) {
    CHECK_TRUE(tampered([i](LimitArtifact& a) { a.tool_version[i] ^= 1; }));
  }
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.method = Method::discrete_exact; }));
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.pade_order = 3; }));
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.critical_mode = 0x0101; }));  // high byte too
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.story_count ^= 0x01000000u; }));
}

TEST(LimitArtifact, BadValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  // Each change is sealed afterwards, so only the value check can catch it.
  const auto rejected = [](auto change) {
    LimitArtifact a = unsealed_artifact();
    change(a);
    rths::limit::seal(a);
    return arm(a) == ArmCheck::bad_values;
  };
  for (DoubleField field : kDoubleFields) {
    for (double bad : {nan, inf, -inf}) {
      CHECK_TRUE(rejected([&](LimitArtifact& a) { a.*field = bad; }));
    }
  }
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.tau_cr_s = 0.0; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.tau_cr_s = -0.01; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.margin_s = -1e-6; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.margin_s = a.tau_cr_s; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.margin_s = 1.0; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.dt_s = 0.0; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.dt_s = -kDt; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.lambda = 0.0; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.lambda = -4.0; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.pade_order = 0; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.pade_order = 7; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) {
    a.method = Method::discrete_exact;
    a.pade_order = 1;
  }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.method = static_cast<Method>(0); }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.method = static_cast<Method>(3); }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.story_count = 0; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.critical_mode = static_cast<std::uint16_t>(a.story_count + 1); }));
  CHECK_FALSE(rejected([](LimitArtifact& a) { a.critical_mode = 0; }));  // a delay-created pole
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.tool_version.fill('9'); }));  // no NUL
}

TEST(LimitArtifact, EdgeValuesThatAreAccepted) {
  const auto accepted = [](auto change) {
    LimitArtifact a = unsealed_artifact();
    change(a);
    rths::limit::seal(a);
    return rths::limit::check_for_arming(a, reference_model_hash(), a.dt_s, a.lambda) ==
           ArmCheck::ok;
  };
  CHECK_TRUE(accepted([](LimitArtifact& a) { a.margin_s = 0.0; }));
  CHECK_TRUE(accepted([](LimitArtifact& a) { a.margin_s = std::nextafter(a.tau_cr_s, 0.0); }));
  CHECK_TRUE(accepted([](LimitArtifact& a) { a.pade_order = 1; }));
  CHECK_TRUE(accepted([](LimitArtifact& a) { a.pade_order = 6; }));
  CHECK_TRUE(accepted([](LimitArtifact& a) {
    a.method = Method::discrete_exact;
    a.pade_order = 0;
  }));
  CHECK_TRUE(accepted([](LimitArtifact& a) { a.omega_cr_rad_s = -1.0; }));  // sign not checked
  CHECK_TRUE(accepted([](LimitArtifact& a) { a.tool_version.fill('9'), a.tool_version[15] = 0; }));
}

TEST(LimitArtifact, ModelHashMismatchOnAnyBitOfTheRunningModel) {
  const LimitArtifact a = valid_artifact();
  for (unsigned bit = 0; bit < 256; ++bit) {
    Sha256Digest running = reference_model_hash();
    running[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    CHECK_TRUE(rths::limit::check_for_arming(a, running, kDt, kLambda) ==
               ArmCheck::model_hash_mismatch);
  }
}

TEST(LimitArtifact, ModelHashMismatchWhenArtifactNamesAnotherModel) {
  LimitArtifact a = unsealed_artifact();
  a.model_sha256[31] ^= 0x80;
  rths::limit::seal(a);
  CHECK_TRUE(arm(a) == ArmCheck::model_hash_mismatch);
}

TEST(LimitArtifact, DtToleranceIsRelativeOneInABillion) {
  const LimitArtifact a = valid_artifact();
  const Sha256Digest model = reference_model_hash();
  const auto check = [&](double dt) {
    return rths::limit::check_for_arming(a, model, dt, kLambda);
  };
  CHECK_TRUE(check(kDt * (1.0 + 0.5e-9)) == ArmCheck::ok);
  CHECK_TRUE(check(kDt * (1.0 - 0.5e-9)) == ArmCheck::ok);
  CHECK_TRUE(check(kDt * (1.0 + 2e-9)) == ArmCheck::dt_mismatch);
  CHECK_TRUE(check(kDt * (1.0 - 2e-9)) == ArmCheck::dt_mismatch);
  CHECK_TRUE(check(kDt * 2.0) == ArmCheck::dt_mismatch);
  CHECK_TRUE(check(0.0) == ArmCheck::dt_mismatch);
  CHECK_TRUE(check(std::numeric_limits<double>::quiet_NaN()) == ArmCheck::dt_mismatch);
  // One-bit flips of the controller's dt: the low mantissa bits are within tolerance
  // (2^-52 * 2^k relative), from bit 23 up (>= 2^-29 ~ 1.9e-9) they are not.
  for (unsigned bit = 0; bit < 64; ++bit) {
    const ArmCheck r = check(with_bit_flipped(kDt, bit));
    CHECK_TRUE(r == (bit < 23 ? ArmCheck::ok : ArmCheck::dt_mismatch));
  }
}

TEST(LimitArtifact, LambdaMustMatchExactly) {
  const LimitArtifact a = valid_artifact();
  const Sha256Digest model = reference_model_hash();
  for (unsigned bit = 0; bit < 64; ++bit) {
    CHECK_TRUE(rths::limit::check_for_arming(a, model, kDt, with_bit_flipped(kLambda, bit)) ==
               ArmCheck::lambda_mismatch);
  }
  CHECK_TRUE(rths::limit::check_for_arming(a, model, kDt, std::nextafter(kLambda, 5.0)) ==
             ArmCheck::lambda_mismatch);
  CHECK_TRUE(rths::limit::check_for_arming(a, model, kDt, kLambda) == ArmCheck::ok);
}

TEST(LimitArtifact, ChecksRunInTheDocumentedOrder) {
  Sha256Digest other_model = reference_model_hash();
  other_model[0] ^= 1;
  const double other_dt = 2 * kDt;
  const double other_lambda = 2.0;
  const auto check = [&](const LimitArtifact& a) {
    return rths::limit::check_for_arming(a, other_model, other_dt, other_lambda);
  };

  LimitArtifact a = unsealed_artifact();  // everything wrong at once
  a.format_version = 9;
  a.tau_cr_s = -1.0;
  CHECK_TRUE(check(a) == ArmCheck::bad_format_version);
  a.format_version = rths::limit::kFormatVersion;
  CHECK_TRUE(check(a) == ArmCheck::integrity_mismatch);
  rths::limit::seal(a);
  CHECK_TRUE(check(a) == ArmCheck::bad_values);
  a.tau_cr_s = 0.0123;
  rths::limit::seal(a);
  CHECK_TRUE(check(a) == ArmCheck::model_hash_mismatch);
  other_model = reference_model_hash();
  CHECK_TRUE(check(a) == ArmCheck::dt_mismatch);
  CHECK_TRUE(rths::limit::check_for_arming(a, other_model, kDt, other_lambda) ==
             ArmCheck::lambda_mismatch);
}

TEST(LimitArtifact, DescribeGivesADistinctSentenceForEachResult) {
  const ArmCheck all[] = {ArmCheck::ok,
                          ArmCheck::bad_format_version,
                          ArmCheck::integrity_mismatch,
                          ArmCheck::bad_values,
                          ArmCheck::model_hash_mismatch,
                          ArmCheck::dt_mismatch,
                          ArmCheck::lambda_mismatch};
  for (std::size_t i = 0; i < std::size(all); ++i) {
    const char* text = rths::limit::describe(all[i]);
    CHECK_TRUE(text != nullptr);
    const std::size_t n = std::strlen(text);
    CHECK_TRUE(n > 10);
    LONGS_EQUAL('.', text[n - 1]);
    for (std::size_t j = 0; j < i; ++j) CHECK_TRUE(std::strcmp(text, rths::limit::describe(all[j])) != 0);
  }
  CHECK_TRUE(rths::limit::describe(static_cast<ArmCheck>(200)) != nullptr);
}

// --- LimitFile ------------------------------------------------------------------------------

