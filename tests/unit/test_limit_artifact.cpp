// The limit artifact: sealing, the arming checks in order, and its JSON and C++ header forms.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <limits>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "limit_file.hpp"
#include "rths/limit/limit_artifact.hpp"
#include "rths/model/model_hash.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using rths::crypto::Sha256Digest;
using rths::limit::ArmCheck;
using rths::limit::LimitArtifact;
using rths::limit::Method;
namespace fs = std::filesystem;

constexpr double kDt = 1.0 / 1024.0;
constexpr double kLambda = 4.0;

// The stories of test_sha256.cpp's reference model; its hash is known independently.
Sha256Digest reference_model_hash() {
  using rths::model::Story;
  using rths::model::Substructure;
  const std::array<Story, 3> stories = {{
      {2.5e5, 1.2e8, 3.4e5, Substructure::numerical, Substructure::numerical},
      {2.0e5, 1.0e8, 2.9e5, Substructure::physical, Substructure::physical},
      {1.5e5, 0.8e8, 2.1e5, Substructure::numerical, Substructure::physical},
  }};
  return rths::model::model_hash(stories.data(), stories.size());
}

// Unsealed: fields only.
LimitArtifact unsealed_artifact() {
  LimitArtifact a{};
  a.format_version = rths::limit::kFormatVersion;
  std::memcpy(a.tool_version.data(), "0.1.0", 5);
  a.method = Method::discrete_pade;
  a.pade_order = 2;
  a.critical_mode = 1;
  a.story_count = 3;
  a.tau_cr_s = 0.0123;
  a.omega_cr_rad_s = 37.5;
  a.margin_s = 0.002;
  a.dt_s = kDt;
  a.lambda = kLambda;
  a.substeps = 1;
  a.model_sha256 = reference_model_hash();
  return a;
}

LimitArtifact valid_artifact() {
  LimitArtifact a = unsealed_artifact();
  rths::limit::seal(a);
  return a;
}

ArmCheck arm(const LimitArtifact& a) {
  return rths::limit::check_for_arming(a, reference_model_hash(), kDt, kLambda);
}

std::uint64_t bits(double d) { return std::bit_cast<std::uint64_t>(d); }
double with_bit_flipped(double d, unsigned bit) {
  return std::bit_cast<double>(bits(d) ^ (std::uint64_t{1} << bit));
}

std::string hex_of(const Sha256Digest& d) {
  char text[65];
  rths::crypto::to_hex(d, text);
  return text;
}

// Every field, doubles by their bits.
bool same_bits(const LimitArtifact& x, const LimitArtifact& y) {
  return x.format_version == y.format_version && x.tool_version == y.tool_version &&
         x.method == y.method && x.pade_order == y.pade_order &&
         x.critical_mode == y.critical_mode && x.story_count == y.story_count &&
         bits(x.tau_cr_s) == bits(y.tau_cr_s) && bits(x.omega_cr_rad_s) == bits(y.omega_cr_rad_s) &&
         bits(x.margin_s) == bits(y.margin_s) && bits(x.dt_s) == bits(y.dt_s) &&
         bits(x.lambda) == bits(y.lambda) && x.rates() == y.rates() && x.model_sha256 == y.model_sha256 &&
         x.integrity_sha256 == y.integrity_sha256;
}

// The five doubles, addressable so a test can loop over them.
using DoubleField = double LimitArtifact::*;
constexpr DoubleField kDoubleFields[] = {&LimitArtifact::tau_cr_s, &LimitArtifact::omega_cr_rad_s,
                                         &LimitArtifact::margin_s, &LimitArtifact::dt_s,
                                         &LimitArtifact::lambda};

// A fresh directory under the system temp dir, removed when the test ends.
class TempDir {
 public:
  TempDir() {
    static unsigned counter = 0;
    path_ = fs::temp_directory_path() /
            ("rths_limit_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// stdio rather than istreambuf_iterator, which trips GCC 12's -Wnull-dereference.
std::string slurp(const std::string& path) {
  std::string content;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) content.append(buf, n);
    std::fclose(f);
  }
  return content;
}

}  // namespace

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

namespace {

const char* const kRequiredKeys[] = {
    "format_version", "tool_version",   "method", "pade_order", "critical_mode",
    "story_count",    "tau_cr_s",       "omega_cr_rad_s", "margin_s", "dt_s",
    "lambda",         "substeps",       "command_order",  "target_latency_ticks",
    "model_sha256",   "integrity_sha256"};

nlohmann::json sample_provenance() {
  return {{"model_file", "examples/three_story.toml"},
          {"results", {{"discrete-pade-2", 0.0123}, {"discrete-exact", 0.0125}}}};
}

// Runs f, which must throw LimitFileError; returns its message ("" if it did not throw).
template <typename F>
std::string limit_error(F f) {
  try {
    f();
  } catch (const rths::analysis::LimitFileError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string hex_float(double d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", d);
  return buf;
}

}  // namespace

TEST_GROUP(LimitFile){};

TEST(LimitFile, JsonHasTheDocumentedKeys) {
  const LimitArtifact a = valid_artifact();
  const nlohmann::json j = rths::analysis::limit_to_json(a, sample_provenance());
  for (const char* key : kRequiredKeys) CHECK_TRUE(j.contains(key));
  STRCMP_EQUAL("discrete-pade", j.at("method").get<std::string>().c_str());
  LONGS_EQUAL(2, j.at("pade_order").get<int>());
  STRCMP_EQUAL("0.1.0", j.at("tool_version").get<std::string>().c_str());
  CHECK_EQUAL(a.trip_threshold_s(), j.at("trip_threshold_s").get<double>());
  STRCMP_EQUAL(hex_of(a.model_sha256).c_str(), j.at("model_sha256").get<std::string>().c_str());
  CHECK_TRUE(j.at("provenance") == sample_provenance());
  CHECK_TRUE(contains(j.at("note").get<std::string>(), "provenance"));
}

TEST(LimitFile, ExactMethodHasNullPadeOrder) {
  LimitArtifact a = unsealed_artifact();
  a.method = Method::discrete_exact;
  a.pade_order = 0;
  rths::limit::seal(a);
  const nlohmann::json j = rths::analysis::limit_to_json(a, nlohmann::json::object());
  STRCMP_EQUAL("discrete-exact", j.at("method").get<std::string>().c_str());
  CHECK_TRUE(j.at("pade_order").is_null());
  const LimitArtifact back = rths::analysis::limit_from_json(j);
  CHECK_TRUE(same_bits(a, back));
  CHECK_TRUE(arm(back) == ArmCheck::ok);
}

TEST(LimitFile, JsonTextRoundTripPreservesBitsAndIntegrity) {
  const LimitArtifact a = valid_artifact();
  const std::string text = rths::analysis::limit_to_json(a, sample_provenance()).dump(2);
  const LimitArtifact back = rths::analysis::limit_from_json(nlohmann::json::parse(text));
  CHECK_TRUE(same_bits(a, back));
  CHECK_TRUE(arm(back) == ArmCheck::ok);
}

TEST(LimitFile, JsonRoundTripOfAwkwardDoubles) {
  // Values whose shortest decimal form is long, tiny, huge, negative zero, subnormal.
  const double awkward[] = {0.1,
                            1.0 / 3.0,
                            std::nextafter(0.0123, 1.0),
                            -0.0,
                            5e-324,
                            std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::max(),
                            -123456.789e200,
                            with_bit_flipped(37.5, 0)};
  for (double d : awkward) {
    LimitArtifact a = unsealed_artifact();
    a.omega_cr_rad_s = d;
    rths::limit::seal(a);
    const std::string text = rths::analysis::limit_to_json(a, nullptr).dump();
    CHECK_TRUE(same_bits(a, rths::analysis::limit_from_json(nlohmann::json::parse(text))));
  }
  // And a sweep of pseudo-random finite bit patterns (fixed seed, xorshift).
  std::uint64_t state = 0x9e3779b97f4a7c15u;
  for (int i = 0; i < 500; ++i) {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    const double d = std::bit_cast<double>(state);
    if (!std::isfinite(d)) continue;
    LimitArtifact a = unsealed_artifact();
    a.omega_cr_rad_s = d;
    const std::string text = rths::analysis::limit_to_json(a, nullptr).dump();
    CHECK_TRUE(same_bits(a, rths::analysis::limit_from_json(nlohmann::json::parse(text))));
  }
}

TEST(LimitFile, NonFiniteDoublesAreRefusedOnOutput) {
  LimitArtifact a = valid_artifact();
  a.tau_cr_s = std::numeric_limits<double>::infinity();
  CHECK_THROWS(std::invalid_argument, rths::analysis::limit_to_json(a, nullptr));
  CHECK_THROWS(std::invalid_argument, rths::analysis::limit_to_header(a, "m.toml"));
}

TEST(LimitFile, MissingKeyErrorNamesTheKey) {
  const nlohmann::json good = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  for (const char* key : kRequiredKeys) {
    nlohmann::json j = good;
    j.erase(key);
    const std::string message = limit_error([&] { rths::analysis::limit_from_json(j); });
    CHECK_TRUE(contains(message, std::string("'") + key + "'"));
    CHECK_TRUE(contains(message, "missing"));
  }
  // Derived and informational keys are optional.
  nlohmann::json j = good;
  j.erase("trip_threshold_s");
  j.erase("provenance");
  j.erase("note");
  CHECK_TRUE(arm(rths::analysis::limit_from_json(j)) == ArmCheck::ok);
}

TEST(LimitFile, MistypedKeyErrorNamesTheKey) {
  const nlohmann::json good = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  struct Case {
    const char* key;
    nlohmann::json value;
  };
  const Case cases[] = {
      {"format_version", "1"},
      {"format_version", 1.0},
      {"format_version", -1},
      {"format_version", 4294967296ull},
      {"tool_version", 1},
      {"tool_version", "0123456789abcdef"},  // 16 characters leave no room for the NUL
      {"method", "pade"},
      {"method", 1},
      {"pade_order", "2"},
      {"pade_order", 256},
      {"pade_order", -1},
      {"critical_mode", 65536},
      {"critical_mode", true},
      {"story_count", nullptr},
      {"tau_cr_s", "0.0123"},
      {"tau_cr_s", nullptr},
      {"omega_cr_rad_s", nlohmann::json::array()},
      {"margin_s", false},
      {"dt_s", nlohmann::json::object()},
      {"lambda", "4"},
      {"model_sha256", std::string(63, 'a')},
      {"model_sha256", std::string(63, 'a') + "g"},
      {"integrity_sha256", 0},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    j[c.key] = c.value;
    const std::string message = limit_error([&] { rths::analysis::limit_from_json(j); });
    CHECK_TRUE(contains(message, std::string("'") + c.key + "'"));
  }
  CHECK_TRUE(contains(limit_error([] { rths::analysis::limit_from_json(nlohmann::json::array()); }),
                      "object"));
}

TEST(LimitFile, IntegerValuedDoublesMayBeWrittenAsIntegers) {
  nlohmann::json j = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  j["lambda"] = 4;  // how a person would type it
  CHECK_TRUE(arm(rths::analysis::limit_from_json(j)) == ArmCheck::ok);
}

TEST(LimitFile, ReaderDoesNotVerifyIntegrity) {
  nlohmann::json j = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  j["tau_cr_s"] = 1.0;
  const LimitArtifact edited = rths::analysis::limit_from_json(j);
  CHECK_TRUE(arm(edited) == ArmCheck::integrity_mismatch);
}

TEST(LimitFile, WriteAndReadFile) {
  const TempDir dir;
  const std::string path = dir.file("limit.json");
  const LimitArtifact a = valid_artifact();
  rths::analysis::write_file_atomically(path, "old content that is longer than nothing");
  const std::string text = rths::analysis::limit_to_json(a, sample_provenance()).dump(2) + "\n";
  rths::analysis::write_file_atomically(path, text);
  CHECK_TRUE(slurp(path) == text);  // fully replaced, not overwritten in place
  const LimitArtifact back = rths::analysis::read_limit_file(path);
  CHECK_TRUE(same_bits(a, back));
  // No temporary files left behind.
  LONGS_EQUAL(1, std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()));
}

TEST(LimitFile, FileErrorsNameThePathAndKey) {
  const TempDir dir;
  const std::string missing = dir.file("no_such.json");
  CHECK_TRUE(contains(limit_error([&] { rths::analysis::read_limit_file(missing); }), missing));

  const std::string broken = dir.file("broken.json");
  rths::analysis::write_file_atomically(broken, "{\"format_version\": ");
  const std::string parse_message =
      limit_error([&] { rths::analysis::read_limit_file(broken); });
  CHECK_TRUE(contains(parse_message, broken));
  CHECK_TRUE(contains(parse_message, "JSON"));

  // A number too large for a double is bad JSON for us too, not an escaping library exception
  // (found by fuzz_limit_artifact).
  const std::string huge = dir.file("huge.json");
  rths::analysis::write_file_atomically(huge, "{\"dt_s\": 0.0347e9681}");
  const std::string huge_message = limit_error([&] { rths::analysis::read_limit_file(huge); });
  CHECK_TRUE(contains(huge_message, huge));
  CHECK_TRUE(contains(huge_message, "not valid JSON"));
  CHECK_TRUE(contains(huge_message, "number overflow"));

  nlohmann::json j = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  j["dt_s"] = "fast";
  const std::string typed = dir.file("typed.json");
  rths::analysis::write_file_atomically(typed, j.dump());
  const std::string key_message = limit_error([&] { rths::analysis::read_limit_file(typed); });
  CHECK_TRUE(contains(key_message, typed));
  CHECK_TRUE(contains(key_message, "'dt_s'"));
}

TEST(LimitFile, AtomicWriteFailureNamesThePath) {
  const TempDir dir;
  const std::string path = dir.file("missing_dir/limit.json");
  try {
    rths::analysis::write_file_atomically(path, "x");
    FAIL("expected std::runtime_error");
  } catch (const std::runtime_error& e) {
    CHECK_TRUE(contains(e.what(), path));
  }
}

TEST(LimitFile, HeaderHoldsExactHexFloatsAndDigests) {
  const LimitArtifact a = valid_artifact();
  const std::string header = rths::analysis::limit_to_header(a, "examples/three_story.toml");
  CHECK_TRUE(contains(header, "#pragma once"));
  CHECK_TRUE(contains(header, "#include \"rths/limit/limit_artifact.hpp\""));
  CHECK_TRUE(contains(header, "namespace rths::generated"));
  CHECK_TRUE(contains(header, "inline constexpr rths::limit::LimitArtifact kLimitArtifact"));
  CHECK_TRUE(contains(header, "Generated by rths-analyze"));
  CHECK_TRUE(contains(header, "examples/three_story.toml"));
  CHECK_TRUE(contains(header, ".tau_cr_s = 0x1.930be0ded288dp-7,"));  // 0.0123
  CHECK_TRUE(contains(header, ".omega_cr_rad_s = 0x1.2cp+5,"));       // 37.5
  CHECK_TRUE(contains(header, ".margin_s = " + hex_float(a.margin_s) + ","));
  CHECK_TRUE(contains(header, ".dt_s = 0x1p-10,"));
  CHECK_TRUE(contains(header, ".lambda = 0x1p+2,"));
  CHECK_TRUE(contains(header, ".method = rths::limit::Method::discrete_pade,"));
  char first_bytes[32];
  std::snprintf(first_bytes, sizeof first_bytes, "{{0x%02x, 0x%02x", a.integrity_sha256[0],
                a.integrity_sha256[1]);
  CHECK_TRUE(contains(header, std::string(".integrity_sha256 = ") + first_bytes));
}

TEST(LimitFile, HeaderCommentCannotBeBrokenByTheModelName) {
  const std::string header =
      rths::analysis::limit_to_header(valid_artifact(), "evil\nint x = 1;\\");
  CHECK_FALSE(contains(header, "\nint x = 1;"));
  CHECK_TRUE(contains(header, "evil?int x = 1;\\\""));  // quoted: no line splice
}

TEST(LimitFile, GeneratedHeaderCompilesAndEqualsTheOriginal) {
  const TempDir dir;
  const LimitArtifact a = valid_artifact();
  CHECK_TRUE(arm(a) == ArmCheck::ok);
  rths::analysis::write_file_atomically(dir.file("limit_generated.hpp"),
                                        rths::analysis::limit_to_header(a, "reference model"));

  // static_asserts on every field, with expected values written independently of the
  // generator: integers in decimal, doubles as their bit patterns.
  std::string probe =
      "#include <bit>\n#include <cstdint>\n#include \"limit_generated.hpp\"\n"
      "constexpr const auto& k = rths::generated::kLimitArtifact;\n";
  const auto expect = [&probe](const std::string& condition) {
    probe += "static_assert(" + condition + ");\n";
  };
  expect("k.format_version == " + std::to_string(a.format_version));
  for (std::size_t i = 0; i < a.tool_version.size(); ++i) {
    expect("k.tool_version[" + std::to_string(i) + "] == " +
           std::to_string(static_cast<int>(a.tool_version[i])));
  }
  expect("k.method == rths::limit::Method::discrete_pade");
  expect("k.pade_order == " + std::to_string(a.pade_order));
  expect("k.critical_mode == " + std::to_string(a.critical_mode));
  expect("k.story_count == " + std::to_string(a.story_count));
  const std::pair<const char*, double> doubles[] = {{"tau_cr_s", a.tau_cr_s},
                                                    {"omega_cr_rad_s", a.omega_cr_rad_s},
                                                    {"margin_s", a.margin_s},
                                                    {"dt_s", a.dt_s},
                                                    {"lambda", a.lambda}};
  for (const auto& [name, value] : doubles) {
    expect(std::string("std::bit_cast<std::uint64_t>(k.") + name + ") == " +
           std::to_string(bits(value)) + "ull");
  }
  expect("k.tau_cr_s == 0.0123");  // and as the decimal literal the test started from
  for (std::size_t i = 0; i < 32; ++i) {
    expect("k.model_sha256[" + std::to_string(i) + "] == " + std::to_string(a.model_sha256[i]));
    expect("k.integrity_sha256[" + std::to_string(i) + "] == " +
           std::to_string(a.integrity_sha256[i]));
  }
  const std::string probe_path = dir.file("probe.cpp");
  rths::analysis::write_file_atomically(probe_path, probe);

  // Same flags as the firmware must live with.
  const std::string command =
      "${CXX:-c++} -std=c++20 -fsyntax-only -fno-exceptions -fno-rtti -Wall -Wextra -Wpedantic "
      "-Werror -I'" RTHS_SOURCE_DIR "/firmware/include' -I'" RTHS_GENERATED_INCLUDE_DIR "' -I'" +
      dir.path().string() + "' '" + probe_path + "'";
  LONGS_EQUAL(0, std::system(command.c_str()));
}
