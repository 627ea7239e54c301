#pragma once
// The limit artifact: the actuator delays computed offline by rths-analyze for which the loop is
// stable, in the form the controller firmware enforces at run time.
//
// It certifies one loop: the model (model digest), the control tick, lambda, the loop rates
// (multi-rate: integration step = substeps control ticks, with its command generator), the delay
// compensation and the actuator's dynamics. For that loop it holds the stable intervals of the
// actuator's pure delay (more than one where over-compensation or a heavy damper opens windows),
// the nominal delay the test expects, which lies in one of them (the operating interval), and the
// margin applied inside every edge. tau_cr_s is the operating interval's upper edge.
// Before arming the controller calls check_for_arming(), which refuses an artifact that is corrupt
// (integrity digest), holds values that make no sense, is unstable at its own nominal delay, or
// was computed for another loop than the controller runs. While running, the controller trips
// when its estimate of the actuator delay leaves the intervals (shrunk by the margin), and when the
// residual loop delay reaches trip_threshold_s(). With several actuators whose delays differ, the
// artifact may instead hold a threshold per actuator (actuator_count > 0): the corner of the
// largest box of delays inside the stable region (rths-analyze region), each actuator's delay
// estimates checked against its own edge less the margin. The artifact is a plain aggregate so a generated
// header can hold it as
//   inline constexpr rths::limit::LimitArtifact kLimitArtifact = {...};
//
// Integrity encoding (input of compute_integrity), little-endian, no padding:
//   ASCII "rths-limit-v4" (13 bytes, no terminator)
//   format_version u32 | tool_version 16 bytes as stored | method u8 | pade_order u8 |
//   critical_mode u16 | story_count u32 | tau_cr_s, omega_cr_rad_s, margin_s, dt_s, lambda as
//   u64 IEEE-754 binary64 bit patterns | substeps u16 | command_order u8 |
//   target_latency_ticks u8 | compensation mode u8 | compensation order u32 |
//   compensated_delay_s f64 | actuator dynamics u8 | time_constant_s, natural_frequency_hz,
//   damping_ratio f64 | nominal_delay_s f64 | interval_count u8 | kMaxStableIntervals x (lo, hi) f64 |
//   actuator_count u8 | kMaxActuators x actuator_tau_s f64 | model_sha256 32 bytes
// i.e. every field in declaration order except integrity_sha256 itself (325 bytes in all).
// Version 1 (0.1.0, before the multi-rate loop) had no rate fields, version 2 (0.1.0) no compensation, actuator
// or intervals, version 3 (0.2.0) no per-actuator thresholds; this firmware refuses them as
// bad_format_version (regenerate them with rths-analyze limit). Changing this layout requires a new
// tag and a new kFormatVersion.

#include <array>
#include <cstdint>

#include "rths/crypto/sha256.hpp"
#include "rths/model/actuator.hpp"
#include "rths/model/compensation.hpp"

namespace rths::limit {

inline constexpr std::uint32_t kFormatVersion = 4;

// Which method gave the intervals. multi_rate_lifted: the lifted (one integration step) model of
// the multi-rate loop (docs/theory.md §8); rig_loop: the loop as the rig runs it, with its
// compensation and actuator dynamics (§9), the only method for either.
enum class Method : std::uint8_t { discrete_pade = 1, discrete_exact = 2, multi_rate_lifted = 3, rig_loop = 4 };

// The method's name in the analysis tool's output and the limit JSON; nullptr for a byte that
// names no method.
constexpr const char* method_name(Method m) {
  switch (m) {
    case Method::discrete_pade: return "discrete-pade";
    case Method::discrete_exact: return "discrete-exact";
    case Method::multi_rate_lifted: return "multi-rate-lifted";
    case Method::rig_loop: return "rig-loop";
  }
  return nullptr;
}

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

// Stable intervals an artifact holds at most (the analysis keeps those nearest the nominal delay).
inline constexpr int kMaxStableIntervals = 8;

// Actuators an artifact can hold a threshold each for.
inline constexpr int kMaxActuators = 4;

// A stable interval of the actuator's pure delay: stable for lo_s < tau < hi_s (lo_s = 0: from
// no delay).
struct DelayInterval {
  double lo_s;
  double hi_s;
};

// The loop a controller runs, as an artifact must match it: rates, compensation, transfer system.
struct LoopSetup {
  LoopRates rates{};
  model::Compensation compensation{};
  model::Actuator actuator{};
  int actuators = 0;  // the controller's actuator count (0: not checked)
};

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
  model::Compensation compensation;    // the compensation certified (normalised: model::normalised)
  model::Actuator actuator;            // the transfer system certified
  double nominal_delay_s;              // the actuator delay the test expects: in the operating interval
  std::uint8_t interval_count;         // 1..kMaxStableIntervals
  std::array<DelayInterval, kMaxStableIntervals> stable_intervals;  // ascending, disjoint; unused ones {0, 0}
  // 0: every actuator is held to the intervals and tau_cr_s. R >= 2: a threshold per actuator,
  // actuator j's delay stable below actuator_tau_s[j] (the box's corner; tau_cr_s is the
  // smallest of them). Unused entries 0.
  std::uint8_t actuator_count;
  std::array<double, kMaxActuators> actuator_tau_s;
  crypto::Sha256Digest model_sha256;   // model::model_hash of the stories
  crypto::Sha256Digest integrity_sha256;  // SHA-256 of the canonical encoding of all fields above

  // The residual-delay trip (as before format 3) and the operating interval's upper trip.
  constexpr double trip_threshold_s() const { return tau_cr_s - margin_s; }
  constexpr bool per_actuator() const { return actuator_count > 0; }
  // Actuator j's edge less the margin (trip_threshold_s() without per-actuator thresholds).
  // Precondition: 0 <= j < kMaxActuators.
  constexpr double trip_threshold_s(int j) const {
    return (per_actuator() ? actuator_tau_s[static_cast<std::size_t>(j)] : tau_cr_s) - margin_s;
  }
  constexpr LoopRates rates() const { return {substeps, command_order, target_latency_ticks}; }
  constexpr LoopSetup setup() const { return {rates(), compensation, actuator}; }
};

// Index of the interval among intervals[0..count) that holds the pure delay tau_s with the margin
// inside its edges (lo + margin < tau < hi - margin; an interval from lo = 0 has no lower side,
// less delay than none being no danger), or -1. Precondition: count <= kMaxStableIntervals. Cost: O(count).
constexpr int interval_holding(const DelayInterval* intervals, int count, double margin_s, double tau_s) {
  for (int i = 0; i < count && i < kMaxStableIntervals; ++i) {
    const DelayInterval& v = intervals[i];
    const bool above_lo = v.lo_s == 0.0 || tau_s > v.lo_s + margin_s;
    if (above_lo && tau_s < v.hi_s - margin_s) return i;
  }
  return -1;
}
constexpr int interval_holding(const LimitArtifact& a, double tau_s) {
  return interval_holding(a.stable_intervals.data(), a.interval_count, a.margin_s, tau_s);
}

// SHA-256 of the integrity encoding above. Cost: five SHA-256 blocks; no allocation.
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
  unstable_at_nominal,
  compensation_mismatch,
  actuator_mismatch,
  actuator_count_mismatch,
};

// One sentence for operators and logs. Never null; static storage.
const char* describe(ArmCheck result);

// Decides whether the controller may arm with this artifact. Checks, in this order, and
// returns the first failure:
//   1. format_version == kFormatVersion                        else bad_format_version
//   2. integrity_sha256 == compute_integrity(artifact)         else integrity_mismatch
//   3. values make sense: every double finite; tau_cr_s > 0; 0 <= margin_s < tau_cr_s;
//      dt_s > 0; lambda > 0; method known and pade_order 1..6 for discrete_pade, else 0;
//      story_count > 0; critical_mode <= story_count; tool_version NUL-terminated;
//      substeps >= 1; for substeps = 1 command_order and target_latency_ticks 0, else
//      command_order 1..3, target_latency_ticks < substeps and method multi_rate_lifted or
//      rig_loop; compensation normalised (model::normalised), mode known, order 0..3, tau_c >= 0;
//      actuator dynamics known and model::check passes; method rig_loop if the compensation or
//      the dynamics is not none; interval_count 1..kMaxStableIntervals, the intervals ascending
//      and disjoint with 0 <= lo < hi, the unused ones {0, 0}; the methods other than rig_loop
//      hold the one interval {0, tau_cr_s} and nominal 0; 0 <= nominal_delay_s and tau_cr_s is
//      the upper edge of an interval; actuator_count 0 (every actuator_tau_s 0) or
//      2..kMaxActuators with method discrete_exact, margin_s < actuator_tau_s[j] for the used
//      ones, tau_cr_s their smallest, the unused 0            else bad_values
//   4. interval_holding(artifact, nominal_delay_s) >= 0 and that interval's upper edge is
//      tau_cr_s                                                else unstable_at_nominal
//   5. model_sha256 == model_hash (of the stories the controller runs)
//                                                              else model_hash_mismatch
//   6. |artifact.dt_s - dt_s| <= 1e-9 * artifact.dt_s          else dt_mismatch
//   7. artifact.lambda == lambda (exactly: lambda is a chosen constant, not a measurement)
//                                                              else lambda_mismatch
//   8. artifact.rates() == setup.rates (the controller's loop) else rate_mismatch
//   9. model::same_compensation(artifact.compensation, setup.compensation)
//                                                              else compensation_mismatch
//  10. model::same_dynamics(artifact.actuator, setup.actuator) else actuator_mismatch
//  11. actuator_count 0, or setup.actuators 0 or equal to it    else actuator_count_mismatch
// Integrity comes before the value checks so a corrupt artifact is reported as corrupt rather
// than as nonsense. Cost: one compute_integrity; no allocation.
ArmCheck check_for_arming(const LimitArtifact& artifact, const crypto::Sha256Digest& model_hash,
                          double dt_s, double lambda, const LoopSetup& setup = {});

}  // namespace rths::limit
