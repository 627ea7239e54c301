#include "rths/limit/limit_artifact.hpp"

#include "rths/crypto/canonical_encoding.hpp"

#include <cmath>
#include <cstddef>

namespace rths::limit {
namespace {

using crypto::update_double;
using crypto::update_le;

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
      if (a.pade_order != 0) return false;
      break;
    default:  // a byte that names no method
      return false;
  }
  if (a.substeps < 1) return false;
  if (a.substeps == 1 && (a.command_order != 0 || a.target_latency_ticks != 0)) return false;
  if (a.substeps > 1 && (a.command_order < 1 || a.command_order > 3 || a.target_latency_ticks >= a.substeps ||
                         a.method != Method::multi_rate_lifted))
    return false;
  if (a.story_count == 0) return false;
  // Modes are numbered from 1; 0 names a pole that the delay itself creates (it has no mode).
  if (a.critical_mode > a.story_count) return false;
  // The firmware may print tool_version as a C string.
  bool terminated = false;
  for (char c : a.tool_version) terminated = terminated || c == '\0';
  return terminated;
}

}  // namespace

crypto::Sha256Digest compute_integrity(const LimitArtifact& a) {
  static constexpr char kTag[] = "rths-limit-v2";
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
  hasher.update(a.model_sha256.data(), a.model_sha256.size());
  return hasher.finish();
}

void seal(LimitArtifact& artifact) { artifact.integrity_sha256 = compute_integrity(artifact); }

const char* describe(ArmCheck result) {
  switch (result) {
    case ArmCheck::ok:
      return "The limit artifact is valid for this model, time step, lambda and loop rates.";
    case ArmCheck::bad_format_version:
      return "The limit artifact has a format version this firmware does not understand.";
    case ArmCheck::integrity_mismatch:
      return "The limit artifact is corrupt or was edited: its integrity digest does not match.";
    case ArmCheck::bad_values:
      return "The limit artifact holds invalid values (non-finite, non-positive, margin not "
             "below tau_cr, or inconsistent method).";
    case ArmCheck::model_hash_mismatch:
      return "The limit artifact was computed for a different structural model.";
    case ArmCheck::dt_mismatch:
      return "The limit artifact was computed for a different controller time step.";
    case ArmCheck::lambda_mismatch:
      return "The limit artifact was computed for a different integration lambda.";
    case ArmCheck::rate_mismatch:
      return "The limit artifact was computed for a different multi-rate loop (substeps, command "
             "order or target latency).";
  }
  return "Unknown arming check result.";
}

ArmCheck check_for_arming(const LimitArtifact& artifact, const crypto::Sha256Digest& model_hash,
                          double dt_s, double lambda, const LoopRates& rates) {
  if (artifact.format_version != kFormatVersion) return ArmCheck::bad_format_version;
  if (compute_integrity(artifact) != artifact.integrity_sha256) {
    return ArmCheck::integrity_mismatch;
  }
  if (!values_make_sense(artifact)) return ArmCheck::bad_values;
  if (artifact.model_sha256 != model_hash) return ArmCheck::model_hash_mismatch;
  // Written so that a NaN dt_s fails too. artifact.dt_s > 0 is established above.
  if (!(std::fabs(artifact.dt_s - dt_s) <= 1e-9 * artifact.dt_s)) return ArmCheck::dt_mismatch;
  if (!(artifact.lambda == lambda)) return ArmCheck::lambda_mismatch;
  if (!(artifact.rates() == rates)) return ArmCheck::rate_mismatch;
  return ArmCheck::ok;
}

}  // namespace rths::limit
