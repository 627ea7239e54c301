#pragma once
// The limit artifact: the critical loop delay computed offline by rths-analyze, in the form the
// controller firmware enforces at run time.
//
// The firmware trips when its estimated loop delay reaches trip_threshold_s(). Before arming it
// calls check_for_arming(), which refuses an artifact that is corrupt (integrity digest), was
// computed for a different model (model digest), time step or lambda, or holds values that make
// no sense, or was computed for another loop rate (multi-rate: integration step = substeps
// control ticks, with its command generator). The artifact is a plain aggregate so a generated header can hold it as
//   inline constexpr rths::limit::LimitArtifact kLimitArtifact = {...};
//
// Integrity encoding (input of compute_integrity), little-endian, no padding:
//   ASCII "rths-limit-v2" (13 bytes, no terminator)
//   format_version u32 | tool_version 16 bytes as stored | method u8 | pade_order u8 |
//   critical_mode u16 | story_count u32 | tau_cr_s, omega_cr_rad_s, margin_s, dt_s, lambda as
//   u64 IEEE-754 binary64 bit patterns | substeps u16 | command_order u8 |
//   target_latency_ticks u8 | model_sha256 32 bytes
// i.e. every field in declaration order except integrity_sha256 itself (117 bytes in all).
// Version 1 (until 0.1.0) had no rate fields; this firmware refuses it as bad_format_version.
// Changing this layout requires a new tag and a new kFormatVersion.

#include <array>
#include <cstdint>

#include "rths/crypto/sha256.hpp"

namespace rths::limit {

inline constexpr std::uint32_t kFormatVersion = 2;

// Which discrete method gave tau_cr. multi_rate_lifted: the lifted (one integration step)
// model of the multi-rate loop, the only method for substeps > 1 (docs/theory.md §8).
enum class Method : std::uint8_t { discrete_pade = 1, discrete_exact = 2, multi_rate_lifted = 3 };

// The loop the limit is for: the integration step is `substeps` control ticks (dt_s each), the
// commands between its targets come from a predictor-corrector of `command_order`, and each
// target reaches it `target_latency_ticks` ticks into its block. Single rate: {1, 0, 0}.
struct LoopRates {
  std::uint16_t substeps = 1;
  std::uint8_t command_order = 0;
  std::uint8_t target_latency_ticks = 0;
  constexpr bool operator==(const LoopRates&) const = default;
};

// A loop's rates as an artifact records them: the command order is 0 at single rate, where no
// generator runs. Preconditions: the values are in range (the controller or the CLI checked them).
constexpr LoopRates loop_rates(int substeps, int command_order, int target_latency_ticks) {
  return {static_cast<std::uint16_t>(substeps), static_cast<std::uint8_t>(substeps > 1 ? command_order : 0),
          static_cast<std::uint8_t>(target_latency_ticks)};
}

// Highest Pade order the analysis tool uses for the delay approximation.
inline constexpr std::uint8_t kMaxPadeOrder = 6;

struct LimitArtifact {
  std::uint32_t format_version;
  std::array<char, 16> tool_version;   // NUL-terminated, e.g. "0.1.0"
  Method method;
  std::uint8_t pade_order;             // 1..6 for discrete_pade, 0 for discrete_exact
  std::uint16_t critical_mode;         // 1-based inherent mode that goes unstable; 0: a pole the delay creates
  std::uint32_t story_count;
  double tau_cr_s;                     // critical delay at dt_s (the smallest discrete result)
  double omega_cr_rad_s;
  double margin_s;                     // trip when the estimated loop delay >= tau_cr_s - margin_s
  double dt_s;                         // control tick the limit was computed for (the command rate)
  double lambda;                       // Gui-lambda parameter
  std::uint16_t substeps;              // integration step = substeps * dt_s; 1: single rate
  std::uint8_t command_order;          // predictor-corrector order 1..3; 0 when substeps = 1
  std::uint8_t target_latency_ticks;   // 0..substeps-1; 0 when substeps = 1
  crypto::Sha256Digest model_sha256;   // model::model_hash of the stories
  crypto::Sha256Digest integrity_sha256;  // SHA-256 of the canonical encoding of all fields above

  constexpr double trip_threshold_s() const { return tau_cr_s - margin_s; }
  constexpr LoopRates rates() const { return {substeps, command_order, target_latency_ticks}; }
};

// SHA-256 of the integrity encoding above. Cost: three SHA-256 blocks; no allocation.
crypto::Sha256Digest compute_integrity(const LimitArtifact& artifact);

// Sets artifact.integrity_sha256 = compute_integrity(artifact). Call after the last change to
// any other field.
void seal(LimitArtifact& artifact);

enum class ArmCheck : std::uint8_t {
  ok,
  bad_format_version,
  integrity_mismatch,
  bad_values,
  model_hash_mismatch,
  dt_mismatch,
  lambda_mismatch,
  rate_mismatch,
};

// One sentence for operators and logs. Never null; static storage.
const char* describe(ArmCheck result);

// Decides whether the controller may arm with this artifact. Checks, in this order, and
// returns the first failure:
//   1. format_version == kFormatVersion                        else bad_format_version
//   2. integrity_sha256 == compute_integrity(artifact)         else integrity_mismatch
//   3. values make sense: every double finite; tau_cr_s > 0; 0 <= margin_s < tau_cr_s;
//      dt_s > 0; lambda > 0; method known and pade_order 1..6 for discrete_pade, 0 for
//      discrete_exact and multi_rate_lifted; story_count > 0; critical_mode <= story_count;
//      tool_version NUL-terminated; substeps >= 1; for substeps = 1 command_order and
//      target_latency_ticks 0, else command_order 1..3, target_latency_ticks < substeps and
//      method multi_rate_lifted                                else bad_values
//   4. model_sha256 == model_hash (of the stories the controller runs)
//                                                              else model_hash_mismatch
//   5. |artifact.dt_s - dt_s| <= 1e-9 * artifact.dt_s          else dt_mismatch
//   6. artifact.lambda == lambda (exactly: lambda is a chosen constant, not a measurement)
//                                                              else lambda_mismatch
//   7. artifact.rates() == rates (the controller's loop)       else rate_mismatch
// Integrity comes before the value checks so a corrupt artifact is reported as corrupt rather
// than as nonsense. Cost: one compute_integrity; no allocation.
ArmCheck check_for_arming(const LimitArtifact& artifact, const crypto::Sha256Digest& model_hash,
                          double dt_s, double lambda, const LoopRates& rates = {});

}  // namespace rths::limit
