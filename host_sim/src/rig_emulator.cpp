#include "rig_emulator.hpp"

#include <cmath>

#include "loop_size.hpp"
#include "rig_loop.hpp"

namespace rths::sim {

std::string check_specimen_as_built(const std::vector<model::Story>& modelled, const std::vector<model::Story>& built) {
  if (built.size() != modelled.size())
    return "the specimen as built has " + std::to_string(built.size()) + " stories, the model " + std::to_string(modelled.size());
  for (std::size_t i = 0; i < built.size(); ++i) {
    const model::Story &b = built[i], &m = modelled[i];
    const std::string story = "story " + std::to_string(i + 1) + " of the specimen as built";
    if (b.force_from != m.force_from || b.mass_from != m.mass_from) return story + " is partitioned otherwise than the model's";
    if (!std::isfinite(b.mass_kg) || !std::isfinite(b.stiffness_N_per_m) || !std::isfinite(b.damping_Ns_per_m))
      return story + " has a non-finite value";
    if (!(b.mass_kg > 0.0) || b.stiffness_N_per_m < 0.0 || b.damping_Ns_per_m < 0.0)
      return story + " needs a mass > 0, stiffness and damping >= 0";
  }
  return {};
}

RigRun run_rig_mode(const std::vector<model::Story>& stories, const RigOptions& opt) {
  if (!opt.specimen.empty()) {
    if (std::string e = check_specimen_as_built(stories, opt.specimen); !e.empty()) {
      RigRun out;
      out.error = std::move(e);
      return out;
    }
  }
  const LoopSize size = loop_size(stories);
  const int n = size.numerical_floors, r = size.actuators;
  switch (opt.scalar) {
    case ControllerScalar::float32: return rig_loop::run_sized<float>(n, r, stories, opt);
    case ControllerScalar::fixed_q31_32: return rig_loop::run_sized<fixed::Q31_32>(n, r, stories, opt);
    case ControllerScalar::float64: break;
  }
  return rig_loop::run_sized<double>(n, r, stories, opt);
}

}  // namespace rths::sim
