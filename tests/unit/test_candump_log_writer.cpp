// The Linux candump log writer (hal/linux CandumpLogWriter) and its lock-free queue
// (hal/include/rths/hal/spsc_queue.hpp): the queue under a producer thread; the writer's file
// parsing back to exactly the frames recorded, its queue-full accounting in the file, flush, write
// errors, and record() not allocating (label `threaded`: the TSan build runs it).
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "allocation_counter.hpp"
#include "rths/hal/linux/candump_log_writer.hpp"
#include "rths/hal/spsc_queue.hpp"
#include "test_files.hpp"
#include "candump_samples.hpp"

using namespace rths::hal;
using namespace rths::test;

namespace {

std::string temp_path(const char* stem) {
  return std::string("/tmp/rths_test_") + stem + "_" + std::to_string(::getpid()) + ".log";
}

}  // namespace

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
