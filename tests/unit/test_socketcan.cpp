// The Linux SocketCAN backend (hal/linux SocketCanPort, CanErrorState).
//
// CanErrorFrames: the decoding of SocketCAN error frames into counters and the bus state (pure; runs
// everywhere).
// SocketCan: needs a real CAN interface, named by RTHS_TEST_CAN_IFACE (default vcan0), up, with
// MTU 72 for the CAN FD tests:
//     ip link add dev vcan0 type vcan && ip link set vcan0 mtu 72 up
// Every test of the group fails with that instruction when the interface is missing. ctest does
// not register this group with the unit tests (tests/CMakeLists.txt RTHS_HIL_TEST_GROUPS); it runs
// under the hil label, in the VM: rths_hal_tests -sg SocketCan.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "rths/hal/candump_format.hpp"
#include "rths/hal/linux/can_error_state.hpp"
#include "rths/hal/linux/candump_log_writer.hpp"
#include "rths/hal/linux/linux_monotonic_clock.hpp"
#include "rths/hal/linux/socketcan_port.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::hal;

TEST_GROUP(CanErrorFrames){};

TEST(CanErrorFrames, BusOffIsReportedUntilTheControllerRestarts) {
  CanErrorState s;
  const std::uint8_t none[8] = {};
  CHECK_TRUE(s.state() == BusState::error_active);
  CHECK_TRUE(s.apply(CAN_ERR_BUSOFF, none, 8));
  CHECK_TRUE(s.state() == BusState::bus_off);
  CHECK_EQUAL(1u, s.counters().bus_off_events);
  CHECK_FALSE(s.apply(CAN_ERR_BUSOFF, none, 8));  // still bus-off: not a new event
  CHECK_EQUAL(1u, s.counters().bus_off_events);
  CHECK_TRUE(s.apply(CAN_ERR_RESTARTED, none, 8));
  CHECK_TRUE(s.state() == BusState::error_active);
  CHECK_EQUAL(1u, s.counters().restarts);
  CHECK_TRUE(s.apply(CAN_ERR_BUSOFF | CAN_ERR_RESTARTED, none, 8));  // bus-off dominates
  CHECK_TRUE(s.state() == BusState::bus_off);
  CHECK_EQUAL(2u, s.counters().bus_off_events);
  CHECK_EQUAL(4u, s.counters().error_frames);
}

TEST(CanErrorFrames, ControllerReportsMoveThroughWarningAndPassive) {
  CanErrorState s;
  std::uint8_t d[8] = {};
  d[1] = CAN_ERR_CRTL_TX_WARNING;
  CHECK_TRUE(s.apply(CAN_ERR_CRTL, d, 8));
  CHECK_TRUE(s.state() == BusState::error_warning);
  d[1] = CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_RX_WARNING;
  CHECK_TRUE(s.apply(CAN_ERR_CRTL, d, 8));
  CHECK_TRUE(s.state() == BusState::error_passive);
  d[1] = CAN_ERR_CRTL_RX_OVERFLOW;  // an overflow alone says nothing about the state
  CHECK_FALSE(s.apply(CAN_ERR_CRTL, d, 8));
  CHECK_TRUE(s.state() == BusState::error_passive);
  d[1] = CAN_ERR_CRTL_ACTIVE;
  CHECK_TRUE(s.apply(CAN_ERR_CRTL, d, 8));
  CHECK_TRUE(s.state() == BusState::error_active);
  const CanErrorCounters& c = s.counters();
  CHECK_EQUAL(1u, c.warning_events);
  CHECK_EQUAL(1u, c.passive_events);
  CHECK_EQUAL(4u, c.controller_problems);
  CHECK_EQUAL(1u, c.controller_rx_overflows);
  CHECK_EQUAL(0u, c.controller_tx_overflows);
}

TEST(CanErrorFrames, ClassesAndErrorCountersAreCounted) {
  CanErrorState s;
  std::uint8_t d[8] = {};
  d[6] = 100;
  d[7] = 7;
  s.apply(CAN_ERR_CNT | CAN_ERR_PROT | CAN_ERR_BUSERROR, d, 8);
  s.apply(CAN_ERR_LOSTARB, d, 1);
  s.apply(CAN_ERR_ACK | CAN_ERR_TX_TIMEOUT | CAN_ERR_TRX, d, 8);
  const CanErrorCounters& c = s.counters();
  CHECK_EQUAL(3u, c.error_frames);
  CHECK_EQUAL(100, c.tx_error_count);
  CHECK_EQUAL(7, c.rx_error_count);
  CHECK_EQUAL(1u, c.protocol_violations);
  CHECK_EQUAL(1u, c.bus_errors);
  CHECK_EQUAL(1u, c.lost_arbitration);
  CHECK_EQUAL(1u, c.no_ack);
  CHECK_EQUAL(1u, c.tx_timeouts);
  CHECK_EQUAL(1u, c.transceiver_problems);
  CHECK_TRUE(s.state() == BusState::error_active);
  // A short payload reads as zeros past its end.
  const std::uint8_t two[2] = {0, CAN_ERR_CRTL_TX_PASSIVE};
  CHECK_TRUE(s.apply(CAN_ERR_CRTL | CAN_ERR_CNT, two, 2));
  CHECK_TRUE(s.state() == BusState::error_passive);
  CHECK_EQUAL(0, s.counters().tx_error_count);
}

namespace {

const char* test_interface() {
  const char* env = std::getenv("RTHS_TEST_CAN_IFACE");
  return (env != nullptr && env[0] != '\0') ? env : "vcan0";
}

std::string setup_hint(const char* iface) {
  return std::string("the SocketCan tests need the CAN interface '") + iface +
         "' (set RTHS_TEST_CAN_IFACE to use another): ip link add dev " + iface + " type vcan && ip link set " +
         iface + " mtu 72 up; they run in the HIL VM (tests/hil/vm)";
}

// Polls the port's socket and receives one frame of the HAL, up to timeout_ms.
CanStatus receive_within(SocketCanPort& port, ReceivedFrame& out, int timeout_ms = 1000) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const CanStatus s = port.receive(out);
    if (s != CanStatus::would_block) return s;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) return CanStatus::would_block;
    pollfd p{port.native_handle(), POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(left.count()));
  }
}

CanFrame frame_of(std::uint32_t id, std::uint8_t len, bool fd = false, std::uint8_t seed = 0) {
  CanFrame f{};
  f.id = id;
  f.len = len;
  f.fd = fd;
  for (std::size_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(seed + i * 3);
  return f;
}

void check_frame(const CanFrame& want, const CanFrame& got) {
  CHECK_EQUAL(want.id, got.id);
  CHECK_EQUAL(want.len, got.len);
  CHECK_EQUAL(want.fd, got.fd);
  MEMCMP_EQUAL(want.data.data(), got.data.data(), want.len);
}

// A bare raw socket, to put on the bus what SocketCanPort never sends (29-bit, remote and error frames).
struct RawSocket {
  int fd = -1;
  explicit RawSocket(const char* iface) {
    fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(if_nametoindex(iface));
    if (fd >= 0 && ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      ::close(fd);
      fd = -1;
    }
  }
  ~RawSocket() {
    if (fd >= 0) ::close(fd);
  }
  RawSocket(const RawSocket&) = delete;
  RawSocket& operator=(const RawSocket&) = delete;
  bool send(canid_t id, std::uint8_t len, std::uint8_t fill = 0) const {
    can_frame f{};
    f.can_id = id;
    f.len = len;
    std::memset(f.data, fill, sizeof f.data);
    return ::write(fd, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
  }
  bool send_error(canid_t error_class, const std::uint8_t (&data)[8]) const {
    can_frame f{};
    f.can_id = CAN_ERR_FLAG | error_class;
    f.len = CAN_ERR_DLC;
    std::memcpy(f.data, data, 8);
    return ::write(fd, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
  }
};

struct CaptureSink : LogSink {
  std::vector<LoggedFrame> frames;
  std::uint32_t dropped = 0, total = 0;
  LogStatus record(const LoggedFrame& f) override {
    frames.push_back(f);
    return LogStatus::ok;
  }
  LogStatus note_receive_dropped(std::uint32_t d, std::uint32_t t) override {
    dropped += d;
    total = t;
    return LogStatus::ok;
  }
};

}  // namespace

TEST_GROUP(SocketCan) {
  const char* iface = test_interface();
  void setup() override {
    if (if_nametoindex(iface) == 0) FAIL(("no interface '" + std::string(iface) + "': " + setup_hint(iface)).c_str());
    const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (s < 0) {
      FAIL(("no SocketCAN raw sockets in this kernel (" + std::string(std::strerror(errno)) + "): " + setup_hint(iface))
               .c_str());
    }
    ::close(s);
  }
  void open_ok(SocketCanPort& port, const SocketCanOptions& options = SocketCanOptions{}) {
    const SocketCanOpenStatus s = port.open(iface, options);
    if (s != SocketCanOpenStatus::ok) FAIL((std::string(to_string(s)) + ": " + port.last_error()).c_str());
  }
  void open_fd(SocketCanPort& port, SocketCanOptions options = SocketCanOptions{}) {
    options.fd = true;
    const SocketCanOpenStatus s = port.open(iface, options);
    if (s == SocketCanOpenStatus::fd_not_supported) FAIL((std::string(port.last_error()) + "; " + setup_hint(iface)).c_str());
    if (s != SocketCanOpenStatus::ok) FAIL((std::string(to_string(s)) + ": " + port.last_error()).c_str());
  }
};

TEST(SocketCan, ClassicFramesBetweenTwoPorts) {
  SocketCanPort a, b;
  open_ok(a);
  open_ok(b);
  CHECK_FALSE(b.fd_enabled());
  const CanFrame frames[] = {frame_of(0x123, 8, false, 1), frame_of(0x000, 0), frame_of(0x7FF, 3, false, 9)};
  for (const CanFrame& f : frames) CHECK_TRUE(a.send(f) == CanStatus::ok);
  for (const CanFrame& f : frames) {
    ReceivedFrame rx;
    CHECK_TRUE(receive_within(b, rx) == CanStatus::ok);
    check_frame(f, rx.frame);
    CHECK_FALSE(rx.own);
  }
  CHECK_EQUAL(3u, a.counters().sent);
  CHECK_EQUAL(3u, b.counters().received);
  CHECK_EQUAL(0u, b.counters().receive_dropped);
  CHECK_TRUE(b.bus_state() == BusState::error_active);
  ReceivedFrame rx;
  CHECK_TRUE(a.receive(rx) == CanStatus::would_block);  // no own frames unless asked for
}

TEST(SocketCan, FdFramesBetweenTwoPorts) {
  SocketCanPort a, b;
  open_fd(a);
  open_fd(b);
  CHECK_TRUE(a.fd_enabled());
  CHECK_EQUAL(static_cast<int>(CANFD_MTU), a.interface_mtu());
  const CanFrame frames[] = {frame_of(0x181, 64, true, 7), frame_of(0x182, 0, true), frame_of(0x183, 12, true, 2),
                             frame_of(0x184, 8, false, 5)};  // classic frames still pass on an FD port
  for (const CanFrame& f : frames) CHECK_TRUE(a.send(f) == CanStatus::ok);
  for (const CanFrame& f : frames) {
    ReceivedFrame rx;
    CHECK_TRUE(receive_within(b, rx) == CanStatus::ok);
    check_frame(f, rx.frame);
  }
}

TEST(SocketCan, FdFrameOnAClassicPortIsRefused) {
  SocketCanPort a;
  open_ok(a);  // classic port, whatever the interface's MTU
  CHECK_TRUE(a.send(frame_of(0x181, 64, true)) == CanStatus::fd_unsupported);
  STRCMP_CONTAINS(iface, a.last_error());
  STRCMP_CONTAINS("classic", a.last_error());
  CanFrame bad = frame_of(0x800, 1);
  CHECK_TRUE(a.send(bad) == CanStatus::invalid_frame);
  bad = frame_of(0x100, 9);
  CHECK_TRUE(a.send(bad) == CanStatus::invalid_frame);
  CHECK_EQUAL(3u, a.socket_counters().send_refused);
  CHECK_EQUAL(0u, a.counters().sent);
}

TEST(SocketCan, ReceiveFiltersPassOnlyMatchingIdentifiers) {
  SocketCanPort a, b;
  open_ok(a);
  SocketCanOptions opt;
  opt.filters[0] = {0x120, 0x7F0};  // 0x120..0x12F
  opt.filters[1] = {0x300, 0x7FF};  // exactly 0x300
  opt.filter_count = 2;
  open_ok(b, opt);
  for (std::uint32_t id : {0x123u, 0x200u, 0x12Fu, 0x301u, 0x300u, 0x130u}) CHECK_TRUE(a.send(frame_of(id, 1)) == CanStatus::ok);
  std::vector<std::uint32_t> got;
  ReceivedFrame rx;
  while (receive_within(b, rx, 200) == CanStatus::ok) got.push_back(rx.frame.id);
  CHECK_EQUAL(3u, got.size());
  if (got.size() == 3) {
    CHECK_EQUAL(0x123u, got[0]);
    CHECK_EQUAL(0x12Fu, got[1]);
    CHECK_EQUAL(0x300u, got[2]);
  }
}

TEST(SocketCan, TimestampsAreMonotonicAndCloseToTheClock) {
  SocketCanPort a, b;
  open_ok(a);
  open_ok(b);
  const LinuxMonotonicClock clock;
  std::uint64_t last = 0;
  constexpr std::uint64_t kSlack = 1000000;  // 1 ms for the realtime -> monotonic conversion
  for (int i = 0; i < 20; ++i) {
    const std::uint64_t before = clock.now_ns();
    CHECK_TRUE(a.send(frame_of(0x200, 2, false, static_cast<std::uint8_t>(i))) == CanStatus::ok);
    ReceivedFrame rx;
    CHECK_TRUE(receive_within(b, rx) == CanStatus::ok);
    const std::uint64_t after = clock.now_ns();
    CHECK_TRUE(rx.timestamp_ns + kSlack >= before);
    CHECK_TRUE(rx.timestamp_ns <= after + kSlack);
    CHECK_TRUE(rx.timestamp_ns >= last);
    last = rx.timestamp_ns;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  CHECK_EQUAL(20u, b.socket_counters().software_timestamps);  // vcan frames carry kernel timestamps
  CHECK_EQUAL(0u, b.socket_counters().fallback_timestamps);
}

TEST(SocketCan, EmptyReceiveQueueIsWouldBlockAndCounted) {
  SocketCanPort b;
  SocketCanOptions opt;
  opt.filters[0] = {0x7FE, 0x7FF};  // nothing else on the bus reaches this port
  opt.filter_count = 1;
  open_ok(b, opt);
  ReceivedFrame rx;
  CHECK_TRUE(b.receive(rx) == CanStatus::would_block);
  CHECK_EQUAL(1u, b.counters().receive_would_block);
  CHECK_TRUE(b.receive(rx) == CanStatus::would_block);
  CHECK_EQUAL(2u, b.counters().receive_would_block);
  CHECK_EQUAL(0u, b.counters().received);
  CHECK_EQUAL(0u, b.socket_counters().receive_errors);
}

TEST(SocketCan, OverflowOfATinyReceiveBufferIsCountedAsDropped) {
  SocketCanPort a, b;
  open_ok(a);
  SocketCanOptions opt;
  opt.receive_buffer_bytes = 1;  // the kernel's minimum: a handful of frames
  opt.filters[0] = {0x555, 0x7FF};
  opt.filter_count = 1;
  open_ok(b, opt);
  CaptureSink sink;
  b.set_log_sink(&sink);
  std::uint32_t sent = 0;
  for (int i = 0; i < 200; ++i) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const CanStatus s = a.send(frame_of(0x555, 8, false, static_cast<std::uint8_t>(i)));
      if (s == CanStatus::ok) {
        ++sent;
        break;
      }
      CHECK_TRUE(s == CanStatus::would_block || s == CanStatus::no_buffer);  // counted; retry
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  CHECK_EQUAL(200u, sent);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let the kernel deliver all of it
  std::uint32_t received = 0;
  ReceivedFrame rx;
  while (b.receive(rx) == CanStatus::ok) ++received;
  // The kernel reports drops with the next frame it queues: send one more and read it.
  CHECK_TRUE(a.send(frame_of(0x555, 1)) == CanStatus::ok);
  CHECK_TRUE(receive_within(b, rx) == CanStatus::ok);
  ++received;
  ++sent;
  CHECK_TRUE(received < sent);
  CHECK_TRUE(b.counters().receive_dropped > 0);
  CHECK_EQUAL(sent, received + b.counters().receive_dropped);
  CHECK_EQUAL(b.counters().receive_dropped, sink.dropped);  // and the log was told
  CHECK_EQUAL(b.counters().receive_dropped, sink.total);
}

TEST(SocketCan, OwnFramesAndLoopback) {
  SocketCanPort a, b, quiet;
  SocketCanOptions own;
  own.receive_own = true;
  open_ok(a, own);
  open_ok(b);
  SocketCanOptions noloop;
  noloop.loopback = false;
  open_ok(quiet, noloop);
  CHECK_TRUE(a.send(frame_of(0x321, 2)) == CanStatus::ok);
  ReceivedFrame rx;
  CHECK_TRUE(receive_within(a, rx) == CanStatus::ok);
  CHECK_TRUE(rx.own);
  CHECK_EQUAL(1u, a.socket_counters().own_frames);
  CHECK_TRUE(receive_within(b, rx) == CanStatus::ok);
  CHECK_FALSE(rx.own);
  // Without CAN_RAW_LOOPBACK, sockets on this host do not see the frame (on vcan: nobody does).
  CHECK_TRUE(quiet.send(frame_of(0x322, 2)) == CanStatus::ok);
  CHECK_TRUE(receive_within(b, rx, 100) == CanStatus::would_block);
}

TEST(SocketCan, ErrorFramesSetTheBusStateSeenThroughTheInterface) {
  SocketCanPort port;
  open_ok(port);
  CanPort& hal = port;
  CaptureSink sink;
  port.set_log_sink(&sink);
  RawSocket raw(iface);
  CHECK_TRUE(raw.fd >= 0);
  const std::uint8_t none[8] = {};
  std::uint8_t passive[8] = {};
  passive[1] = CAN_ERR_CRTL_TX_PASSIVE;
  CHECK_TRUE(raw.send_error(CAN_ERR_CRTL, passive));
  ReceivedFrame rx;
  CHECK_TRUE(receive_within(port, rx, 200) == CanStatus::would_block);  // consumed, never returned
  CHECK_TRUE(hal.bus_state() == BusState::error_passive);
  CHECK_TRUE(raw.send_error(CAN_ERR_BUSOFF, none));
  CHECK_TRUE(receive_within(port, rx, 200) == CanStatus::would_block);
  CHECK_TRUE(hal.bus_state() == BusState::bus_off);
  CHECK_EQUAL(1u, hal.counters().bus_off_events);
  CHECK_TRUE(raw.send_error(CAN_ERR_RESTARTED, none));
  CHECK_TRUE(receive_within(port, rx, 200) == CanStatus::would_block);
  CHECK_TRUE(hal.bus_state() == BusState::error_active);
  CHECK_EQUAL(3u, hal.counters().error_frames);
  CHECK_EQUAL(1u, port.error_counters().restarts);
  CHECK_EQUAL(3u, sink.frames.size());  // logged as error frames
  for (const LoggedFrame& f : sink.frames) CHECK_EQUAL(kLogError, f.flags);
  if (sink.frames.size() == 3) CHECK_EQUAL(static_cast<std::uint32_t>(CAN_ERR_BUSOFF), sink.frames[1].frame.id);
}

TEST(SocketCan, NonStandardFramesAreSkippedButLogged) {
  SocketCanPort port;
  open_ok(port);
  CaptureSink sink;
  port.set_log_sink(&sink);
  RawSocket raw(iface);
  CHECK_TRUE(raw.fd >= 0);
  CHECK_TRUE(raw.send(CAN_EFF_FLAG | 0x12345678, 2, 0xAB));
  CHECK_TRUE(raw.send(CAN_RTR_FLAG | 0x124, 4));
  CHECK_TRUE(raw.send(0x125, 1, 0x5A));
  ReceivedFrame rx;
  CHECK_TRUE(receive_within(port, rx) == CanStatus::ok);
  CHECK_EQUAL(0x125u, rx.frame.id);
  CHECK_EQUAL(2u, port.socket_counters().non_standard_frames);
  CHECK_EQUAL(1u, port.counters().received);
  CHECK_EQUAL(3u, sink.frames.size());
  if (sink.frames.size() == 3) {
    CHECK_EQUAL(kLogExtended, sink.frames[0].flags);
    CHECK_EQUAL(0x12345678u, sink.frames[0].frame.id);
    CHECK_EQUAL(kLogRemote, sink.frames[1].flags);
    CHECK_EQUAL(4u, sink.frames[1].frame.len);
    CHECK_EQUAL(0u, sink.frames[2].flags);
    CHECK_TRUE(sink.frames[2].direction == Direction::rx);
    CHECK_TRUE(sink.frames[2].timestamp_ns > 1577836800ull * 1000000000ull);  // wall clock, as candump
  }
}

TEST(SocketCan, FramesSentAndReceivedLogToACandumpFile) {
  const std::string path = "/tmp/rths_test_socketcan_" + std::to_string(::getpid()) + ".log";
  std::vector<CanFrame> sent;
  {
    CandumpLogWriter log_tx, log_rx;
    CHECK_TRUE(log_tx.open(path.c_str(), iface) == LogOpenStatus::ok);
    CHECK_TRUE(log_rx.open((path + ".rx").c_str(), iface) == LogOpenStatus::ok);
    SocketCanPort a, b;
    open_ok(a);
    SocketCanOptions opt;
    opt.filters[0] = {0x440, 0x7F0};
    opt.filter_count = 1;
    open_ok(b, opt);
    a.set_log_sink(&log_tx);
    b.set_log_sink(&log_rx);
    for (int i = 0; i < 10; ++i) {
      sent.push_back(frame_of(0x440u + static_cast<std::uint32_t>(i), static_cast<std::uint8_t>(i % 9), false,
                              static_cast<std::uint8_t>(i)));
      CHECK_TRUE(a.send(sent.back()) == CanStatus::ok);
      ReceivedFrame rx;
      CHECK_TRUE(receive_within(b, rx) == CanStatus::ok);
    }
    CHECK_TRUE(log_tx.flush() == LogFlushStatus::ok);
    CHECK_TRUE(log_rx.flush() == LogFlushStatus::ok);
  }
  for (const char* suffix : {"", ".rx"}) {
    std::ifstream in(path + suffix);
    std::string line;
    std::size_t k = 0;
    while (std::getline(in, line)) {
      CandumpLine p;
      CHECK_TRUE(parse_candump_line(line.data(), line.size(), p).ok());
      if (p.kind != CandumpLineKind::frame) continue;
      CHECK_TRUE(k < sent.size());
      if (k >= sent.size()) break;
      check_frame(sent[k], p.frame.frame);
      CHECK_TRUE(p.frame.direction == (suffix[0] == '\0' ? Direction::tx : Direction::rx));
      STRCMP_EQUAL(iface, p.interface_name.data());
      ++k;
    }
    CHECK_EQUAL(sent.size(), k);
    std::remove((path + suffix).c_str());
  }
}

TEST(SocketCan, OpenFailuresNameTheInterfaceAndTheReason) {
  SocketCanPort port;
  CHECK_TRUE(port.open("rthsnoif0") == SocketCanOpenStatus::no_such_interface);
  STRCMP_CONTAINS("'rthsnoif0'", port.last_error());
  STRCMP_CONTAINS(std::strerror(ENODEV), port.last_error());
  CHECK_FALSE(port.is_open());
  CHECK_TRUE(port.open("") == SocketCanOpenStatus::invalid_name);
  CHECK_TRUE(port.open("a_name_too_long_x") == SocketCanOpenStatus::invalid_name);
  CHECK_TRUE(port.open("lo") == SocketCanOpenStatus::not_can_interface);
  STRCMP_CONTAINS("'lo' is not a CAN interface", port.last_error());
  SocketCanOptions many;
  many.filter_count = SocketCanOptions::kMaxFilters + 1;
  CHECK_TRUE(port.open(iface, many) == SocketCanOpenStatus::invalid_options);
  open_ok(port);
  CHECK_TRUE(port.open(iface) == SocketCanOpenStatus::already_open);
  port.close();
  CHECK_FALSE(port.is_open());
  ReceivedFrame rx;
  CHECK_TRUE(port.receive(rx) == CanStatus::error);
  CHECK_TRUE(port.send(frame_of(0x1, 0)) == CanStatus::error);
}
