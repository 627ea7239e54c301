#pragma once
// The sizes of the controller template a model needs: its numerical floors (N) and its interface
// stories, the physical stories with a numerical floor at one end, one actuator each (R). The
// emulated rigs (rig and bus mode) pick their Controller<N, R, ...> instantiation by them.

#include <vector>

#include "rths/model/partition.hpp"
#include "rths/model/story.hpp"

namespace rths::sim {

struct LoopSize {
  int numerical_floors = 0;
  int actuators = 0;
};

// Cost: O(stories).
inline LoopSize loop_size(const std::vector<model::Story>& stories) {
  using model::Substructure;
  LoopSize s;
  for (std::size_t i = 0; i < stories.size(); ++i) {
    if (stories[i].mass_from == Substructure::numerical) ++s.numerical_floors;
    if (model::interface_story(stories.data(), stories.size(), i)) ++s.actuators;
  }
  return s;
}

}  // namespace rths::sim
