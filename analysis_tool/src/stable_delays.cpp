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

CompensatedDelayBand stable_compensated_delays(const std::vector<model::Story>& stories, const RigLoop& loop, double tau_a_s,
                                               double tau_c_max_s) {
  if (loop.compensation.mode == control::CompensationMode::none)
    throw std::invalid_argument("compensation: the band of compensated delays needs poly:N or adaptive");
  if (!(tau_c_max_s > 0.0) || !std::isfinite(tau_c_max_s)) throw std::invalid_argument("tau_c_max_s must be finite and > 0");
  CompensatedDelayBand b;
  b.tau_a_s = tau_a_s;
  const bool adaptive = loop.compensation.mode == control::CompensationMode::adaptive;
  b.centre_s = adaptive ? tau_a_s + model::low_frequency_lag_s(loop.actuator) : loop.compensation.compensated_delay_s;
  b.tau_c_max_s = std::max(tau_c_max_s, b.centre_s);
  RigLoop at = loop;
  at.compensation.mode = control::CompensationMode::polynomial;  // adaptive at a given estimate is poly:p there
  auto stable = [&](double tau_c) {
    at.compensation.compensated_delay_s = tau_c;
    return LiftedLoop(stories, at, tau_a_s).spectral_radius() < 1.0;
  };
  auto omega_at = [&](double tau_c) {
    at.compensation.compensated_delay_s = tau_c;
    return LiftedLoop(stories, at, tau_a_s).dominant_mode().omega_rad_s;
  };
  b.lo_s = b.hi_s = b.centre_s;
  b.stable = stable(b.centre_s);
  if (!b.stable) return b;
  const double h = loop.rates.tick_s / 8.0;
  // One side: from the centre in direction `dir` (+1 up, -1 down) to `end`; returns the band's edge.
  auto side = [&](double dir, double end, DelayEdge& edge, bool& found) {
    double inside = b.centre_s;
    if (inside == end) return end;
    for (long i = 1;; ++i) {
      double tau_c = b.centre_s + dir * static_cast<double>(i) * h;
      if (dir * (tau_c - end) >= 0.0) tau_c = end;
      if (!stable(tau_c)) {
        double a = inside, c = tau_c;
        while (std::abs(c - a) > 1e-9) {
          const double mid = 0.5 * (a + c);
          (stable(mid) ? a : c) = mid;
        }
        edge.tau_s = 0.5 * (a + c);
        edge.omega_rad_s = omega_at(c);
        edge.destabilising = true;
        found = true;
        return edge.tau_s;
      }
      inside = tau_c;
      if (tau_c == end) return end;
    }
  };
  b.lo_s = side(-1.0, 0.0, b.lo_edge, b.lo_edge_found);
  b.hi_s = side(+1.0, b.tau_c_max_s, b.hi_edge, b.hi_edge_found);
  return b;
}

}  // namespace rths::analysis
