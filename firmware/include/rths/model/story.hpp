#pragma once
// The shear-frame model shared by the analysis tool, the firmware and the simulators.
//
// A frame is a list of stories from the ground up. Story i connects floor i-1 (floor 0 is the
// ground) to floor i and carries the mass of floor i. All values are SI and already derived:
// the model-file reader turns `frequency_hz` and `damping_ratio` into stiffness and damping.
//
// Plain data, no allocation: the firmware keeps stories in a fixed array, the tools in a vector.

#include <cstddef>
#include <cstdint>

namespace rths::model {

// Who provides a quantity during a hybrid test.
enum class Substructure : std::uint8_t {
  numerical = 0,  // computed by the controller
  physical = 1,   // the specimen on the rig
};

struct Story {
  double mass_kg = 0.0;            // mass of the floor this story carries
  double stiffness_N_per_m = 0.0;  // story (inter-storey) stiffness
  double damping_Ns_per_m = 0.0;   // story (inter-storey) viscous damper
  // Who provides the story's restoring force (the model file's `substructure`), and who carries
  // the floor mass (`floor`; default: the same).
  Substructure force_from = Substructure::numerical;
  Substructure mass_from = Substructure::numerical;
};

// Gui-lambda explicit integration; lambda = 4 is the CR (Chen-Ricles) method.
struct Integration {
  double lambda = 4.0;
  double dt_s = 0.0;
};

}  // namespace rths::model
