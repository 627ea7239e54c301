#pragma once
// Shared helpers of the analysis unit tests: the paper's models, frames of other shapes, and an
// independent, brute-force critical delay from the swept root locus (the paper's way) to
// cross-check the eigen-crossing.

#include <limits>
#include <cmath>
#include <complex>
#include <functional>
#include <initializer_list>
#include <numbers>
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

// A shear frame of n stories, 1000 kg at 4 Hz upwards (+10 % and +0.5 Hz a storey), 3 % damping:
// every story numerical but the `physical` ones (story and floor), and the floors listed in
// `numerical_floors` numerical again (a tested column under a numerical floor).
inline std::vector<model::Story> shear_frame(std::initializer_list<int> physical, int n, std::initializer_list<int> numerical_floors = {}) {
  using model::Substructure;
  std::vector<model::Story> s;
  for (int i = 0; i < n; ++i) {
    const double m = 1000.0 * (1.0 + 0.1 * i), k = m * std::pow(2.0 * std::numbers::pi * (4.0 + 0.5 * i), 2.0);
    s.push_back({m, k, 2.0 * 0.03 * std::sqrt(k * m), Substructure::numerical, Substructure::numerical});
  }
  for (int p : physical) s[static_cast<std::size_t>(p)].force_from = s[static_cast<std::size_t>(p)].mass_from = Substructure::physical;
  for (int f : numerical_floors) s[static_cast<std::size_t>(f)].mass_from = Substructure::numerical;
  return s;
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
