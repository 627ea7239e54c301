// Bus mode's loop for every controller size, in double (bus_loop.hpp): the one file that
// compiles ControllerNode for the bus loop.
#include "bus_loop.hpp"

namespace rths::sim {

template class BusLoop<1, 1>;
template class BusLoop<2, 1>;
template class BusLoop<3, 1>;
template class BusLoop<4, 1>;
template class BusLoop<5, 1>;
template class BusLoop<2, 2>;
template class BusLoop<3, 2>;

namespace bus_loop {
namespace {
template <int N, int R>
RigRun run(const std::vector<model::Story>& stories, const BusOptions& options, const BusLoopFaults& faults) {
  BusLoop<N, R> loop(stories, options);
  return loop.run(faults);
}
}  // namespace

RigRun run_sized(const LoopSize& size, const std::vector<model::Story>& stories, const BusOptions& options,
                 const BusLoopFaults& faults) {
  if (size.actuators == 1) {
    switch (size.numerical_floors) {
      case 1: return run<1, 1>(stories, options, faults);
      case 2: return run<2, 1>(stories, options, faults);
      case 3: return run<3, 1>(stories, options, faults);
      case 4: return run<4, 1>(stories, options, faults);
      case 5: return run<5, 1>(stories, options, faults);
      default: break;
    }
  } else if (size.actuators == 2) {
    switch (size.numerical_floors) {
      case 2: return run<2, 2>(stories, options, faults);
      case 3: return run<3, 2>(stories, options, faults);
      default: break;
    }
  }
  RigRun out;
  out.error = "bus mode is built for 1-5 numerical floors with one actuator, or 2-3 with two (this model: " +
              std::to_string(size.numerical_floors) + " numerical floors, " + std::to_string(size.actuators) + " actuators)";
  return out;
}
}  // namespace bus_loop

}  // namespace rths::sim
