#include "stable_delays.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rths::analysis {

double StableDelaySet::tau_cr_s() const {
  if (intervals.empty() || intervals.front().first > 0.0) return 0.0;
  return intervals.front().second;
}

std::string compensation_name(const LoopCompensation& c) {
  switch (c.mode) {
    case control::CompensationMode::none: return "none";
    case control::CompensationMode::polynomial: return "poly:" + std::to_string(c.order);
    case control::CompensationMode::adaptive: return "adaptive";
  }
  return "?";
}

StableDelaySet rig_loop_stable_delays(const std::vector<model::Story>& stories, const RigLoop& loop, double tau_max_s) {
  if (!(tau_max_s > 0.0) || !std::isfinite(tau_max_s)) throw std::invalid_argument("tau_max_s must be finite and > 0");
  StableDelaySet out;
  out.searched_tau_max_s = tau_max_s;
  auto stable = [&](double tau) {
    ++out.evaluations;
    return LiftedLoop(stories, loop, tau).spectral_radius() < 1.0;
  };
  // The edge between a and b (stable(a) != stable(b)), bisected to 1e-9 s.
  auto edge = [&](double a, double b, bool stable_at_a) {
    while (b - a > 1e-9) {
      const double mid = 0.5 * (a + b);
      (stable(mid) == stable_at_a ? a : b) = mid;
    }
    DelayEdge e;
    e.tau_s = 0.5 * (a + b);
    e.destabilising = stable_at_a;
    e.omega_rad_s = LiftedLoop(stories, loop, stable_at_a ? b : a).dominant_mode().omega_rad_s;
    ++out.evaluations;
    return e;
  };
  out.rho_at_zero = LiftedLoop(stories, loop, 0.0).spectral_radius();
  ++out.evaluations;
  bool was_stable = out.rho_at_zero < 1.0;
  double open_at = 0.0;  // start of the stable interval being traced
  const double h = loop.rates.tick_s / 8.0;
  const long steps = static_cast<long>(std::ceil(tau_max_s / h - 1e-9));
  double prev = 0.0;
  for (long i = 1; i <= steps; ++i) {
    const double tau = std::min(tau_max_s, static_cast<double>(i) * h);
    const bool now = stable(tau);
    if (now != was_stable) {
      const DelayEdge e = edge(prev, tau, was_stable);
      out.edges.push_back(e);
      if (was_stable) out.intervals.emplace_back(open_at, e.tau_s);
      open_at = e.tau_s;
      was_stable = now;
    }
    prev = tau;
  }
  if (was_stable) out.intervals.emplace_back(open_at, tau_max_s);
  return out;
}

}  // namespace rths::analysis
