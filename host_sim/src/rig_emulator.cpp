#include "rig_emulator.hpp"

#include "loop_size.hpp"
#include "rig_loop.hpp"

namespace rths::sim {

RigRun run_rig_mode(const std::vector<model::Story>& stories, const RigOptions& opt) {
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
