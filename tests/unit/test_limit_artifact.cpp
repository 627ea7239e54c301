// The limit artifact (rths/limit/limit_artifact.hpp): sealing and the arming checks in order. Its
// JSON and C++ header forms, written by the analysis tool: test_limit_file.cpp.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <string>
#include <cstring>
#include <utility>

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
                               .compensation = {},
                               .actuator = {},
                               .nominal_delay_s = 0.0,
                               .interval_count = 1,
                               .stable_intervals = {{{0.0, 0.5}}},
                               .actuator_count = 0,
                               .actuator_tau_s = {},
                               .model_sha256 = {},
                               .integrity_sha256 = {}};
  static_assert(a.trip_threshold_s() == 0.375);
  static_assert(rths::limit::interval_holding(a, 0.374) == 0 && rths::limit::interval_holding(a, 0.375) == -1);
  CHECK_EQUAL(0.375, a.trip_threshold_s());
}

TEST(LimitArtifact, KnownIntegrityDigest) {
  // python3: hashlib.sha256(b"rths-limit-v4" + struct.pack("<I", 4) + b"0.1.0".ljust(16, b"\0")
  //   + struct.pack("<BBHI", 1, 2, 1, 3) + struct.pack("<ddddd", 0.0123, 37.5, 0.002, 1/1024, 4.0)
  //   + struct.pack("<HBB", 1, 0, 0) + struct.pack("<BId", 0, 0, 0.0) + struct.pack("<Bddd", 0, 0.0, 0.0, 0.7)
  //   + struct.pack("<dB", 0.0, 1) + struct.pack("<dd", 0.0, 0.0123) + bytes(16 * 7)
  //   + struct.pack("<B", 0) + bytes(8 * 4) + model_digest).hexdigest()
  // (325 bytes; model_digest: ModelHash.KnownDigest's)
  STRCMP_EQUAL("c9c7e25a98edda10295a4cc174dee9e4a46a39ceb2acf20d6b3625e8c89125f2",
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
  for (std::uint32_t v : {0u, 1u, 2u, 3u, 5u, 0xffffffffu}) {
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
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.compensation.mode = rths::model::CompensationMode::adaptive; }));
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.compensation.order = 0x100; }));  // above the low byte too
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.compensation.compensated_delay_s = 1e-300; }));
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.actuator.dynamics = rths::model::ActuatorDynamics::first_order; }));
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.actuator.time_constant_s = 1e-300; }));
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.actuator.natural_frequency_hz = 1e-300; }));
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.actuator.damping_ratio = 0.69; }));
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.nominal_delay_s = 1e-300; }));
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.interval_count = 2; }));
  for (std::size_t i = 0; i < rths::limit::kMaxStableIntervals; ++i) {
    CHECK_TRUE(tampered([i](LimitArtifact& a) { a.stable_intervals[i].lo_s = with_bit_flipped(a.stable_intervals[i].lo_s, 3); }));
    CHECK_TRUE(tampered([i](LimitArtifact& a) { a.stable_intervals[i].hi_s = with_bit_flipped(a.stable_intervals[i].hi_s, 3); }));
  }
  CHECK_TRUE(tampered([](LimitArtifact& a) { a.actuator_count = 2; }));
  for (std::size_t i = 0; i < rths::limit::kMaxActuators; ++i)
    CHECK_TRUE(tampered([i](LimitArtifact& a) { a.actuator_tau_s[i] = 1e-300; }));
}

namespace {
// A limit with a threshold per actuator, as rths-analyze limit --per-actuator writes it: the
// discrete-exact method, tau_cr the smaller corner.
LimitArtifact per_actuator_artifact(double tau1, double tau2) {
  LimitArtifact a = unsealed_artifact();
  a.method = Method::discrete_exact;
  a.pade_order = 0;
  a.tau_cr_s = std::min(tau1, tau2);
  a.stable_intervals[0] = {0.0, a.tau_cr_s};
  a.actuator_count = 2;
  a.actuator_tau_s[0] = tau1;
  a.actuator_tau_s[1] = tau2;
  rths::limit::seal(a);
  return a;
}
}  // namespace

TEST(LimitArtifact, PerActuatorThresholds) {
  const LimitArtifact a = per_actuator_artifact(0.004, 0.009);
  CHECK_TRUE(arm(a) == ArmCheck::ok);
  CHECK_TRUE(a.per_actuator());
  DOUBLES_EQUAL(0.004 - 0.002, a.trip_threshold_s(0), 0.0);  // 4 ms less the 2 ms margin
  DOUBLES_EQUAL(0.009 - 0.002, a.trip_threshold_s(1), 0.0);
  DOUBLES_EQUAL(0.004 - 0.002, a.trip_threshold_s(), 0.0);   // the smaller
  // Without them every actuator has the one threshold.
  const LimitArtifact one = valid_artifact();
  CHECK_FALSE(one.per_actuator());
  DOUBLES_EQUAL(one.trip_threshold_s(), one.trip_threshold_s(1), 0.0);
  // The controller's actuator count must be the artifact's.
  rths::limit::LoopSetup setup;
  setup.actuators = 3;
  CHECK_TRUE(rths::limit::check_for_arming(a, reference_model_hash(), kDt, kLambda, setup) == ArmCheck::actuator_count_mismatch);
  setup.actuators = 2;
  CHECK_TRUE(rths::limit::check_for_arming(a, reference_model_hash(), kDt, kLambda, setup) == ArmCheck::ok);
  setup.actuators = 1;
  CHECK_TRUE(rths::limit::check_for_arming(one, reference_model_hash(), kDt, kLambda, setup) == ArmCheck::ok);
  // Values that make no sense, each refused.
  const auto bad = [](auto change) {
    LimitArtifact b = per_actuator_artifact(0.004, 0.009);
    change(b);
    rths::limit::seal(b);
    return arm(b) == ArmCheck::bad_values;
  };
  CHECK_TRUE(bad([](LimitArtifact& b) { b.actuator_count = 1; }));                        // one actuator: the plain limit's
  CHECK_TRUE(bad([](LimitArtifact& b) { b.actuator_count = rths::limit::kMaxActuators + 1; }));
  CHECK_TRUE(bad([](LimitArtifact& b) { b.actuator_tau_s[1] = 0.0015; }));                // below the margin
  CHECK_TRUE(bad([](LimitArtifact& b) { b.actuator_tau_s[1] = std::nan(""); }));
  CHECK_TRUE(bad([](LimitArtifact& b) { b.actuator_tau_s[2] = 0.005; }));                 // an unused one not 0
  CHECK_TRUE(bad([](LimitArtifact& b) { b.actuator_tau_s[0] = 0.005; }));                 // tau_cr no longer the smaller
  CHECK_TRUE(bad([](LimitArtifact& b) { b.method = Method::discrete_pade, b.pade_order = 1; }));  // not the region's method
  CHECK_TRUE(bad([](LimitArtifact& b) { b.actuator_count = 0; }));                        // thresholds left behind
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
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.method = static_cast<Method>(5); }));
}

TEST(LimitArtifact, BadValuesOfTheLoopAndTheIntervals) {
  using rths::model::ActuatorDynamics;
  using rths::model::CompensationMode;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  // On the rig-loop sample (two intervals, nominal in the second); sealed after the change.
  const auto rejected = [](auto change) {
    LimitArtifact a = rig_loop_artifact();
    change(a);
    rths::limit::seal(a);
    return rths::limit::check_for_arming(a, reference_model_hash(), kDt, kLambda, rig_loop_setup()) == ArmCheck::bad_values;
  };
  CHECK_FALSE(rejected([](LimitArtifact&) {}));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.interval_count = 0; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.interval_count = rths::limit::kMaxStableIntervals + 1; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.interval_count = 3; }));  // the third is {0, 0}
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.stable_intervals[5] = {0.02, 0.03}; }));  // unused, not zero
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.stable_intervals[5].lo_s = -0.0; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.stable_intervals[0] = {0.0, 0.004}; }));  // overlaps the second
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.stable_intervals[0] = {0.0, 0.003}; }));  // touches it
  CHECK_TRUE(rejected([](LimitArtifact& a) { std::swap(a.stable_intervals[0], a.stable_intervals[1]); }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.stable_intervals[0] = {-0.001, 0.001}; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.stable_intervals[0] = {0.001, 0.001}; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.stable_intervals[1].hi_s = nan; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.tau_cr_s = 0.012; }));  // no interval ends there
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.nominal_delay_s = -0.001; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.nominal_delay_s = nan; }));
  // The compensation: normalised, known, in range.
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.compensation.mode = static_cast<CompensationMode>(3); }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.compensation.order = 4; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.compensation.order = -1; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.compensation.compensated_delay_s = -0.008; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.compensation = {CompensationMode::adaptive, 2, 0.008}; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.compensation = {CompensationMode::none, 2, 0.0}; }));
  CHECK_FALSE(rejected([](LimitArtifact& a) { a.compensation = {CompensationMode::adaptive, 2, 0.0}; }));
  // The actuator: known dynamics with the values it uses.
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.actuator.dynamics = static_cast<ActuatorDynamics>(3); }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.actuator.time_constant_s = 0.0; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.actuator.dynamics = ActuatorDynamics::third_order; }));  // no fn
  // Only the rig-loop method certifies compensation or dynamics, and a pure-delay method only [0, tau_cr).
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.method = Method::discrete_exact; }));
  CHECK_TRUE(rejected([](LimitArtifact& a) { a.method = Method::multi_rate_lifted; }));
  const auto plain_rejected = [](auto change) {
    LimitArtifact a = unsealed_artifact();
    change(a);
    rths::limit::seal(a);
    return arm(a) == ArmCheck::bad_values;
  };
  CHECK_TRUE(plain_rejected([](LimitArtifact& a) { a.compensation = {CompensationMode::polynomial, 1, 0.008}; }));
  CHECK_TRUE(plain_rejected([](LimitArtifact& a) { a.actuator = {ActuatorDynamics::first_order, 0.005, 0.0, 0.7}; }));
  CHECK_TRUE(plain_rejected([](LimitArtifact& a) { a.nominal_delay_s = 0.001; }));
  CHECK_TRUE(plain_rejected([](LimitArtifact& a) { a.stable_intervals[0].lo_s = 0.001; }));
  CHECK_TRUE(plain_rejected([](LimitArtifact& a) {
    a.interval_count = 2;
    a.stable_intervals[0].hi_s = 0.001;
    a.stable_intervals[1] = {0.002, a.tau_cr_s};
  }));
}

TEST(LimitArtifact, ArmingRefusesANominalDelayOutsideTheOperatingInterval) {
  const auto check = [](double nominal, double margin) {
    LimitArtifact a = rig_loop_artifact();  // stable (0, 1] and [3, 12.3] ms, tau_cr the second's top
    a.nominal_delay_s = nominal;
    a.margin_s = margin;
    rths::limit::seal(a);
    return rths::limit::check_for_arming(a, reference_model_hash(), kDt, kLambda, rig_loop_setup());
  };
  CHECK_TRUE(check(0.008, 0.002) == ArmCheck::ok);
  CHECK_TRUE(check(0.002, 0.0) == ArmCheck::unstable_at_nominal);     // in the unstable gap
  CHECK_TRUE(check(0.0005, 0.0) == ArmCheck::unstable_at_nominal);    // stable, but not below tau_cr's edge
  CHECK_TRUE(check(0.0045, 0.002) == ArmCheck::unstable_at_nominal);  // within the margin of the lower edge
  CHECK_TRUE(check(0.0104, 0.002) == ArmCheck::unstable_at_nominal);  // within the margin of the upper edge
  CHECK_TRUE(check(0.0051, 0.002) == ArmCheck::ok);
  CHECK_TRUE(check(0.0102, 0.002) == ArmCheck::ok);
  CHECK_TRUE(check(0.013, 0.0) == ArmCheck::unstable_at_nominal);     // above every interval
}

TEST(LimitArtifact, ArmingRefusesAnotherCompensationOrActuator) {
  using rths::model::ActuatorDynamics;
  using rths::model::CompensationMode;
  const LimitArtifact a = rig_loop_artifact();  // poly:1 at 8 ms, first order 5 ms
  const auto check = [&](auto change) {
    rths::limit::LoopSetup s = rig_loop_setup();
    change(s);
    return rths::limit::check_for_arming(a, reference_model_hash(), kDt, kLambda, s);
  };
  CHECK_TRUE(check([](rths::limit::LoopSetup&) {}) == ArmCheck::ok);
  CHECK_TRUE(check([](rths::limit::LoopSetup& s) { s.compensation.order = 3; }) == ArmCheck::compensation_mismatch);
  CHECK_TRUE(check([](rths::limit::LoopSetup& s) { s.compensation.compensated_delay_s = std::nextafter(0.008, 1.0); }) ==
             ArmCheck::compensation_mismatch);
  CHECK_TRUE(check([](rths::limit::LoopSetup& s) { s.compensation.mode = CompensationMode::adaptive; }) ==
             ArmCheck::compensation_mismatch);
  CHECK_TRUE(check([](rths::limit::LoopSetup& s) { s.compensation = {}; }) == ArmCheck::compensation_mismatch);
  CHECK_TRUE(check([](rths::limit::LoopSetup& s) { s.actuator.time_constant_s = 0.006; }) == ArmCheck::actuator_mismatch);
  CHECK_TRUE(check([](rths::limit::LoopSetup& s) { s.actuator = {}; }) == ArmCheck::actuator_mismatch);
  CHECK_TRUE(check([](rths::limit::LoopSetup& s) { s.actuator.dynamics = ActuatorDynamics::third_order; }) ==
             ArmCheck::actuator_mismatch);
  // The fields a dynamics does not use are not compared.
  CHECK_TRUE(check([](rths::limit::LoopSetup& s) { s.actuator.damping_ratio = 0.2; }) == ArmCheck::ok);
  // The rates are checked before the compensation, the compensation before the actuator.
  CHECK_TRUE(check([](rths::limit::LoopSetup& s) {
               s.rates.substeps = 2;
               s.compensation = {};
               s.actuator = {};
             }) == ArmCheck::rate_mismatch);
  CHECK_TRUE(check([](rths::limit::LoopSetup& s) {
               s.compensation = {};
               s.actuator = {};
             }) == ArmCheck::compensation_mismatch);
  // A plain limit (no compensation, no dynamics) refuses a compensated controller: poly:3 at 8 ms
  // is unstable on the paper model (docs/theory.md 9.3) whatever its residual delay reads.
  rths::limit::LoopSetup poly3;
  poly3.compensation = {CompensationMode::polynomial, 3, 0.008};
  CHECK_TRUE(rths::limit::check_for_arming(valid_artifact(), reference_model_hash(), kDt, kLambda, poly3) ==
             ArmCheck::compensation_mismatch);
}

TEST(LimitArtifact, IntervalHoldingAppliesTheMarginInsideEachEdge) {
  const LimitArtifact a = rig_loop_artifact();  // margin 2 ms; (0, 1] and [3, 12.3] ms
  LONGS_EQUAL(-1, rths::limit::interval_holding(a, 0.0005));   // the first is narrower than its margin: gone
  LONGS_EQUAL(-1, rths::limit::interval_holding(a, 0.005));    // 3 + 2 ms: on the edge
  LONGS_EQUAL(1, rths::limit::interval_holding(a, 0.00501));
  LONGS_EQUAL(1, rths::limit::interval_holding(a, 0.01029));
  LONGS_EQUAL(-1, rths::limit::interval_holding(a, 0.0103));   // 12.3 - 2 ms
  LimitArtifact b = valid_artifact();  // [0, 12.3] ms, margin 2 ms: no lower side from 0
  LONGS_EQUAL(0, rths::limit::interval_holding(b, 0.0));
  LONGS_EQUAL(0, rths::limit::interval_holding(b, -0.004));    // an estimate less its lag may read below 0
  LONGS_EQUAL(-1, rths::limit::interval_holding(b, 0.0103));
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
                          ArmCheck::lambda_mismatch,
                          ArmCheck::rate_mismatch,
                          ArmCheck::unstable_at_nominal,
                          ArmCheck::compensation_mismatch,
                          ArmCheck::actuator_mismatch,
                          ArmCheck::actuator_count_mismatch};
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

