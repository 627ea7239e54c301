#pragma once
// Sample limit artifacts and field-by-field comparisons, for the firmware's artifact tests
// (test_limit_artifact.cpp) and the analysis tool's file forms (test_limit_file.cpp).
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>

#include "rths/limit/limit_artifact.hpp"
#include "rths/model/model_hash.hpp"

namespace rths::test {

using rths::crypto::Sha256Digest;
using rths::limit::ArmCheck;
using rths::limit::LimitArtifact;
using rths::limit::Method;

inline constexpr double kDt = 1.0 / 1024.0;
inline constexpr double kLambda = 4.0;

// The stories of test_sha256.cpp's reference model; its hash is known independently.
inline Sha256Digest reference_model_hash() {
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
inline LimitArtifact unsealed_artifact() {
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
  a.interval_count = 1;
  a.stable_intervals[0] = {0.0, a.tau_cr_s};  // what a pure-delay method certifies
  a.model_sha256 = reference_model_hash();
  return a;
}

inline LimitArtifact valid_artifact() {
  LimitArtifact a = unsealed_artifact();
  rths::limit::seal(a);
  return a;
}

inline ArmCheck arm(const LimitArtifact& a) {
  return rths::limit::check_for_arming(a, reference_model_hash(), kDt, kLambda);
}

inline std::uint64_t bits(double d) { return std::bit_cast<std::uint64_t>(d); }
inline double with_bit_flipped(double d, unsigned bit) {
  return std::bit_cast<double>(bits(d) ^ (std::uint64_t{1} << bit));
}

inline std::string hex_of(const Sha256Digest& d) {
  char text[65];
  rths::crypto::to_hex(d, text);
  return text;
}

inline bool same_interval_bits(const LimitArtifact& x, const LimitArtifact& y) {
  for (std::size_t i = 0; i < x.stable_intervals.size(); ++i)
    if (bits(x.stable_intervals[i].lo_s) != bits(y.stable_intervals[i].lo_s) ||
        bits(x.stable_intervals[i].hi_s) != bits(y.stable_intervals[i].hi_s))
      return false;
  return true;
}

// A rig-loop artifact: poly:1 at 8 ms behind a 5 ms first-order servo, two stable intervals, the
// nominal delay in the second. Sealed.
inline LimitArtifact rig_loop_artifact() {
  LimitArtifact a = unsealed_artifact();
  a.method = Method::rig_loop;
  a.pade_order = 0;
  a.compensation = {rths::model::CompensationMode::polynomial, 1, 0.008};
  a.actuator = {rths::model::ActuatorDynamics::first_order, 0.005, 0.0, 0.7};
  a.nominal_delay_s = 0.008;
  a.interval_count = 2;
  a.stable_intervals[0] = {0.0, 0.001};
  a.stable_intervals[1] = {0.003, 0.0123};
  a.tau_cr_s = 0.0123;
  rths::limit::seal(a);
  return a;
}
inline rths::limit::LoopSetup rig_loop_setup() {
  const LimitArtifact a = rig_loop_artifact();
  return {a.rates(), a.compensation, a.actuator};
}

// Every field, doubles by their bits.
inline bool same_threshold_bits(const LimitArtifact& x, const LimitArtifact& y) {
  for (std::size_t i = 0; i < x.actuator_tau_s.size(); ++i)
    if (bits(x.actuator_tau_s[i]) != bits(y.actuator_tau_s[i])) return false;
  return true;
}

inline bool same_bits(const LimitArtifact& x, const LimitArtifact& y) {
  return x.format_version == y.format_version && x.tool_version == y.tool_version &&
         x.method == y.method && x.pade_order == y.pade_order &&
         x.critical_mode == y.critical_mode && x.story_count == y.story_count &&
         bits(x.tau_cr_s) == bits(y.tau_cr_s) && bits(x.omega_cr_rad_s) == bits(y.omega_cr_rad_s) &&
         bits(x.margin_s) == bits(y.margin_s) && bits(x.dt_s) == bits(y.dt_s) &&
         bits(x.lambda) == bits(y.lambda) && x.rates() == y.rates() && x.compensation.mode == y.compensation.mode &&
         x.compensation.order == y.compensation.order &&
         bits(x.compensation.compensated_delay_s) == bits(y.compensation.compensated_delay_s) &&
         x.actuator.dynamics == y.actuator.dynamics && bits(x.actuator.time_constant_s) == bits(y.actuator.time_constant_s) &&
         bits(x.actuator.natural_frequency_hz) == bits(y.actuator.natural_frequency_hz) &&
         bits(x.actuator.damping_ratio) == bits(y.actuator.damping_ratio) &&
         bits(x.nominal_delay_s) == bits(y.nominal_delay_s) && x.interval_count == y.interval_count &&
         same_interval_bits(x, y) && x.actuator_count == y.actuator_count && same_threshold_bits(x, y) &&
         x.model_sha256 == y.model_sha256 && x.integrity_sha256 == y.integrity_sha256;
}

// The five doubles, addressable so a test can loop over them.
using DoubleField = double LimitArtifact::*;
inline constexpr DoubleField kDoubleFields[] = {&LimitArtifact::tau_cr_s, &LimitArtifact::omega_cr_rad_s,
                                         &LimitArtifact::margin_s, &LimitArtifact::dt_s,
                                         &LimitArtifact::lambda};

}  // namespace rths::test
