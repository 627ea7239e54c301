// Sequence tracking of the protocol's 4-bit counters (rths/protocol/sequence_tracker.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "protocol_samples.hpp"

using namespace rths::protocol;
using namespace rths::test;

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ProtocolSequence){};

TEST(ProtocolSequence, InOrderAcrossWrapAround) {
  SequenceTracker t;
  CHECK_FALSE(t.synced());
  CHECK(t.update(14).status == SequenceStatus::first);
  CHECK(t.synced());
  for (unsigned i = 0; i < 40; ++i) {
    const SequenceUpdate u = t.update(static_cast<std::uint8_t>((15 + i) % 16));
    CHECK(u.status == SequenceStatus::in_order);
    LONGS_EQUAL(0, u.lost);
  }
  LONGS_EQUAL(41, t.counts().frames);
  LONGS_EQUAL(1, t.counts().first);
  LONGS_EQUAL(40, t.counts().in_order);
  LONGS_EQUAL(0, t.counts().lost_frames);
}

TEST(ProtocolSequence, RepeatedAndLost) {
  SequenceTracker t;
  t.update(3);
  CHECK(t.update(3).status == SequenceStatus::repeated);
  SequenceUpdate u = t.update(6);  // 4, 5 missing
  CHECK(u.status == SequenceStatus::lost);
  LONGS_EQUAL(2, u.lost);
  u = t.update(1);  // 7..15, 0 missing, across the wrap
  CHECK(u.status == SequenceStatus::lost);
  LONGS_EQUAL(10, u.lost);
  u = t.update(0);  // d = 15: 14 lost (CAN does not reorder one identifier)
  CHECK(u.status == SequenceStatus::lost);
  LONGS_EQUAL(14, u.lost);
  CHECK(t.update(1).status == SequenceStatus::in_order);
  CHECK(t.update(0x21).status == SequenceStatus::repeated);  // only the low 4 bits count
  const SequenceCounts& c = t.counts();
  LONGS_EQUAL(7, c.frames);
  LONGS_EQUAL(1, c.first);
  LONGS_EQUAL(1, c.in_order);
  LONGS_EQUAL(2, c.repeated);
  LONGS_EQUAL(3, c.lost_events);
  LONGS_EQUAL(26, c.lost_frames);
}

TEST(ProtocolSequence, GapOfSixteenAliasesToInOrder) {
  // Documented limit of a 4-bit counter; the staleness timeout catches such gaps.
  SequenceTracker t;
  t.update(5);
  CHECK(t.update(static_cast<std::uint8_t>((5 + 17) % 16)).status == SequenceStatus::in_order);
}

TEST(ProtocolSequence, ResyncAndClear) {
  SequenceTracker t;
  t.update(1);
  t.update(9);
  t.resync();
  CHECK_FALSE(t.synced());
  CHECK(t.update(4).status == SequenceStatus::first);
  LONGS_EQUAL(2, t.counts().first);
  LONGS_EQUAL(1, t.counts().lost_events);
  t.clear_counts();
  LONGS_EQUAL(0, t.counts().frames);
  CHECK(t.update(5).status == SequenceStatus::in_order);
}

TEST(ProtocolSequence, TracksDecodedFeedbackStream) {
  // Node sends 0..15, 0..15; the bus drops two frames and one is corrupted.
  const Config cfg = config(Profile::classic, 3);
  SequenceTracker t;
  DecodeCounts d;
  for (unsigned tick = 0; tick < 32; ++tick) {
    CanFrame f{};
    CHECK(encode_feedback(sample_feedback(static_cast<std::uint8_t>(tick % 16), 3), cfg, f) == EncodeResult::ok);
    if (tick == 7 || tick == 8) continue;  // lost on the bus
    if (tick == 20) flip_bit(f, 33);
    Feedback fb;
    const DecodeResult r = decode_feedback(f, cfg, fb);
    d.count(r);
    if (r == DecodeResult::ok) t.update(fb.counter);
  }
  LONGS_EQUAL(29, d[DecodeResult::ok]);
  LONGS_EQUAL(1, d[DecodeResult::bad_crc]);
  LONGS_EQUAL(0, d[DecodeResult::bad_mux]);
  LONGS_EQUAL(2, t.counts().lost_events);
  LONGS_EQUAL(3, t.counts().lost_frames);
  LONGS_EQUAL(26, t.counts().in_order);
}

