// The protocol's CRCs (rths/protocol/crc8.hpp, crc16.hpp) against their check values, and the data ID.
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
TEST_GROUP(ProtocolCrc){};

TEST(ProtocolCrc, Crc8SaeJ1850CheckValue) {
  // CRC-8/SAE-J1850: poly 0x1D, init 0xFF, xorout 0xFF -> "123456789" gives 0x4B.
  LONGS_EQUAL(0x4B, crc8_sae_j1850(bytes_of("123456789")));
  LONGS_EQUAL(0x4B, crc8(bytes_of("123456789"), 0xFF, 0xFF));
  // Same polynomial, init 0 and no final XOR (what E2E profile 1's chained calls net to): 0x37.
  LONGS_EQUAL(0x37, crc8(bytes_of("123456789"), 0x00, 0x00));
  LONGS_EQUAL(0x00, crc8_sae_j1850({}));  // 0xFF ^ 0xFF
}

TEST(ProtocolCrc, Crc8ChainingMatchesOneShot) {
  const auto all = bytes_of("123456789");
  const std::uint8_t reg = crc8_sae_j1850_update(crc8_sae_j1850_update(0xFF, all.first(4)), all.subspan(4));
  LONGS_EQUAL(0x4B, reg ^ 0xFF);
}

TEST(ProtocolCrc, E2eCrc8FoldsDataIdLowByteFirst) {
  const std::array<std::uint8_t, 3> payload = {0x12, 0x34, 0x56};
  const std::array<std::uint8_t, 5> joined = {0x04, 0x09, 0x12, 0x34, 0x56};  // data ID 0x0904
  LONGS_EQUAL(crc8_sae_j1850(joined), e2e_crc8(0x0904, payload));
  CHECK(e2e_crc8(0x0904, payload) != e2e_crc8(0x0905, payload));
}

TEST(ProtocolCrc, Crc16CcittFalseCheckValue) {
  LONGS_EQUAL(0x29B1, crc16_ccitt_false(bytes_of("123456789")));
  LONGS_EQUAL(0xFFFF, crc16_ccitt_false({}));
  const std::array<std::uint8_t, 4> joined = {0x07, 0x09, 0xAB, 0xCD};
  const std::array<std::uint8_t, 2> payload = {0xAB, 0xCD};
  LONGS_EQUAL(crc16_ccitt_false(joined), e2e_crc16(0x0907, payload));
}

TEST(ProtocolCrc, DataIdCarriesIdentifierAndProtocolVersion) {
  LONGS_EQUAL(0x0904, data_id(0x104));  // version 1 in bits 11..15
  LONGS_EQUAL(0x0FFF, data_id(0x7FF));
  LONGS_EQUAL(1, kProtocolVersion);
}

