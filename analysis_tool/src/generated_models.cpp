#include "generated_models.hpp"

#include <cmath>
#include <string>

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

FrameModel make_uniform_frame(int stories, int physical_top, double mass_kg, double story_hz, double zeta,
                              double dt_s) {
  FrameModel m;
  m.name = std::to_string(stories) + "-storey uniform frame";
  m.source = "(generated)";
  m.integration.dt_s = dt_s;
  const double w = 2.0 * 3.14159265358979323846 * story_hz;
  const double k = mass_kg * w * w;
  for (int i = 0; i < stories; ++i) {
    const auto side = i >= stories - physical_top ? model::Substructure::physical : model::Substructure::numerical;
    m.stories.push_back({mass_kg, k, 2.0 * zeta * std::sqrt(k * mass_kg), side, side});
  }
  return m;
}

}  // namespace rths::analysis
