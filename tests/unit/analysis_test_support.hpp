#pragma once
// Shared helpers of the analysis unit tests: the paper's models and an independent, brute-force
// critical delay from the swept root locus (the paper's way) to cross-check the eigen-crossing.

#include <limits>
#include <cmath>
#include <complex>
#include <functional>
#include <vector>

#include "critical_delay.hpp"
#include "frame_matrices.hpp"
#include "loop_model.hpp"
#include "model_file.hpp"

namespace rths::test {

using analysis::cd;

inline std::vector<model::Story> paper_2dof() {
  const double k = std::pow(2.0 * 3.14159265358979323846 * 5.0, 2.0);
  const double c = 2.0 * 0.044 * std::sqrt(k);
  using model::Substructure;
  return {{1.0, k, c, Substructure::numerical, Substructure::numerical},
          {1.0, k, c, Substructure::physical, Substructure::physical}};
}

// Largest Re s (continuous) or |z| - 1 (discrete) over all closed-loop poles: > 0 is unstable.
inline double instability(const analysis::LoopModel& L, const analysis::DelayModel& d, double tau) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const cd& p : analysis::closed_loop_poles(L, d, tau))
    worst = std::max(worst, L.domain == analysis::Domain::continuous ? p.real() : std::abs(p) - 1.0);
  return worst;
}

// The first delay at which the swept locus turns unstable: scan, then bisect to 1e-12 s.
inline double swept_tau_cr(const analysis::LoopModel& L, const analysis::DelayModel& d, double tau_max, int n = 400) {
  double lo = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double t = tau_max * i / n;
    if (instability(L, d, t) > 0.0) {
      double a = lo, b = t;
      while (b - a > 1e-12) {
        const double m = 0.5 * (a + b);
        (instability(L, d, m) > 0.0 ? b : a) = m;
      }
      return 0.5 * (a + b);
    }
    lo = t;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace rths::test
