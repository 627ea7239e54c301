#pragma once
// Sample frames and checks for the candump -L tests: the format and parser
// (test_candump_format.cpp) and the Linux log writer (test_candump_log_writer.cpp). Include it
// last: it includes CppUTest, whose leak-detector macros redefine `new`.
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <string>

#include "rths/hal/candump_format.hpp"

#include <CppUTest/TestHarness.h>

namespace rths::test {

using namespace rths::hal;

inline constexpr std::uint64_t kT0 = 1700000000123456000ull;  // (1700000000.123456)

inline LoggedFrame classic(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, std::uint64_t ts = kT0,
                    Direction dir = Direction::rx) {
  LoggedFrame f;
  f.timestamp_ns = ts;
  f.frame.id = id;
  f.frame.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (std::uint8_t b : bytes) f.frame.data[i++] = b;
  f.direction = dir;
  return f;
}

inline LoggedFrame fd_frame(std::uint32_t id, std::uint8_t len, std::uint8_t flags = 0, std::uint64_t ts = kT0) {
  LoggedFrame f;
  f.timestamp_ns = ts;
  f.frame.id = id;
  f.frame.fd = true;
  f.frame.len = len;
  for (std::size_t i = 0; i < len; ++i) f.frame.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  f.flags = flags;
  return f;
}

inline std::string line_of(const LoggedFrame& f, const char* iface = "vcan0", bool dir = true) {
  char buf[kCandumpMaxLine + 1];
  const CandumpFormatResult r = format_candump_line(f, iface, buf, sizeof buf, dir);
  CHECK_TRUE(r.status == CandumpFormatStatus::ok);
  CHECK_EQUAL(std::strlen(buf), r.length);
  return std::string(buf, r.length);
}

inline CandumpLine parse_ok(const std::string& line) {
  CandumpLine out;
  const CandumpParseResult r = parse_candump_line(line.data(), line.size(), out);
  if (!r.ok()) FAIL((std::string("rejected '") + line + "': " + describe(r.error)).c_str());
  return out;
}

inline void check_same(const LoggedFrame& a, const LoggedFrame& b) {
  CHECK_EQUAL(a.timestamp_ns, b.timestamp_ns);
  CHECK_EQUAL(a.frame.id, b.frame.id);
  CHECK_EQUAL(a.frame.len, b.frame.len);
  CHECK_EQUAL(a.frame.fd, b.frame.fd);
  CHECK_EQUAL(a.flags, b.flags);
  CHECK_TRUE(a.direction == b.direction);
  const std::size_t payload = (a.flags & kLogRemote) ? 0 : a.frame.len;
  MEMCMP_EQUAL(a.frame.data.data(), b.frame.data.data(), payload);
}

}  // namespace rths::test
