#pragma once
// CanPort over a raw Linux SocketCAN socket (AF_CAN, SOCK_RAW, CAN_RAW), non-blocking.
//
// What it does beyond moving frames:
//   - open() names the interface and the errno text in every failure (missing interface, no
//     SocketCAN in the kernel, not a CAN interface, interface down, CAN FD on a classic interface),
//     with the command that usually fixes it. All set-up (and the only system calls that are not
//     send/recv) happens here; nothing allocates, ever.
//   - Classic and CAN FD (CAN_RAW_FD_FRAMES, only if requested and the interface MTU is 72). An
//     FD frame on a classic port is refused with CanStatus::fd_unsupported before any system call.
//   - Receive filters: up to kMaxFilters id/mask pairs on 11-bit data frames (kernel-side
//     CAN_RAW_FILTER; a frame passes when (id & mask) == (filter.id & filter.mask)).
//   - Error frames (CAN_RAW_ERR_FILTER, all classes): decoded by CanErrorState into
//     error_counters() and bus_state(); never returned by receive().
//   - Frames the HAL does not carry (29-bit identifiers, remote frames) are counted in
//     socket_counters().non_standard_frames and skipped (logged, if a sink is attached).
//   - Receive timestamps from SO_TIMESTAMPING: the kernel's software receive time (CLOCK_REALTIME,
//     converted to monotonic with the offset sampled at read time) in ReceivedFrame::timestamp_ns,
//     and the controller's raw hardware time (where the driver supplies one) in
//     hardware_timestamp_ns. Without a kernel timestamp the fallback clock is read instead
//     (counted in fallback_timestamps).
//   - SO_RXQ_OVFL: frames the kernel dropped on a full socket receive queue are added to
//     counters().receive_dropped. The kernel reports them with the next frame that does get
//     queued, so drops become visible one received frame late.
//   - EAGAIN and ENOBUFS are CanStatus::would_block / no_buffer and counted (send_would_block,
//     send_no_buffer, receive_would_block); every other failure is CanStatus::error, counted, with
//     last_error() saying what happened. Nothing is silent.
//   - loopback (CAN_RAW_LOOPBACK: other sockets on this host see what this one sends) and
//     receive_own (CAN_RAW_RECV_OWN_MSGS: this socket gets its own frames back, ReceivedFrame::own).
//   - An optional LogSink gets every frame sent (tx, at send time) and every frame read (rx, with
//     its kernel timestamp: data, non-standard and error frames; not the own-frame echoes, which
//     were logged when sent), plus the receive drops. record() never blocks, so neither does this.
//
// One thread uses a port (send and receive from the same thread, or externally serialised).
// Non-copyable; the destructor closes the socket.

#include <array>
#include <cstddef>
#include <cstdint>

#include "rths/hal/can_port.hpp"
#include "rths/hal/clock.hpp"
#include "rths/hal/linux/can_error_state.hpp"
#include "rths/hal/linux/linux_monotonic_clock.hpp"
#include "rths/hal/log_sink.hpp"

namespace rths::hal {

// Passes an 11-bit data frame when (frame.id & mask) == (id & mask). {0, 0} passes everything.
struct CanIdFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

struct SocketCanOptions {
  static constexpr std::size_t kMaxFilters = 16;
  bool fd = false;                 // CAN_RAW_FD_FRAMES; open() fails unless the interface MTU is 72
  bool fd_bitrate_switch = true;   // send CAN FD frames with BRS (the data phase at the data bit rate)
  bool loopback = true;            // CAN_RAW_LOOPBACK
  bool receive_own = false;        // CAN_RAW_RECV_OWN_MSGS
  bool error_frames = true;        // CAN_RAW_ERR_FILTER = CAN_ERR_MASK
  bool timestamps = true;          // SO_TIMESTAMPING (software rx, raw hardware rx)
  bool receive_frames = true;      // false: a send-only port (no data frames queued; error frames still)
  int receive_buffer_bytes = 0;    // SO_RCVBUF(FORCE); 0: system default. Linux doubles it and enforces
                                   // a minimum of about 2.3 KB (a few frames).
  std::array<CanIdFilter, kMaxFilters> filters{};
  std::size_t filter_count = 0;    // 0: every 11-bit data frame
};

enum class SocketCanOpenStatus : std::uint8_t {
  ok,
  already_open,
  invalid_name,          // empty or longer than 15 characters
  invalid_options,       // filter_count > kMaxFilters
  no_such_interface,     // if_nametoindex: no interface of that name
  can_unavailable,       // socket(AF_CAN) failed: no SocketCAN (can, can_raw modules) in the kernel
  not_can_interface,     // the interface exists but its link type is not CAN
  interface_down,        // not up: ip link set up <name>
  fd_not_supported,      // options.fd on an interface with the classic MTU (16)
  socket_option_failed,  // a setsockopt the port relies on was refused
  bind_failed,
};

struct SocketCanCounters {
  std::uint32_t send_refused = 0;         // invalid_frame / fd_unsupported, refused before the system call
  std::uint32_t send_errors = 0;          // CanStatus::error from send (ENETDOWN, ...)
  std::uint32_t send_bus_off = 0;         // sends that failed while the controller was bus-off
  std::uint32_t receive_errors = 0;       // CanStatus::error from receive
  std::uint32_t non_standard_frames = 0;  // 29-bit or remote frames read and skipped
  std::uint32_t truncated_reads = 0;      // reads that were not a whole CAN / CAN FD frame (skipped)
  std::uint32_t own_frames = 0;           // echoes of this port's frames (receive_own)
  std::uint32_t software_timestamps = 0;  // received frames stamped by the kernel (software)
  std::uint32_t hardware_timestamps = 0;  // received frames with a hardware timestamp as well
  std::uint32_t fallback_timestamps = 0;  // received frames stamped from the fallback clock
  std::uint32_t log_not_recorded = 0;     // frames the log sink refused (queue full, closed, failed)
};

class SocketCanPort : public CanPort {
 public:
  // Timestamps fall back to CLOCK_MONOTONIC when the kernel gives none.
  SocketCanPort();
  // Precondition: fallback_clock is monotonic (the same time base as the rest of the loop) and
  // outlives the port.
  explicit SocketCanPort(const Clock& fallback_clock);
  ~SocketCanPort() override;

  // Opens and binds the socket on `interface_name`. On failure the port stays closed and
  // last_error() names the interface and the errno text. Cost: about a dozen system calls.
  SocketCanOpenStatus open(const char* interface_name, const SocketCanOptions& options = SocketCanOptions{});
  void close();
  bool is_open() const { return fd_ >= 0; }

  CanStatus send(const CanFrame& frame) override;
  // Reads until a data frame the HAL carries arrives or the queue is empty (error and
  // non-standard frames are consumed on the way). One recvmsg per frame read.
  CanStatus receive(ReceivedFrame& out) override;
  const CanCounters& counters() const override { return counters_; }
  BusState bus_state() const override { return errors_.state(); }

  const SocketCanCounters& socket_counters() const { return socket_counters_; }
  const CanErrorCounters& error_counters() const { return errors_.counters(); }
  // Attaches (nullptr: detaches) a log; not owned, must outlive the port or be detached first.
  void set_log_sink(LogSink* sink) { sink_ = sink; }

  const char* interface_name() const { return name_.data(); }
  bool fd_enabled() const { return fd_enabled_; }
  int interface_mtu() const { return mtu_; }
  // The message of the last failed open/send/receive ("" if none).
  const char* last_error() const { return error_.data(); }
  // The socket, for poll/epoll when a thread wants to block until a frame arrives; -1 when closed.
  int native_handle() const { return fd_; }

 private:
  void set_error(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  SocketCanOpenStatus fail_open(SocketCanOpenStatus status);
  void log(const LoggedFrame& f);

  LinuxMonotonicClock own_clock_;
  const Clock* clock_;
  int fd_ = -1;
  bool fd_enabled_ = false;
  bool brs_ = true;
  bool kernel_timestamps_ = false;
  int mtu_ = 0;
  std::uint32_t last_overflow_count_ = 0;
  std::array<char, 16> name_{};
  std::array<char, 256> error_{};
  CanCounters counters_{};
  SocketCanCounters socket_counters_{};
  CanErrorState errors_{};
  LogSink* sink_ = nullptr;
};

const char* to_string(SocketCanOpenStatus status);

}  // namespace rths::hal
