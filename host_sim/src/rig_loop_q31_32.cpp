// Rig mode's loop for every controller size, Scalar = fixed::Q31_32 (rig_loop.hpp).
#include "rig_loop.hpp"

namespace rths::sim::rig_loop {
template RigRun run_sized<fixed::Q31_32>(int, int, const std::vector<model::Story>&, const RigOptions&);
}  // namespace rths::sim::rig_loop
