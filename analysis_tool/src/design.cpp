#include "design.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "frame_matrices.hpp"

namespace rths::analysis {
namespace {

double zeta_of(const model::Story& s) { return s.damping_Ns_per_m / (2.0 * std::sqrt(s.stiffness_N_per_m * s.mass_kg)); }

// tau_cr - target, or NaN when the loop has no critical delay there.
double mismatch(const FrameModel& m, const DesignRequest& req, double value, bool trace, CriticalDelayResult* out) {
  const FrameModel changed = with_parameter(m, req.story, req.parameter, value);
  CriticalDelayOptions opt;
  opt.trace_mode = trace;
  opt.tau_max_s = std::max(1.0, 10.0 * req.target_tau_s);
  const CriticalDelayResult r = critical_delay(assemble_frame(changed.stories), req.method, m.integration.lambda, opt);
  if (out) *out = r;
  if (!r.found || r.unstable_without_delay) return std::numeric_limits<double>::quiet_NaN();
  return r.tau_cr_s - req.target_tau_s;
}

}  // namespace

DesignParameter parse_design_parameter(const std::string& name) {
  if (name == "mass") return DesignParameter::mass;
  if (name == "stiffness") return DesignParameter::stiffness;
  if (name == "damping-ratio") return DesignParameter::damping_ratio;
  throw std::invalid_argument("unknown --parameter '" + name + "' (known: mass, stiffness, damping-ratio)");
}

const char* to_string(DesignParameter p) {
  switch (p) {
    case DesignParameter::mass: return "mass";
    case DesignParameter::stiffness: return "stiffness";
    case DesignParameter::damping_ratio: return "damping-ratio";
  }
  return "?";
}

const ValueRange& parameter_range(DesignParameter p) {
  switch (p) {
    case DesignParameter::mass: return kMassRange;
    case DesignParameter::stiffness: return kStiffnessRange;
    case DesignParameter::damping_ratio: return kDampingRatioRange;
  }
  return kMassRange;
}

double parameter_value(const FrameModel& model, int story, DesignParameter p) {
  const model::Story& s = model.stories.at(static_cast<std::size_t>(story - 1));
  switch (p) {
    case DesignParameter::mass: return s.mass_kg;
    case DesignParameter::stiffness: return s.stiffness_N_per_m;
    case DesignParameter::damping_ratio: return zeta_of(s);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

FrameModel with_parameter(const FrameModel& model, int story, DesignParameter p, double value) {
  FrameModel m = model;
  model::Story& s = m.stories.at(static_cast<std::size_t>(story - 1));
  const double zeta = zeta_of(s);
  switch (p) {
    case DesignParameter::mass: {
      const double w2 = s.stiffness_N_per_m / s.mass_kg;
      s.mass_kg = value;
      s.stiffness_N_per_m = value * w2;
      break;
    }
    case DesignParameter::stiffness: s.stiffness_N_per_m = value; break;
    case DesignParameter::damping_ratio: break;  // set below
  }
  const double z = p == DesignParameter::damping_ratio ? value : zeta;
  s.damping_Ns_per_m = 2.0 * z * std::sqrt(s.stiffness_N_per_m * s.mass_kg);
  return m;
}

DesignResult design(const FrameModel& model, const DesignRequest& req) {
  if (req.story < 1 || req.story > static_cast<int>(model.stories.size()))
    throw std::invalid_argument("--story must be 1.." + std::to_string(model.stories.size()));
  // Bounded: the critical delay is searched up to max(1 s, 10 x target), and a target of 1e6 s
  // made that search run out of memory.
  require_in_range("--target-tau-s", req.target_tau_s, kDesignTargetTauRange);
  const ValueRange& allowed = parameter_range(req.parameter);
  const double v0 = parameter_value(model, req.story, req.parameter);
  double lo = std::max(v0 / 100.0, allowed.lo), hi = std::min(v0 * 100.0, allowed.hi);
  if (req.range) {
    lo = require_in_range("--range LO", req.range->first, allowed);
    hi = require_in_range("--range HI", req.range->second, allowed);
  }
  if (!(lo < hi)) {
    std::ostringstream o;
    o << "--range LO,HI must have LO < HI (got " << lo << "," << hi << ")";
    throw std::invalid_argument(o.str());
  }

  // Bracket on a log grid: the first sign change of tau_cr(value) - target.
  const int n = 64;
  double a = std::numeric_limits<double>::quiet_NaN(), fa = std::numeric_limits<double>::quiet_NaN(), b = std::numeric_limits<double>::quiet_NaN(), fb = std::numeric_limits<double>::quiet_NaN();
  double prev_v = std::numeric_limits<double>::quiet_NaN(), prev_f = std::numeric_limits<double>::quiet_NaN();
  double tau_min = std::numeric_limits<double>::infinity(), tau_max = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) {
    const double v = lo * std::pow(hi / lo, static_cast<double>(i) / n);
    const double f = mismatch(model, req, v, false, nullptr);
    if (!std::isnan(f)) {
      tau_min = std::min(tau_min, f + req.target_tau_s);
      tau_max = std::max(tau_max, f + req.target_tau_s);
    }
    if (!std::isnan(f) && !std::isnan(prev_f) && (f == 0.0 || (f > 0.0) != (prev_f > 0.0))) {
      a = prev_v, fa = prev_f, b = v, fb = f;
      break;
    }
    prev_v = v, prev_f = f;
  }
  if (std::isnan(a)) {
    std::ostringstream o;
    o << "no " << to_string(req.parameter) << " of story " << req.story << " in [" << lo << ", " << hi
      << "] gives tau_cr = " << req.target_tau_s * 1e3 << " ms";
    if (tau_min <= tau_max) o << " (tau_cr spans " << tau_min * 1e3 << " .. " << tau_max * 1e3 << " ms there)";
    o << "; widen --range";
    throw DesignError(o.str());
  }
  // Bisection in log(value): tau_cr is smooth but not always monotone over the whole range.
  for (int it = 0; it < 200; ++it) {
    const double m = std::sqrt(a * b);
    const double fm = mismatch(model, req, m, false, nullptr);
    if (std::isnan(fm)) break;
    if ((fm > 0.0) == (fa > 0.0)) a = m, fa = fm;
    else b = m, fb = fm;
    if (std::abs(b - a) < 1e-13 * b || std::abs(fm) < 1e-12 * req.target_tau_s) break;
  }
  DesignResult out;
  out.value = std::abs(fa) < std::abs(fb) ? a : b;
  mismatch(model, req, out.value, true, &out.result);
  out.model = with_parameter(model, req.story, req.parameter, out.value);
  return out;
}

}  // namespace rths::analysis
