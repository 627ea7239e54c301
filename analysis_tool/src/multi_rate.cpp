#include "multi_rate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rths::analysis {
namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

RigLoop uncompensated(const MultiRateLoop& loop) {
  RigLoop r;
  r.rates = loop;
  return r;
}

void take_mode(const LiftedLoop& L, MultiRateCriticalDelay& out) {
  const LiftedLoop::Mode m = L.dominant_mode();
  out.critical_eigenvalue = m.eigenvalue;
  out.omega_cr_rad_s = m.omega_rad_s;
  out.lifted_states = m.states;
}

}  // namespace

MultiRateMap multi_rate_map(const std::vector<model::Story>& stories, const MultiRateLoop& loop, double tau_s) {
  return LiftedLoop(stories, uncompensated(loop), tau_s).map();
}

double multi_rate_spectral_radius(const std::vector<model::Story>& stories, const MultiRateLoop& loop, double tau_s) {
  return LiftedLoop(stories, uncompensated(loop), tau_s).spectral_radius();
}

MultiRateCriticalDelay multi_rate_critical_delay(const std::vector<model::Story>& stories, const MultiRateLoop& loop,
                                                 double tau_max_s) {
  validate(loop);
  if (!(tau_max_s > 0.0) || !std::isfinite(tau_max_s)) bad("tau_max_s must be finite and > 0");
  MultiRateCriticalDelay out;
  out.searched_tau_max_s = tau_max_s;
  auto rho = [&](double tau) {
    ++out.evaluations;
    return LiftedLoop(stories, uncompensated(loop), tau).spectral_radius();
  };
  out.rho_at_zero = rho(0.0);
  if (out.rho_at_zero >= 1.0) {
    out.unstable_without_delay = true;
    out.found = true;
    take_mode(LiftedLoop(stories, uncompensated(loop), 0.0), out);
    return out;
  }
  const double h = loop.tick_s / 8.0;
  const long steps = static_cast<long>(std::ceil(tau_max_s / h - 1e-9));
  for (long i = 1; i <= steps; ++i) {
    const double hi_tau = std::min(tau_max_s, static_cast<double>(i) * h);
    if (rho(hi_tau) < 1.0) continue;
    double lo = static_cast<double>(i - 1) * h, hi = hi_tau;
    while (hi - lo > 1e-9) {
      const double mid = 0.5 * (lo + hi);
      (rho(mid) >= 1.0 ? hi : lo) = mid;
    }
    out.found = true;
    out.tau_cr_s = 0.5 * (lo + hi);
    take_mode(LiftedLoop(stories, uncompensated(loop), out.tau_cr_s), out);
    return out;
  }
  return out;
}

}  // namespace rths::analysis
