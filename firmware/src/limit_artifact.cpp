#include "rths/limit/limit_artifact.hpp"

#include "rths/crypto/canonical_encoding.hpp"

#include <cmath>
#include <cstddef>

namespace rths::limit {
namespace {

using crypto::update_double;
using crypto::update_le;

bool known_mode(model::CompensationMode m) {
  return m == model::CompensationMode::none || m == model::CompensationMode::polynomial ||
         m == model::CompensationMode::adaptive;
}

bool known_dynamics(model::ActuatorDynamics d) {
  return d == model::ActuatorDynamics::none || d == model::ActuatorDynamics::first_order ||
         d == model::ActuatorDynamics::third_order;
}

// The loop the artifact certifies: compensation and transfer system.
bool setup_makes_sense(const LimitArtifact& a) {
  const model::Compensation& c = a.compensation;
  if (!known_mode(c.mode) || c.order < 0 || c.order > 3) return false;
  if (!(std::isfinite(c.compensated_delay_s) && c.compensated_delay_s >= 0.0)) return false;
  const model::Compensation n = model::normalised(c);
  if (n.order != c.order || n.compensated_delay_s != c.compensated_delay_s) return false;
  if (!known_dynamics(a.actuator.dynamics) || model::check(a.actuator) != nullptr) return false;
  const bool plain = c.mode == model::CompensationMode::none && a.actuator.dynamics == model::ActuatorDynamics::none;
  return plain || a.method == Method::rig_loop;
}

// Ascending, disjoint intervals with tau_cr_s the upper edge of one; unused entries zero.
bool intervals_make_sense(const LimitArtifact& a) {
  if (a.interval_count < 1 || a.interval_count > kMaxStableIntervals) return false;
  if (!(std::isfinite(a.nominal_delay_s) && a.nominal_delay_s >= 0.0)) return false;
  bool holds_tau_cr = false;
  double previous_hi = -1.0;
  for (int i = 0; i < kMaxStableIntervals; ++i) {
    const DelayInterval& v = a.stable_intervals[static_cast<std::size_t>(i)];
    if (i >= a.interval_count) {
      if (v.lo_s != 0.0 || v.hi_s != 0.0 || std::signbit(v.lo_s) || std::signbit(v.hi_s)) return false;
      continue;
    }
    if (!(std::isfinite(v.lo_s) && std::isfinite(v.hi_s) && v.lo_s >= 0.0 && v.lo_s < v.hi_s)) return false;
    if (!(v.lo_s > previous_hi)) return false;
    previous_hi = v.hi_s;
    holds_tau_cr = holds_tau_cr || v.hi_s == a.tau_cr_s;
  }
  if (!holds_tau_cr) return false;
  if (a.method == Method::rig_loop) return true;
  // The pure-delay methods certify [0, tau_cr) and nothing else.
  return a.interval_count == 1 && a.stable_intervals[0].lo_s == 0.0 && a.nominal_delay_s == 0.0;
}

// No per-actuator thresholds (all zero), or one per actuator for 2..kMaxActuators actuators from
// the region of the exact delays, each above the margin, tau_cr_s the smallest.
bool actuator_thresholds_make_sense(const LimitArtifact& a) {
  const int n = a.actuator_count;
  if (n == 1 || n > kMaxActuators) return false;
  if (n > 0 && a.method != Method::discrete_exact) return false;
  double smallest = 0.0;
  for (int j = 0; j < kMaxActuators; ++j) {
    const double t = a.actuator_tau_s[static_cast<std::size_t>(j)];
    if (j >= n) {
      if (t != 0.0 || std::signbit(t)) return false;
      continue;
    }
    if (!(std::isfinite(t) && t > a.margin_s)) return false;
    smallest = j == 0 ? t : std::fmin(smallest, t);
  }
  return n == 0 || smallest == a.tau_cr_s;
}

bool values_make_sense(const LimitArtifact& a) {
  const double doubles[] = {a.tau_cr_s, a.omega_cr_rad_s, a.margin_s, a.dt_s, a.lambda};
  for (double d : doubles) {
    if (!std::isfinite(d)) return false;
  }
  if (!(a.tau_cr_s > 0.0)) return false;
  if (!(a.margin_s >= 0.0 && a.margin_s < a.tau_cr_s)) return false;
  if (!(a.dt_s > 0.0)) return false;
  if (!(a.lambda > 0.0)) return false;
  switch (a.method) {
    case Method::discrete_pade:
      if (a.pade_order < 1 || a.pade_order > kMaxPadeOrder) return false;
      break;
    case Method::discrete_exact:
    case Method::multi_rate_lifted:
    case Method::rig_loop:
      if (a.pade_order != 0) return false;
      break;
    default:  // a byte that names no method
      return false;
  }
  if (a.substeps < 1) return false;
  if (a.substeps == 1 && (a.command_order != 0 || a.target_latency_ticks != 0)) return false;
  if (a.substeps > 1 && (a.command_order < 1 || a.command_order > 3 || a.target_latency_ticks >= a.substeps ||
                         (a.method != Method::multi_rate_lifted && a.method != Method::rig_loop)))
    return false;
  if (a.story_count == 0) return false;
  // Modes are numbered from 1; 0 names a pole that the delay itself creates (it has no mode).
  if (a.critical_mode > a.story_count) return false;
  if (!setup_makes_sense(a) || !intervals_make_sense(a) || !actuator_thresholds_make_sense(a)) return false;
  // The firmware may print tool_version as a C string.
  bool terminated = false;
  for (char c : a.tool_version) terminated = terminated || c == '\0';
  return terminated;
}

}  // namespace

crypto::Sha256Digest compute_integrity(const LimitArtifact& a) {
  static constexpr char kTag[] = "rths-limit-v4";
  crypto::Sha256 hasher;
  hasher.update(kTag, sizeof kTag - 1);  // without the NUL
  update_le(hasher, a.format_version);
  hasher.update(a.tool_version.data(), a.tool_version.size());
  update_le(hasher, static_cast<std::uint8_t>(a.method));
  update_le(hasher, a.pade_order);
  update_le(hasher, a.critical_mode);
  update_le(hasher, a.story_count);
  update_double(hasher, a.tau_cr_s);
  update_double(hasher, a.omega_cr_rad_s);
  update_double(hasher, a.margin_s);
  update_double(hasher, a.dt_s);
  update_double(hasher, a.lambda);
  update_le(hasher, a.substeps);
  update_le(hasher, a.command_order);
  update_le(hasher, a.target_latency_ticks);
  update_le(hasher, static_cast<std::uint8_t>(a.compensation.mode));
  update_le(hasher, static_cast<std::uint32_t>(a.compensation.order));
  update_double(hasher, a.compensation.compensated_delay_s);
  update_le(hasher, static_cast<std::uint8_t>(a.actuator.dynamics));
  update_double(hasher, a.actuator.time_constant_s);
  update_double(hasher, a.actuator.natural_frequency_hz);
  update_double(hasher, a.actuator.damping_ratio);
  update_double(hasher, a.nominal_delay_s);
  update_le(hasher, a.interval_count);
  for (const DelayInterval& v : a.stable_intervals) {
    update_double(hasher, v.lo_s);
    update_double(hasher, v.hi_s);
  }
  update_le(hasher, a.actuator_count);
  for (const double t : a.actuator_tau_s) update_double(hasher, t);
  hasher.update(a.model_sha256.data(), a.model_sha256.size());
  return hasher.finish();
}

void seal(LimitArtifact& artifact) { artifact.integrity_sha256 = compute_integrity(artifact); }

const char* describe(ArmCheck result) {
  switch (result) {
    case ArmCheck::ok:
      return "The limit artifact is valid for this model, time step, lambda, loop rates, compensation and actuator.";
    case ArmCheck::bad_format_version:
      return "The limit artifact has a format version this firmware does not understand (format 4 is "
             "read; regenerate older ones with rths-analyze limit).";
    case ArmCheck::integrity_mismatch:
      return "The limit artifact is corrupt or was edited: its integrity digest does not match.";
    case ArmCheck::bad_values:
      return "The limit artifact holds invalid values (non-finite, non-positive, margin not "
             "below tau_cr, intervals out of order, or a method that cannot give them).";
    case ArmCheck::model_hash_mismatch:
      return "The limit artifact was computed for a different structural model.";
    case ArmCheck::dt_mismatch:
      return "The limit artifact was computed for a different controller time step.";
    case ArmCheck::lambda_mismatch:
      return "The limit artifact was computed for a different integration lambda.";
    case ArmCheck::rate_mismatch:
      return "The limit artifact was computed for a different multi-rate loop (substeps, command "
             "order or target latency).";
    case ArmCheck::unstable_at_nominal:
      return "The limit artifact's nominal actuator delay lies in no stable interval (with the margin "
             "inside its edges): the analysed loop is unstable where the test would run.";
    case ArmCheck::compensation_mismatch:
      return "The limit artifact was computed for a different delay compensation (mode, order or "
             "compensated delay).";
    case ArmCheck::actuator_mismatch:
      return "The limit artifact was computed for a different actuator (its dynamics or their "
             "parameters).";
    case ArmCheck::actuator_count_mismatch:
      return "The limit artifact holds a threshold per actuator for another number of actuators than "
             "the controller drives.";
  }
  return "Unknown arming check result.";
}

ArmCheck check_for_arming(const LimitArtifact& artifact, const crypto::Sha256Digest& model_hash,
                          double dt_s, double lambda, const LoopSetup& setup) {
  if (artifact.format_version != kFormatVersion) return ArmCheck::bad_format_version;
  if (compute_integrity(artifact) != artifact.integrity_sha256) {
    return ArmCheck::integrity_mismatch;
  }
  if (!values_make_sense(artifact)) return ArmCheck::bad_values;
  const int operating = interval_holding(artifact, artifact.nominal_delay_s);
  if (operating < 0 || artifact.stable_intervals[static_cast<std::size_t>(operating)].hi_s != artifact.tau_cr_s)
    return ArmCheck::unstable_at_nominal;
  if (artifact.model_sha256 != model_hash) return ArmCheck::model_hash_mismatch;
  // Written so that a NaN dt_s fails too. artifact.dt_s > 0 is established above.
  if (!(std::fabs(artifact.dt_s - dt_s) <= 1e-9 * artifact.dt_s)) return ArmCheck::dt_mismatch;
  if (!(artifact.lambda == lambda)) return ArmCheck::lambda_mismatch;
  if (!(artifact.rates() == setup.rates)) return ArmCheck::rate_mismatch;
  if (!model::same_compensation(artifact.compensation, setup.compensation)) return ArmCheck::compensation_mismatch;
  if (!model::same_dynamics(artifact.actuator, setup.actuator)) return ArmCheck::actuator_mismatch;
  if (artifact.per_actuator() && setup.actuators != 0 && artifact.actuator_count != setup.actuators)
    return ArmCheck::actuator_count_mismatch;
  return ArmCheck::ok;
}

}  // namespace rths::limit
