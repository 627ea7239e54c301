#include "rig_emulator.hpp"

#include "rig_loop.hpp"

namespace rths::sim {

RigRun run_rig_mode(const std::vector<model::Story>& stories, const RigOptions& opt) {
  using model::Substructure;
  int n = 0, r = 0;
  for (std::size_t i = 0; i < stories.size(); ++i) {
    if (stories[i].mass_from == Substructure::numerical) ++n;
    const bool below = i > 0 && stories[i - 1].mass_from == Substructure::numerical;
    if (stories[i].force_from == Substructure::physical && (below || stories[i].mass_from == Substructure::numerical)) ++r;
  }
  switch (opt.scalar) {
    case ControllerScalar::float32: return rig_loop::run_sized<float>(n, r, stories, opt);
    case ControllerScalar::fixed_q31_32: return rig_loop::run_sized<fixed::Q31_32>(n, r, stories, opt);
    case ControllerScalar::float64: break;
  }
  return rig_loop::run_sized<double>(n, r, stories, opt);
}

}  // namespace rths::sim
