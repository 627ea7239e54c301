#include "rths/protocol/sequence_tracker.hpp"

#include <cstdint>

namespace rths::protocol {

SequenceUpdate SequenceTracker::update(std::uint8_t counter) {
  counter = static_cast<std::uint8_t>(counter % kModulus);
  ++counts_.frames;
  if (!synced_) {
    synced_ = true;
    previous_ = counter;
    ++counts_.first;
    return {SequenceStatus::first, 0};
  }
  const auto delta = static_cast<std::uint8_t>((counter + kModulus - previous_) % kModulus);
  previous_ = counter;
  if (delta == 1) {
    ++counts_.in_order;
    return {SequenceStatus::in_order, 0};
  }
  if (delta == 0) {
    ++counts_.repeated;
    return {SequenceStatus::repeated, 0};
  }
  const auto lost = static_cast<std::uint8_t>(delta - 1);
  ++counts_.lost_events;
  counts_.lost_frames += lost;
  return {SequenceStatus::lost, lost};
}

}  // namespace rths::protocol
