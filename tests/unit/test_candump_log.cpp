// CAN bus logging in candump -L format (hal/include/rths/hal/candump_format.hpp, spsc_queue.hpp,
// hal/linux CandumpLogWriter): the exact text can-utils writes for classic, FD, remote and error
// frames; format -> parse round trips over every frame kind, length and edge case; each malformed
// line rejected with its own reason; the lock-free queue under a producer thread; the writer's file
// parsing back to exactly the frames recorded, its queue-full accounting in the file, flush, write
// errors, and record() not allocating.
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "allocation_counter.hpp"
#include "rths/hal/candump_format.hpp"
#include "rths/hal/linux/candump_log_writer.hpp"
#include "rths/hal/spsc_queue.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::hal;

namespace {

constexpr std::uint64_t kT0 = 1700000000123456000ull;  // (1700000000.123456)

LoggedFrame classic(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, std::uint64_t ts = kT0,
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

LoggedFrame fd_frame(std::uint32_t id, std::uint8_t len, std::uint8_t flags = 0, std::uint64_t ts = kT0) {
  LoggedFrame f;
  f.timestamp_ns = ts;
  f.frame.id = id;
  f.frame.fd = true;
  f.frame.len = len;
  for (std::size_t i = 0; i < len; ++i) f.frame.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  f.flags = flags;
  return f;
}

std::string line_of(const LoggedFrame& f, const char* iface = "vcan0", bool dir = true) {
  char buf[kCandumpMaxLine + 1];
  const CandumpFormatResult r = format_candump_line(f, iface, buf, sizeof buf, dir);
  CHECK_TRUE(r.status == CandumpFormatStatus::ok);
  CHECK_EQUAL(std::strlen(buf), r.length);
  return std::string(buf, r.length);
}

CandumpLine parse_ok(const std::string& line) {
  CandumpLine out;
  const CandumpParseResult r = parse_candump_line(line.data(), line.size(), out);
  if (!r.ok()) FAIL((std::string("rejected '") + line + "': " + describe(r.error)).c_str());
  return out;
}

void check_same(const LoggedFrame& a, const LoggedFrame& b) {
  CHECK_EQUAL(a.timestamp_ns, b.timestamp_ns);
  CHECK_EQUAL(a.frame.id, b.frame.id);
  CHECK_EQUAL(a.frame.len, b.frame.len);
  CHECK_EQUAL(a.frame.fd, b.frame.fd);
  CHECK_EQUAL(a.flags, b.flags);
  CHECK_TRUE(a.direction == b.direction);
  const std::size_t payload = (a.flags & kLogRemote) ? 0 : a.frame.len;
  MEMCMP_EQUAL(a.frame.data.data(), b.frame.data.data(), payload);
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string s;
  while (std::getline(in, s)) lines.push_back(s);
  return lines;
}

std::string temp_path(const char* stem) {
  return std::string("/tmp/rths_test_") + stem + "_" + std::to_string(::getpid()) + ".log";
}

}  // namespace

TEST_GROUP(CandumpFormat){};

TEST(CandumpFormat, ClassicFrameIsTheCandumpLine) {
  const LoggedFrame f = classic(0x123, {0xDE, 0xAD, 0xBE, 0xEF});
  STRCMP_EQUAL("(1700000000.123456) vcan0 123#DEADBEEF R\n", line_of(f).c_str());
  STRCMP_EQUAL("(1700000000.123456) vcan0 123#DEADBEEF\n", line_of(f, "vcan0", false).c_str());
  LoggedFrame t = f;
  t.direction = Direction::tx;
  STRCMP_EQUAL("(1700000000.123456) can1 123#DEADBEEF T\n", line_of(t, "can1").c_str());
}

TEST(CandumpFormat, TimestampIsZeroPaddedSecondsAndTruncatedMicroseconds) {
  STRCMP_EQUAL("(0000000005.000007) vcan0 7FF# R\n", line_of(classic(0x7FF, {}, 5000007000ull)).c_str());
  // 1.0000019 s: the sub-microsecond part is cut, as the kernel's timeval conversion does.
  STRCMP_EQUAL("(0000000001.000001) vcan0 000#00 R\n", line_of(classic(0x000, {0}, 1000001900ull)).c_str());
  STRCMP_EQUAL("(0000000000.000000) vcan0 001# R\n", line_of(classic(0x001, {}, 0)).c_str());
}

TEST(CandumpFormat, FrameKindsAsCanUtilsWritesThem) {
  char buf[kCandumpMaxLine + 1];
  auto frame_text = [&](const LoggedFrame& f) {
    const CandumpFormatResult r = format_candump_frame(f, buf, sizeof buf);
    CHECK_TRUE(r.status == CandumpFormatStatus::ok);
    return std::string(buf, r.length);
  };
  // CAN FD: "##", flags nibble with FDF (4) set as Linux >= 6.2 / current can-utils do.
  LoggedFrame f = fd_frame(0x123, 4, kLogBrs);
  f.frame.data = {0xDE, 0xAD, 0xBE, 0xEF};
  STRCMP_EQUAL("123##5DEADBEEF", frame_text(f).c_str());
  f.flags = 0;
  STRCMP_EQUAL("123##4DEADBEEF", frame_text(f).c_str());
  f.flags = kLogEsi;
  STRCMP_EQUAL("123##6DEADBEEF", frame_text(f).c_str());
  f.flags = kLogBrs | kLogEsi;
  STRCMP_EQUAL("123##7DEADBEEF", frame_text(f).c_str());
  STRCMP_EQUAL("123##4", frame_text(fd_frame(0x123, 0)).c_str());  // empty FD payload

  LoggedFrame r = classic(0x123, {});
  r.flags = kLogRemote;
  STRCMP_EQUAL("123#R", frame_text(r).c_str());
  r.frame.len = 3;
  STRCMP_EQUAL("123#R3", frame_text(r).c_str());
  r.frame.len = 8;
  STRCMP_EQUAL("123#R8", frame_text(r).c_str());

  LoggedFrame e = classic(0x1F334455, {0x11});
  e.flags = kLogExtended;
  STRCMP_EQUAL("1F334455#11", frame_text(e).c_str());
  e.frame.id = kMaxExtendedId;
  e.frame.len = 0;
  STRCMP_EQUAL("1FFFFFFF#", frame_text(e).c_str());
  e.frame.id = 0x5;
  STRCMP_EQUAL("00000005#", frame_text(e).c_str());  // always 8 digits for 29-bit identifiers
  e.flags |= kLogRemote;
  STRCMP_EQUAL("00000005#R", frame_text(e).c_str());

  // Error frame: CAN_ERR_FLAG | class (CAN_ERR_CRTL), data[1] = CAN_ERR_CRTL_RX_WARNING.
  LoggedFrame err = classic(0x004, {0x00, 0x04, 0, 0, 0, 0, 0, 0});
  err.flags = kLogError;
  STRCMP_EQUAL("20000004#0004000000000000", frame_text(err).c_str());
  err.frame.id = 0x40;  // CAN_ERR_BUSOFF
  err.frame.data = {};
  STRCMP_EQUAL("20000040#0000000000000000", frame_text(err).c_str());

  STRCMP_EQUAL("7FF#0102030405060708", frame_text(classic(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8})).c_str());
  const std::string fd64 = frame_text(fd_frame(0x7FF, 64, kLogBrs));
  CHECK_EQUAL(3u + 3u + 128u, fd64.size());
  STRCMP_EQUAL("7FF##5A0A1A2", fd64.substr(0, 12).c_str());
  STRCMP_EQUAL("DEDF", fd64.substr(fd64.size() - 4).c_str());
}

TEST(CandumpFormat, InvalidFramesAndNamesAreRefused) {
  char buf[kCandumpMaxLine + 1];
  auto status = [&](const LoggedFrame& f, const char* iface = "vcan0") {
    return format_candump_line(f, iface, buf, sizeof buf).status;
  };
  CHECK_TRUE(status(classic(0x800, {})) == CandumpFormatStatus::invalid_frame);  // 12-bit id, no EFF flag
  LoggedFrame f = classic(0x123, {});
  f.frame.len = 9;
  CHECK_TRUE(status(f) == CandumpFormatStatus::invalid_frame);
  CHECK_TRUE(status(fd_frame(0x123, 13)) == CandumpFormatStatus::invalid_frame);
  LoggedFrame rfd = fd_frame(0x123, 8);
  rfd.flags = kLogRemote;
  CHECK_TRUE(status(rfd) == CandumpFormatStatus::invalid_frame);  // no remote frames in CAN FD
  LoggedFrame brs = classic(0x123, {1});
  brs.flags = kLogBrs;
  CHECK_TRUE(status(brs) == CandumpFormatStatus::invalid_frame);  // BRS on a classic frame
  LoggedFrame ee = classic(0x4, {});
  ee.flags = kLogError | kLogExtended;
  CHECK_TRUE(status(ee) == CandumpFormatStatus::invalid_frame);
  LoggedFrame ext = classic(0x20000000, {});
  ext.flags = kLogExtended;
  CHECK_TRUE(status(ext) == CandumpFormatStatus::invalid_frame);  // beyond 29 bits
  STRCMP_EQUAL("", buf);  // nothing half-written

  CHECK_TRUE(status(classic(0x1, {}), "") == CandumpFormatStatus::invalid_interface);
  CHECK_TRUE(status(classic(0x1, {}), "can 0") == CandumpFormatStatus::invalid_interface);
  CHECK_TRUE(status(classic(0x1, {}), "sixteen_chars_xx") == CandumpFormatStatus::invalid_interface);
  CHECK_TRUE(status(classic(0x1, {}), "fifteen_chars_x") == CandumpFormatStatus::ok);

  char tiny[10];
  const CandumpFormatResult r = format_candump_line(classic(0x1, {1, 2}), "vcan0", tiny, sizeof tiny);
  CHECK_TRUE(r.status == CandumpFormatStatus::buffer_too_small);
  CHECK_EQUAL(0u, r.length);
  STRCMP_EQUAL("", tiny);
}

TEST(CandumpFormat, RoundTripsEveryKindAndLength) {
  std::vector<LoggedFrame> frames;
  std::uint64_t ts = kT0;
  auto next_ts = [&] { return ts += 1001000; };  // microsecond multiples survive the format exactly
  for (std::uint8_t len = 0; len <= 8; ++len) {
    LoggedFrame f = classic(0x100u + len, {}, next_ts(), len % 2 ? Direction::tx : Direction::rx);
    f.frame.len = len;
    for (std::size_t i = 0; i < len; ++i) f.frame.data[i] = static_cast<std::uint8_t>(0xF0 ^ (i * 37));
    frames.push_back(f);
    LoggedFrame r = classic(0x200u + len, {}, next_ts());
    r.flags = kLogRemote;
    r.frame.len = len;
    frames.push_back(r);
  }
  for (std::uint8_t len : {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64}) {
    for (std::uint8_t flags : {std::uint8_t{0}, kLogBrs, kLogEsi, static_cast<std::uint8_t>(kLogBrs | kLogEsi)}) {
      frames.push_back(fd_frame(0x300u + len, len, flags, next_ts()));
    }
    LoggedFrame x = fd_frame(0x1ABCDEF0u + len, len, kLogBrs, next_ts());
    x.flags |= kLogExtended;
    frames.push_back(x);
  }
  LoggedFrame maxstd = classic(kMaxStandardId, {0xFF}, next_ts());
  LoggedFrame minstd = classic(0, {}, next_ts());
  LoggedFrame maxext = classic(kMaxExtendedId, {1, 2, 3}, next_ts(), Direction::tx);
  maxext.flags = kLogExtended;
  LoggedFrame extrtr = classic(0x12345, {}, next_ts());
  extrtr.flags = kLogExtended | kLogRemote;
  extrtr.frame.len = 5;
  LoggedFrame err = classic(0x0040 | 0x0004 | 0x0200, {0, 0x20, 0, 0, 0, 0, 0x80, 0x10}, next_ts());
  err.flags = kLogError;
  LoggedFrame errmax = classic(kMaxErrorClass, {}, next_ts());
  errmax.flags = kLogError;
  LoggedFrame late = classic(0x5, {1}, 18446744073709000000ull);  // the last representable microsecond
  frames.insert(frames.end(), {maxstd, minstd, maxext, extrtr, err, errmax, late});

  for (const LoggedFrame& f : frames) {
    for (const char* iface : {"vcan0", "can1", "fifteen_chars_x"}) {
      const std::string text = line_of(f, iface);
      const CandumpLine p = parse_ok(text);
      CHECK_TRUE(p.kind == CandumpLineKind::frame);
      CHECK_TRUE(p.has_direction);
      STRCMP_EQUAL(iface, p.interface_name.data());
      check_same(f, p.frame);
      // And the line re-formats to the same text.
      STRCMP_EQUAL(text.c_str(), line_of(p.frame, iface).c_str());
    }
  }
  CHECK_EQUAL(9u * 2 + 11u * 5 + 7u, frames.size());
}

TEST(CandumpFormat, ReadsWhatCanUtilsAlsoAccepts) {
  // Lower-case hex, '.' separators (cansend syntax), several spaces (candump aligning names),
  // no direction, CRLF, 9-digit fraction, an old FD nibble without FDF, raw DLC suffixes.
  CandumpLine p = parse_ok("(1700000000.123456)   can0 1ab#de.ad.be.ef\r\n");
  CHECK_EQUAL(0x1ABu, p.frame.frame.id);
  CHECK_EQUAL(4u, p.frame.frame.len);
  CHECK_EQUAL(0xEFu, p.frame.frame.data[3]);
  CHECK_FALSE(p.has_direction);
  CHECK_TRUE(p.frame.direction == Direction::rx);
  STRCMP_EQUAL("can0", p.interface_name.data());

  p = parse_ok("(1700000000.123456789) vcan0 123#11 T");
  CHECK_EQUAL(1700000000123456789ull, p.frame.timestamp_ns);
  CHECK_TRUE(p.frame.direction == Direction::tx);

  p = parse_ok("(1700000000.000001) vcan0 123##1.11.22");
  CHECK_TRUE(p.frame.frame.fd);
  CHECK_EQUAL(kLogBrs, p.frame.flags & (kLogBrs | kLogEsi));
  CHECK_EQUAL(2u, p.frame.frame.len);

  p = parse_ok("(1700000000.000001) vcan0 123#1122334455667788_C");
  CHECK_EQUAL(8u, p.frame.frame.len);
  p = parse_ok("(1700000000.000001) vcan0 123#r8_9");
  CHECK_EQUAL(kLogRemote, p.frame.flags);
  CHECK_EQUAL(8u, p.frame.frame.len);
  p = parse_ok("(1700000000.000001) vcan0 123#R0\n");
  CHECK_EQUAL(0u, p.frame.frame.len);
}

TEST(CandumpFormat, CommentsBlanksAndDropLines) {
  CHECK_TRUE(parse_ok("").kind == CandumpLineKind::blank);
  CHECK_TRUE(parse_ok("\n").kind == CandumpLineKind::blank);
  CHECK_TRUE(parse_ok("  \t\r\n").kind == CandumpLineKind::blank);
  CandumpLine c = parse_ok("# rths candump log: interface vcan0\n");
  CHECK_TRUE(c.kind == CandumpLineKind::comment);
  CHECK_TRUE(c.drop_kind == CandumpDropKind::none);
  CHECK_TRUE(parse_ok(" (1700000000.123456) vcan0 123#11").kind == CandumpLineKind::comment);  // as canplayer

  char buf[160];
  CandumpFormatResult r = format_queue_drop_comment(12, 40, buf, sizeof buf);
  CHECK_TRUE(r.status == CandumpFormatStatus::ok);
  STRCMP_EQUAL("# rths: log queue full: 12 CAN frames not logged here (total 40)\n", buf);
  c = parse_ok(buf);
  CHECK_TRUE(c.kind == CandumpLineKind::comment);
  CHECK_TRUE(c.drop_kind == CandumpDropKind::log_queue);
  CHECK_EQUAL(12u, c.dropped);
  CHECK_EQUAL(40u, c.dropped_total);

  r = format_socket_drop_comment(1, 7, "vcan0", buf, sizeof buf);
  STRCMP_EQUAL("DROPCOUNT: dropped 1 CAN frame on 'vcan0' socket (total drops 7)\n", buf);
  c = parse_ok(buf);
  CHECK_TRUE(c.drop_kind == CandumpDropKind::socket);
  CHECK_EQUAL(1u, c.dropped);
  CHECK_EQUAL(7u, c.dropped_total);
  c = parse_ok("DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 9)");  // candump's own line
  CHECK_TRUE(c.drop_kind == CandumpDropKind::socket);
  CHECK_EQUAL(3u, c.dropped);
  CHECK_EQUAL(9u, c.dropped_total);
}

TEST(CandumpFormat, MalformedLinesAreRejectedWithTheirReason) {
  struct Case {
    std::string line;
    CandumpParseError error;
    std::size_t column;
  };
  const std::string ts = "(1700000000.123456) vcan0 ";  // 26 characters
  const std::size_t f = ts.size();
  std::string fd65 = ts + "123##4";
  for (int i = 0; i < 65; ++i) fd65 += "AB";
  const std::vector<Case> cases = {
      {"(.123456) vcan0 123#11", CandumpParseError::bad_timestamp_seconds, 1},
      {"(12345678901234567890.123456) vcan0 123#11", CandumpParseError::bad_timestamp_seconds, 20},
      {"(1700000000123456) vcan0 123#11", CandumpParseError::bad_timestamp_fraction, 17},
      {"(1700000000.12345) vcan0 123#11", CandumpParseError::bad_timestamp_fraction, 12},
      {"(1700000000.1234567) vcan0 123#11", CandumpParseError::bad_timestamp_fraction, 12},
      {"(1700000000.123456 vcan0 123#11", CandumpParseError::missing_timestamp_end, 18},
      {"(18446744074.000000) vcan0 123#11", CandumpParseError::timestamp_out_of_range, 1},
      {"(1700000000.123456)vcan0 123#11", CandumpParseError::missing_interface, 19},
      {"(1700000000.123456) ", CandumpParseError::missing_interface, 20},
      {"(1700000000.123456) sixteen_chars_xx 123#11", CandumpParseError::interface_too_long, 20},
      {"(1700000000.123456) vcan0", CandumpParseError::missing_frame, 25},
      {"(1700000000.123456) vc\nan0 123#11", CandumpParseError::bad_interface_character, 22},
      {ts + "123", CandumpParseError::missing_id_delimiter, f},
      {ts + "12#11", CandumpParseError::bad_identifier_length, f},
      {ts + "1234#11", CandumpParseError::bad_identifier_length, f},
      {ts + "12345#11", CandumpParseError::can_xl_unsupported, f},
      {ts + "12G#11", CandumpParseError::bad_identifier_digit, f + 2},
      {ts + "800#11", CandumpParseError::standard_id_out_of_range, f},
      {ts + "40000000#11", CandumpParseError::extended_id_out_of_range, f},
      {ts + "80000123#11", CandumpParseError::extended_id_out_of_range, f},
      {ts + "123##", CandumpParseError::bad_fd_flags, f + 5},
      {ts + "123##8", CandumpParseError::bad_fd_flags, f + 5},
      {ts + "123##X11", CandumpParseError::bad_fd_flags, f + 5},
      {ts + "20000004##4", CandumpParseError::error_frame_not_classic, f + 9},
      {ts + "20000004#R", CandumpParseError::error_frame_not_classic, f + 9},
      {ts + "123#R9", CandumpParseError::bad_remote_length, f + 5},
      {ts + "123#R12", CandumpParseError::bad_remote_length, f + 6},
      {ts + "123#R3_9", CandumpParseError::bad_remote_length, f + 6},
      {ts + "123#1G", CandumpParseError::bad_payload_digit, f + 5},
      {ts + "123#G1", CandumpParseError::bad_payload_digit, f + 4},
      {ts + "123#112", CandumpParseError::odd_payload_digits, f + 6},
      {ts + "123#1.22", CandumpParseError::odd_payload_digits, f + 4},
      {ts + "123#.11", CandumpParseError::bad_payload_digit, f + 4},
      {ts + "123#11..22", CandumpParseError::bad_payload_digit, f + 6},
      {ts + "123#11.", CandumpParseError::bad_payload_digit, f + 6},
      {ts + "123#112233445566778899", CandumpParseError::classic_payload_too_long, f + 20},
      {fd65, CandumpParseError::fd_payload_too_long, f + 6 + 128},
      {ts + "123##4112233445566778899", CandumpParseError::invalid_fd_length, f + 24},
      {ts + "123#11_9", CandumpParseError::bad_raw_dlc, f + 6},
      {ts + "123#1122334455667788_5", CandumpParseError::bad_raw_dlc, f + 21},
      {ts + "123#1122334455667788_9A", CandumpParseError::bad_raw_dlc, f + 20},
      {ts + "123#11 X", CandumpParseError::bad_direction, f + 7},
      {ts + "123#11 RX", CandumpParseError::bad_direction, f + 7},
      {ts + "123#11 R extra", CandumpParseError::trailing_text, f + 9},
      {ts + "123#11" + std::string(1, '\0'), CandumpParseError::nul_character, f + 6},
      {ts + "123#11 R" + std::string(600, ' '), CandumpParseError::line_too_long, kCandumpMaxParsedLine},
  };
  for (const Case& c : cases) {
    CandumpLine out;
    const CandumpParseResult r = parse_candump_line(c.line.data(), c.line.size(), out);
    const std::string msg = "line '" + c.line + "': got \"" + describe(r.error) + "\" at column " +
                            std::to_string(r.column) + ", expected \"" + describe(c.error) + "\" at column " +
                            std::to_string(c.column);
    CHECK_TEXT(r.error == c.error, msg.c_str());
    CHECK_TEXT(r.column == c.column, msg.c_str());
    CHECK_FALSE(r.ok());
  }
  // Every reason has its own sentence.
  std::vector<std::string> seen;
  for (int e = 1; e <= static_cast<int>(CandumpParseError::nul_character); ++e) {
    const std::string text = describe(static_cast<CandumpParseError>(e));
    CHECK_TRUE(text != "unknown error" && !text.empty());
    for (const std::string& s : seen) CHECK_TRUE(s != text);
    seen.push_back(text);
  }
}

TEST_GROUP(CandumpLogWriter) {
  std::string path;
  void teardown() override {
    if (!path.empty()) std::remove(path.c_str());
  }
};

TEST(CandumpLogWriter, QueueLosesNothingBetweenAProducerThreadAndAConsumer) {
  static StaticSpscQueue<std::uint64_t, 1024> queue;  // static: 8 KiB off the stack
  constexpr std::uint64_t kCount = 1000000;
  std::atomic<std::uint64_t> full_retries{0};
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount; ++i) {
      while (!queue.try_push(i)) {
        full_retries.fetch_add(1, std::memory_order_relaxed);
        std::this_thread::yield();
      }
    }
  });
  std::uint64_t expected = 0, v = 0;
  bool in_order = true;
  while (expected < kCount) {
    if (queue.try_pop(v)) {
      in_order = in_order && v == expected;
      ++expected;
    }
  }
  producer.join();
  CHECK_TRUE(in_order);
  CHECK_EQUAL(kCount, expected);
  CHECK_TRUE(queue.empty());
  CHECK_FALSE(queue.try_pop(v));
}

TEST(CandumpLogWriter, QueueCountsOverflowExactly) {
  StaticSpscQueue<int, 64> queue;
  int refused = 0;
  for (int i = 0; i < 100; ++i) {
    if (!queue.try_push(i)) ++refused;
  }
  CHECK_EQUAL(36, refused);
  CHECK_EQUAL(64u, queue.size());
  int v = -1;
  for (int i = 0; i < 64; ++i) {
    CHECK_TRUE(queue.try_pop(v));
    CHECK_EQUAL(i, v);  // the first 64 are kept, the overflow refused, nothing overwritten
  }
  CHECK_FALSE(queue.try_pop(v));
  CHECK_TRUE(queue.try_push(7));  // usable again

  // Concurrently: a producer that never retries; every item is either popped (in order) or refused.
  static StaticSpscQueue<std::uint32_t, 16> small;
  constexpr std::uint32_t kCount = 200000;
  std::atomic<std::uint32_t> refused_concurrent{0};
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint32_t i = 0; i < kCount; ++i) {
      if (!small.try_push(i)) refused_concurrent.fetch_add(1, std::memory_order_relaxed);
    }
    done.store(true, std::memory_order_release);
  });
  std::uint32_t popped = 0, last = 0, got = 0;
  bool increasing = true, first = true;
  for (;;) {
    if (small.try_pop(got)) {
      increasing = increasing && (first || got > last);
      first = false;
      last = got;
      ++popped;
    } else if (done.load(std::memory_order_acquire) && small.empty()) {
      break;
    }
  }
  producer.join();
  CHECK_TRUE(increasing);
  CHECK_EQUAL(kCount, popped + refused_concurrent.load());
}

TEST(CandumpLogWriter, FileParsesBackToExactlyTheFramesRecorded) {
  path = temp_path("writer_roundtrip");
  std::vector<LoggedFrame> recorded;
  {
    CandumpLogWriter writer;
    CandumpLogWriterOptions opt;
    opt.queue_capacity = 4096;
    opt.header_comment = true;
    CHECK_TRUE(writer.open(path.c_str(), "vcan0", opt) == LogOpenStatus::ok);
    std::uint64_t ts = kT0;
    for (int i = 0; i < 3000; ++i) {
      ts += 488000;  // 2048 Hz, microsecond multiples
      LoggedFrame f;
      switch (i % 6) {
        case 0: f = classic(0x101, {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8)}, ts, Direction::tx); break;
        case 1: f = fd_frame(0x181, 64, kLogBrs, ts); break;
        case 2: f = fd_frame(0x182, 12, 0, ts); f.direction = Direction::tx; break;
        case 3: f = classic(0x1FFFFF00u + static_cast<std::uint32_t>(i % 200), {1}, ts); f.flags = kLogExtended; break;
        case 4: f = classic(0x700, {}, ts); f.flags = kLogRemote; f.frame.len = 2; break;
        default: f = classic(0x004, {0, 0x10, 0, 0, 0, 0, 0, 0x80}, ts); f.flags = kLogError; break;
      }
      f.frame.data[0] = static_cast<std::uint8_t>(i);
      if (f.flags & kLogRemote) f.frame.data = {};
      if (f.frame.len == 0 && !(f.flags & kLogRemote)) f.frame.data = {};
      CHECK_TRUE(writer.record(f) == LogStatus::ok);
      recorded.push_back(f);
    }
    CHECK_TRUE(writer.flush() == LogFlushStatus::ok);
    CHECK_EQUAL(3000u, writer.written());
  }  // the destructor drains and closes

  const std::vector<std::string> lines = read_lines(path);
  CHECK_TRUE(!lines.empty());
  const CandumpLine header = parse_ok(lines.front());
  CHECK_TRUE(header.kind == CandumpLineKind::comment);
  STRCMP_CONTAINS("interface vcan0", lines.front().c_str());
  std::vector<CandumpLine> parsed;
  for (const std::string& l : lines) {
    const CandumpLine p = parse_ok(l);
    if (p.kind == CandumpLineKind::frame) parsed.push_back(p);
    CHECK_TRUE(p.drop_kind == CandumpDropKind::none);
  }
  CHECK_EQUAL(recorded.size(), parsed.size());
  for (std::size_t i = 0; i < recorded.size() && i < parsed.size(); ++i) {
    STRCMP_EQUAL("vcan0", parsed[i].interface_name.data());
    check_same(recorded[i], parsed[i].frame);
  }
  CHECK_EQUAL(lines.size(), parsed.size() + 1);  // the header and the frames, nothing else
}

TEST(CandumpLogWriter, FullQueueIsCountedAndTheCountWrittenWhereFramesAreMissing) {
  path = temp_path("writer_full");
  constexpr int kFrames = 2000;
  std::uint64_t dropped = 0, recorded = 0;
  int refused = 0;
  {
    CandumpLogWriter writer;
    CandumpLogWriterOptions opt;
    opt.queue_capacity = 4;
    opt.poll_interval_us = 20000;  // a slow writer: the queue overflows for sure
    CHECK_TRUE(writer.open(path.c_str(), "can0", opt) == LogOpenStatus::ok);
    for (int i = 0; i < kFrames; ++i) {
      const LogStatus s = writer.record(classic(0x123, {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8)},
                                                kT0 + static_cast<std::uint64_t>(i) * 1000u));
      if (s == LogStatus::queue_full) ++refused;
      else CHECK_TRUE(s == LogStatus::ok);
      if (i % 100 == 0) std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
    // The last frames are dropped too, so the final count appears only with flush / close.
    for (int i = 0; i < 50; ++i) {
      if (writer.record(classic(0x124, {})) == LogStatus::queue_full) ++refused;
    }
    writer.close();
    dropped = writer.dropped();
    recorded = writer.recorded();
    CHECK_EQUAL(recorded, writer.written());
  }
  CHECK_EQUAL(static_cast<std::uint64_t>(refused), dropped);
  CHECK_TRUE(dropped > 0);
  CHECK_EQUAL(static_cast<std::uint64_t>(kFrames + 50), dropped + recorded);

  // Walk the file: the frames' sequence numbers have gaps exactly where a drop comment says so.
  int expected_next = 0;  // sequence number of the next 0x123 frame if none was dropped
  std::uint64_t pending = 0, comment_sum = 0, last_total = 0, frames = 0;
  for (const std::string& l : read_lines(path)) {
    const CandumpLine p = parse_ok(l);
    if (p.drop_kind == CandumpDropKind::log_queue) {
      pending += p.dropped;
      comment_sum += p.dropped;
      CHECK_EQUAL(comment_sum, p.dropped_total);
      last_total = p.dropped_total;
      continue;
    }
    if (p.kind != CandumpLineKind::frame) continue;
    ++frames;
    if (p.frame.frame.id == 0x123) {
      const int seq = p.frame.frame.data[0] | (p.frame.frame.data[1] << 8);
      CHECK_EQUAL(static_cast<std::uint64_t>(seq - expected_next), pending);
      pending = 0;
      expected_next = seq + 1;
    } else {
      pending = 0;  // 0x124 frames carry no sequence; the comment before each is consumed here
    }
  }
  CHECK_EQUAL(recorded, frames);
  CHECK_EQUAL(dropped, comment_sum);
  CHECK_EQUAL(dropped, last_total);
}

TEST(CandumpLogWriter, FlushMakesEverythingRecordedVisible) {
  path = temp_path("writer_flush");
  CandumpLogWriter writer;
  CandumpLogWriterOptions opt;
  opt.poll_interval_us = 1000000;  // idle writer: only flush() gets the lines out quickly
  opt.header_comment = false;
  CHECK_TRUE(writer.open(path.c_str(), "vcan0", opt) == LogOpenStatus::ok);
  for (int round = 1; round <= 3; ++round) {
    for (int i = 0; i < 10; ++i) CHECK_TRUE(writer.record(classic(0x10, {static_cast<std::uint8_t>(i)})) == LogStatus::ok);
    CHECK_TRUE(writer.flush(10000) == LogFlushStatus::ok);
    CHECK_EQUAL(static_cast<std::size_t>(10 * round), read_lines(path).size());
  }
  CHECK_TRUE(writer.note_receive_dropped(3, 3) == LogStatus::ok);
  CHECK_TRUE(writer.flush() == LogFlushStatus::ok);
  const std::vector<std::string> lines = read_lines(path);
  STRCMP_EQUAL("DROPCOUNT: dropped 3 CAN frames on 'vcan0' socket (total drops 3)", lines.back().c_str());
  CHECK_TRUE(parse_ok(lines.back()).drop_kind == CandumpDropKind::socket);
  writer.close();
  CHECK_TRUE(writer.flush() == LogFlushStatus::closed);
  CHECK_TRUE(writer.record(classic(0x10, {})) == LogStatus::closed);
  CHECK_EQUAL(1u, writer.rejected());
}

TEST(CandumpLogWriter, ReceiveDropsAreWrittenEvenWhenTheQueueIsFull) {
  path = temp_path("writer_socket_drops");
  {
    CandumpLogWriter writer;
    CandumpLogWriterOptions opt;
    opt.queue_capacity = 1;
    opt.poll_interval_us = 50000;
    CHECK_TRUE(writer.open(path.c_str(), "vcan0", opt) == LogOpenStatus::ok);
    writer.record(classic(0x10, {1}));
    const LogStatus a = writer.note_receive_dropped(2, 2);  // queued, or kept pending: never lost
    const LogStatus b = writer.note_receive_dropped(3, 5);
    CHECK_TRUE(a == LogStatus::ok || a == LogStatus::queue_full);
    CHECK_TRUE(b == LogStatus::ok || b == LogStatus::queue_full);
  }
  std::uint64_t sum = 0, last_total = 0;
  int lines = 0;
  for (const std::string& l : read_lines(path)) {
    const CandumpLine p = parse_ok(l);
    if (p.drop_kind != CandumpDropKind::socket) continue;
    ++lines;
    sum += p.dropped;
    last_total = p.dropped_total;
  }
  CHECK_TRUE(lines >= 1 && lines <= 2);
  CHECK_EQUAL(5u, sum);
  CHECK_EQUAL(5u, last_total);
}

TEST(CandumpLogWriter, WriteErrorsAreReportedNotSilent) {
  // /dev/full accepts open() and fails every write with ENOSPC.
  {
    CandumpLogWriter writer;
    CandumpLogWriterOptions with_header;
    with_header.header_comment = true;
    CHECK_TRUE(writer.open("/dev/full", "vcan0", with_header) == LogOpenStatus::file_error);  // the header write fails
    STRCMP_CONTAINS("/dev/full", writer.last_error());
    STRCMP_CONTAINS(std::strerror(ENOSPC), writer.last_error());
    CHECK_FALSE(writer.is_open());
  }
  CandumpLogWriter writer;
  CHECK_TRUE(writer.open("/dev/full", "vcan0") == LogOpenStatus::ok);  // no header by default
  for (int i = 0; i < 5; ++i) CHECK_TRUE(writer.record(classic(0x10, {1})) == LogStatus::ok);
  CHECK_TRUE(writer.flush() == LogFlushStatus::failed);
  CHECK_TRUE(writer.failed());
  STRCMP_CONTAINS("/dev/full", writer.last_error());
  STRCMP_CONTAINS(std::strerror(ENOSPC), writer.last_error());
  CHECK_EQUAL(5u, writer.frames_lost());
  CHECK_EQUAL(0u, writer.written());
  CHECK_TRUE(writer.record(classic(0x10, {1})) == LogStatus::failed);
  CHECK_EQUAL(1u, writer.rejected());

  CandumpLogWriter bad;
  CHECK_TRUE(bad.open("/nonexistent_dir/x.log", "vcan0") == LogOpenStatus::file_error);
  STRCMP_CONTAINS("/nonexistent_dir/x.log", bad.last_error());
  CHECK_TRUE(bad.open("/tmp/x.log", "two words") == LogOpenStatus::invalid_interface);
  CandumpLogWriterOptions zero;
  zero.queue_capacity = 0;
  CHECK_TRUE(bad.open("/tmp/x.log", "vcan0", zero) == LogOpenStatus::invalid_options);
}

TEST(CandumpLogWriter, RecordDoesNotAllocate) {
  path = temp_path("writer_alloc");
  CandumpLogWriter writer;
  CHECK_TRUE(writer.open(path.c_str(), "vcan0") == LogOpenStatus::ok);
  const LoggedFrame f = fd_frame(0x181, 64, kLogBrs);
  rths::test::start_counting_allocations();
  int ok = 0;
  for (int i = 0; i < 5000; ++i) ok += writer.record(f) == LogStatus::ok ? 1 : 0;
  // The writer thread formats and writes meanwhile; it must not allocate either.
  const LogFlushStatus flushed = writer.flush();
  const std::size_t allocations = rths::test::stop_counting_allocations();
  CHECK_EQUAL(0u, allocations);
  CHECK_EQUAL(5000, ok);
  CHECK_TRUE(flushed == LogFlushStatus::ok);
  CHECK_EQUAL(5000u, writer.written());
}
