// The firmware's ground-motion buffers (rths/control/ground_motion_buffer.hpp): the preloaded
// record's refusals, and the streamed ring's overflow and underrun accounting, alone and fed by a
// producer thread (label `threaded`: the TSan build runs it). The preloaded buffer holding the real
// record is checked against the host's interpolation in test_excitation.cpp.
#include <atomic>
#include <limits>
#include <thread>

#include "rths/control/ground_motion_buffer.hpp"

// CppUTest last: its leak-detector macros redefine `new`, which standard headers must not see.
#include <CppUTest/TestHarness.h>

TEST_GROUP(GroundMotionBuffer){};

TEST(GroundMotionBuffer, LoadFailureLeavesContentsUnchanged) {
  rths::control::GroundMotionBuffer<4> b;
  LONGS_EQUAL(0, b.size());
  DOUBLES_EQUAL(0.0, b.at(0.0), 0.0);  // nothing loaded: at rest
  const double first[] = {1.0, 2.0, 3.0};
  CHECK(b.load(first, 3, 0.1));
  DOUBLES_EQUAL(0.2, b.duration_s(), 1e-15);
  DOUBLES_EQUAL(1.5, b.at(0.05), 1e-12);

  const double five[] = {9.0, 9.0, 9.0, 9.0, 9.0};
  const double with_nan[] = {9.0, std::numeric_limits<double>::quiet_NaN()};
  const double with_inf[] = {std::numeric_limits<double>::infinity(), 9.0};
  CHECK_FALSE(b.load(five, 5, 0.1));      // more than Capacity
  CHECK_FALSE(b.load(five, -1, 0.1));     // negative count
  CHECK_FALSE(b.load(five, 2, 0.0));      // dt 0
  CHECK_FALSE(b.load(five, 2, -0.1));     // dt < 0
  CHECK_FALSE(b.load(five, 2, std::numeric_limits<double>::quiet_NaN()));
  CHECK_FALSE(b.load(five, 2, std::numeric_limits<double>::infinity()));
  CHECK_FALSE(b.load(with_nan, 2, 0.1));  // a sample not finite
  CHECK_FALSE(b.load(with_inf, 2, 0.1));
  CHECK_FALSE(b.load(nullptr, 2, 0.1));
  LONGS_EQUAL(3, b.size());
  DOUBLES_EQUAL(0.1, b.dt_s(), 0.0);
  DOUBLES_EQUAL(0.2, b.duration_s(), 1e-15);
  for (int i = 0; i < 3; ++i) DOUBLES_EQUAL(first[i], b.sample(i), 0.0);
  DOUBLES_EQUAL(2.5, b.at(0.15), 1e-12);

  CHECK(b.load(five, 4, 0.5));  // exactly Capacity
  LONGS_EQUAL(4, b.size());
  DOUBLES_EQUAL(1.5, b.duration_s(), 0.0);
  CHECK(b.load(five, 1, 0.5));  // one sample: the value at t = 0 only
  DOUBLES_EQUAL(9.0, b.at(0.0), 0.0);
  DOUBLES_EQUAL(0.0, b.at(0.1), 0.0);
  CHECK(b.load(nullptr, 0, 0.5));  // empty
  DOUBLES_EQUAL(0.0, b.at(0.0), 0.0);
  b.clear();
  LONGS_EQUAL(0, b.size());
}

TEST(GroundMotionBuffer, StreamedOverflowAndUnderrun) {
  rths::control::StreamedGroundMotion<3> s;
  LONGS_EQUAL(3, s.capacity());
  CHECK(s.empty());
  double out = -7.0;
  CHECK_FALSE(s.pop(out));  // nothing pushed yet
  DOUBLES_EQUAL(-7.0, out, 0.0);
  UNSIGNED_LONGS_EQUAL(1, s.underruns());
  CHECK(s.push(1.0));
  CHECK(s.push(2.0));
  CHECK(s.push(3.0));
  CHECK(s.full());
  CHECK_FALSE(s.push(4.0));  // dropped
  CHECK_FALSE(s.push(5.0));
  UNSIGNED_LONGS_EQUAL(2, s.overflows());
  LONGS_EQUAL(3, s.size());
  for (const double expected : {1.0, 2.0, 3.0}) {
    CHECK(s.pop(out));
    DOUBLES_EQUAL(expected, out, 0.0);
  }
  CHECK_FALSE(s.pop(out));
  DOUBLES_EQUAL(3.0, out, 0.0);
  UNSIGNED_LONGS_EQUAL(2, s.underruns());
  // Many wraps of the ring, one pushed ahead of the tick each time.
  double next_in = 10.0, next_out = 10.0;
  CHECK(s.push(next_in++));
  for (int tick = 0; tick < 1000; ++tick) {
    CHECK(s.push(next_in++));
    CHECK(s.pop(out));
    DOUBLES_EQUAL(next_out++, out, 0.0);
    LONGS_EQUAL(1, s.size());
  }
  UNSIGNED_LONGS_EQUAL(2, s.overflows());
  UNSIGNED_LONGS_EQUAL(2, s.underruns());
  s.clear();
  CHECK(s.empty());
  UNSIGNED_LONGS_EQUAL(0, s.overflows());
  UNSIGNED_LONGS_EQUAL(0, s.underruns());
}

// The host link and the control loop in two threads: every sample arrives once, in order.
TEST(GroundMotionBuffer, StreamedProducerConsumerThreadsKeepOrder) {
  static rths::control::StreamedGroundMotion<64> s;
  s.clear();
  constexpr int kCount = 200000;
  std::atomic<bool> producer_done{false};
  std::thread producer([&] {
    for (int i = 0; i < kCount; ++i)
      while (!s.push(static_cast<double>(i))) std::this_thread::yield();
    producer_done.store(true);
  });
  int received = 0;
  bool in_order = true;
  double out = 0.0;
  while (received < kCount) {
    if (s.pop(out)) {
      in_order = in_order && out == static_cast<double>(received);
      ++received;
    } else if (producer_done.load() && s.empty()) {
      break;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
  CHECK(in_order);
  LONGS_EQUAL(kCount, received);
  CHECK(s.empty());
}
