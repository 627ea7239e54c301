// Rig mode's loop for every controller size, Scalar = double (rig_loop.hpp).
#include "rig_loop.hpp"

namespace rths::sim::rig_loop {
template RigRun run_sized<double>(int, int, const std::vector<model::Story>&, const RigOptions&);
}  // namespace rths::sim::rig_loop
