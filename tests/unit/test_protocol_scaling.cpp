// Scaling and saturation of the protocol's fields (rths/protocol/scaling.hpp).
#include <limits>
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
TEST_GROUP(ProtocolScaling){};

TEST(ProtocolScaling, DefaultsAndRanges) {
  const Scaling s;
  DOUBLES_EQUAL(5.0e-6, s.displacement_lsb_m, 0.0);
  DOUBLES_EQUAL(0.5, s.force_lsb_n, 0.0);
  CHECK(is_valid(s));
  LONGS_EQUAL(-32768, field_min(16));
  LONGS_EQUAL(32767, field_max(16));
  LONGS_EQUAL(-1024, field_min(11));
  LONGS_EQUAL(4095, field_max(13));
  DOUBLES_EQUAL(0.16384, -dequantize(field_min(16), s.displacement_lsb_m), 1e-15);
  DOUBLES_EQUAL(16384.0, -dequantize(field_min(16), s.force_lsb_n), 0.0);
  CHECK_FALSE(is_valid(Scaling{0.0, 0.5}));
  CHECK_FALSE(is_valid(Scaling{5e-6, -1.0}));
  CHECK_FALSE(is_valid(Scaling{std::numeric_limits<double>::quiet_NaN(), 0.5}));
}

TEST(ProtocolScaling, RoundsToNearestTiesAwayFromZero) {
  LONGS_EQUAL(3, quantize(1.4, 0.5, 16).raw);   // 2.8 -> 3
  LONGS_EQUAL(3, quantize(1.25, 0.5, 16).raw);  // 2.5 -> 3
  LONGS_EQUAL(-3, quantize(-1.25, 0.5, 16).raw);
  LONGS_EQUAL(0, quantize(-0.2, 0.5, 16).raw);
  CHECK_FALSE(quantize(1.4, 0.5, 16).clipped);
}

TEST(ProtocolScaling, SaturatesAndFlags) {
  const Quantized hi = quantize(1.0, kD, 16);
  LONGS_EQUAL(32767, hi.raw);
  CHECK(hi.clipped);
  const Quantized lo = quantize(-1.0, kD, 16);
  LONGS_EQUAL(-32768, lo.raw);
  CHECK(lo.clipped);
  // Exactly representable extremes are not clipped; half an LSB beyond rounds out of range.
  CHECK_FALSE(quantize(32767 * 0.5, 0.5, 16).clipped);
  CHECK_FALSE(quantize(-32768 * 0.5, 0.5, 16).clipped);
  CHECK(quantize(32767.5 * 0.5, 0.5, 16).clipped);
  CHECK_FALSE(quantize(32767.49 * 0.5, 0.5, 16).clipped);
  CHECK(quantize(-32768.5 * 0.5, 0.5, 16).clipped);
  const Quantized inf = quantize(-std::numeric_limits<float>::infinity(), 0.5, 13);
  LONGS_EQUAL(-4096, inf.raw);
  CHECK(inf.clipped);
  const Quantized nan = quantize(std::numeric_limits<float>::quiet_NaN(), 0.5, 16);
  LONGS_EQUAL(0, nan.raw);
  CHECK(nan.clipped);
}

TEST(ProtocolScaling, FloatOverload) {
  const Quantized q = quantize(0.0123f, kD, 16);
  LONGS_EQUAL(2460, q.raw);
  CHECK_FALSE(q.clipped);
  CHECK(quantize(1.0e9f, 0.5, 16).clipped);
}

