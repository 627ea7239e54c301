#include "two_dof.hpp"

#include <cmath>

namespace rths::analysis {

FrameModel make_two_dof(const TwoDofSplit& p) {
  FrameModel m;
  m.name = "2-DOF split";
  m.source = "(generated)";
  m.integration.lambda = p.lambda;
  m.integration.dt_s = p.dt_s;
  const double mn = p.mass_n_kg, mp = p.mass_ratio * p.mass_n_kg;
  const double kn = mn * p.omega_n_rad_s * p.omega_n_rad_s;
  const double wp = p.frequency_ratio * p.omega_n_rad_s;
  const double kp = mp * wp * wp;
  using model::Substructure;
  m.stories.push_back({mn, kn, 2.0 * p.zeta * std::sqrt(kn * mn), Substructure::numerical, Substructure::numerical});
  m.stories.push_back({mp, kp, 2.0 * p.zeta * std::sqrt(kp * mp), Substructure::physical, Substructure::physical});
  return m;
}

}  // namespace rths::analysis
