#pragma once
// Classifies the 4-bit sequence counters of one received message stream and counts the result.
//
// One tracker per stream (e.g. the controller keeps one for the feedback frames; the node one
// for the command frames). Feed it the counter of every frame that decoded OK, in arrival order.
// Counters live in 0..15 and wrap; with d = (counter - previous) mod 16:
//   d == 1        in order
//   d == 0        repeated (same counter again: duplicate, or a sender that stopped counting)
//   d == 2..15    lost: d - 1 frames are missing
// Limits of a 4-bit counter, by design: a gap of 16 k + d frames reads as d - 1 lost (a gap of
// exactly 16 reads as in order). Long gaps are the job of the tick-based staleness timeouts
// (timing::kFeedbackStaleTicks), not of this class. CAN does not reorder frames of one
// identifier, so d == 15 is counted as 14 lost, not as one frame from the past.
//
// Detection only: what the controller does about losses and repeats is in the safety document.
// Counts are plain uint32 counters that wrap after 2^32 events (24 days at 2048 Hz).
// Cost: a few integer operations per update; no allocation.

#include <array>
#include <cstdint>

#include "rths/protocol/messages.hpp"

namespace rths::protocol {

enum class SequenceStatus : std::uint8_t {
  first,     // first counter after construction or resync(): nothing to compare with
  in_order,
  repeated,
  lost,
};

struct SequenceUpdate {
  SequenceStatus status;
  std::uint8_t lost;  // frames missing before this one (1..14 when status == lost, else 0)
};

struct SequenceCounts {
  std::uint32_t frames = 0;       // updates
  std::uint32_t first = 0;        // (re)synchronisations
  std::uint32_t in_order = 0;
  std::uint32_t repeated = 0;
  std::uint32_t lost_events = 0;  // updates that found a gap
  std::uint32_t lost_frames = 0;  // sum of the gaps
};

class SequenceTracker {
 public:
  static constexpr std::uint8_t kModulus = 16;

  // `counter` is taken modulo 16 (only its low 4 bits are used).
  SequenceUpdate update(std::uint8_t counter);

  // Forget the previous counter (e.g. after a stale timeout or a restart of the peer); the next
  // update reports `first`. Counts are kept.
  void resync() { synced_ = false; }

  void clear_counts() { counts_ = SequenceCounts{}; }
  const SequenceCounts& counts() const { return counts_; }
  bool synced() const { return synced_; }
  // The last counter seen (meaningful when synced()).
  std::uint8_t previous() const { return previous_; }

 private:
  SequenceCounts counts_{};
  std::uint8_t previous_ = 0;
  bool synced_ = false;
};

// Plain counters of decode outcomes of one stream, indexed by DecodeResult.
struct DecodeCounts {
  static constexpr unsigned kResults = 8;
  std::array<std::uint32_t, kResults> by_result{};

  void count(DecodeResult result) {
    const auto i = static_cast<unsigned>(result);
    if (i < kResults) ++by_result[i];
  }
  std::uint32_t operator[](DecodeResult result) const {
    const auto i = static_cast<unsigned>(result);
    return i < kResults ? by_result[i] : 0;
  }
};

}  // namespace rths::protocol
