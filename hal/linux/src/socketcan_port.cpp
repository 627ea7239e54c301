#include "rths/hal/linux/socketcan_port.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if_arp.h>
#include <linux/net_tstamp.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>

namespace rths::hal {

namespace {

std::uint64_t to_ns(const timespec& ts) {
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000u + static_cast<std::uint64_t>(ts.tv_nsec);
}

// Control buffer for one recvmsg: SCM_TIMESTAMPING (3 timespec) and SO_RXQ_OVFL (u32), with room
// to spare for anything else the kernel adds.
constexpr std::size_t kControlBytes = CMSG_SPACE(3 * sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)) + 64;

}  // namespace

const char* to_string(SocketCanOpenStatus status) {
  switch (status) {
    case SocketCanOpenStatus::ok: return "ok";
    case SocketCanOpenStatus::already_open: return "already open";
    case SocketCanOpenStatus::invalid_name: return "invalid interface name";
    case SocketCanOpenStatus::invalid_options: return "invalid options";
    case SocketCanOpenStatus::no_such_interface: return "no such interface";
    case SocketCanOpenStatus::can_unavailable: return "SocketCAN unavailable";
    case SocketCanOpenStatus::not_can_interface: return "not a CAN interface";
    case SocketCanOpenStatus::interface_down: return "interface down";
    case SocketCanOpenStatus::fd_not_supported: return "CAN FD not supported by the interface";
    case SocketCanOpenStatus::socket_option_failed: return "socket option refused";
    case SocketCanOpenStatus::bind_failed: return "bind failed";
  }
  return "unknown";
}

SocketCanPort::SocketCanPort() : clock_(&own_clock_) {}
SocketCanPort::SocketCanPort(const Clock& fallback_clock) : clock_(&fallback_clock) {}
SocketCanPort::~SocketCanPort() { close(); }

void SocketCanPort::set_error(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(error_.data(), error_.size(), fmt, ap);
  va_end(ap);
}

SocketCanOpenStatus SocketCanPort::fail_open(SocketCanOpenStatus status) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  fd_enabled_ = false;
  return status;
}

void SocketCanPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  fd_enabled_ = false;
}

SocketCanOpenStatus SocketCanPort::open(const char* interface_name, const SocketCanOptions& options) {
  if (fd_ >= 0) {
    set_error("%s: port already open", name_.data());
    return SocketCanOpenStatus::already_open;
  }
  const std::size_t len = interface_name == nullptr ? 0 : std::strlen(interface_name);
  if (len == 0 || len >= name_.size() || len >= IFNAMSIZ) {
    set_error("invalid CAN interface name '%s': 1 to 15 characters", interface_name == nullptr ? "" : interface_name);
    return SocketCanOpenStatus::invalid_name;
  }
  std::memcpy(name_.data(), interface_name, len + 1);
  const char* name = name_.data();
  if (options.filter_count > SocketCanOptions::kMaxFilters) {
    set_error("%s: %zu receive filters requested, at most %zu", name, options.filter_count, SocketCanOptions::kMaxFilters);
    return SocketCanOpenStatus::invalid_options;
  }

  // The interface first: its absence is the most common mistake and is reported as such even on a
  // kernel without SocketCAN.
  const unsigned index = if_nametoindex(name);
  if (index == 0) {
    const int e = errno;
    set_error("no CAN interface '%s' (%s); for a virtual bus: ip link add dev %s type vcan && ip link set %s mtu 72 up",
              name, std::strerror(e), name, name);
    return SocketCanOpenStatus::no_such_interface;
  }

  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const int e = errno;
    set_error("%s: socket(AF_CAN, SOCK_RAW, CAN_RAW) failed (%s): this kernel has no SocketCAN raw sockets "
              "(modprobe can_raw; vcan for a virtual bus)",
              name, std::strerror(e));
    return fail_open(SocketCanOpenStatus::can_unavailable);
  }

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name, len + 1);
  if (::ioctl(fd_, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    set_error("'%s' is not a CAN interface (link type %d, CAN is %d)", name, ifr.ifr_hwaddr.sa_family, ARPHRD_CAN);
    return fail_open(SocketCanOpenStatus::not_can_interface);
  }
  std::memset(&ifr, 0, sizeof ifr);
  std::memcpy(ifr.ifr_name, name, len + 1);
  if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) < 0) {
    const int e = errno;
    set_error("%s: cannot read the interface flags (%s)", name, std::strerror(e));
    return fail_open(SocketCanOpenStatus::no_such_interface);
  }
  if ((ifr.ifr_flags & IFF_UP) == 0) {
    set_error("CAN interface '%s' is down: ip link set up %s", name, name);
    return fail_open(SocketCanOpenStatus::interface_down);
  }
  std::memset(&ifr, 0, sizeof ifr);
  std::memcpy(ifr.ifr_name, name, len + 1);
  if (::ioctl(fd_, SIOCGIFMTU, &ifr) < 0) {
    const int e = errno;
    set_error("%s: cannot read the interface MTU (%s)", name, std::strerror(e));
    return fail_open(SocketCanOpenStatus::no_such_interface);
  }
  mtu_ = ifr.ifr_mtu;
  if (options.fd && mtu_ < static_cast<int>(CANFD_MTU)) {
    set_error("'%s' is a classic CAN interface (MTU %d): CAN FD needs MTU %d (vcan: ip link set %s mtu 72; "
              "a controller: ip link set %s type can ... fd on)",
              name, mtu_, static_cast<int>(CANFD_MTU), name, name);
    return fail_open(SocketCanOpenStatus::fd_not_supported);
  }

  auto setopt = [&](int level, int opt, const void* value, socklen_t size, const char* what) {
    if (::setsockopt(fd_, level, opt, value, size) == 0) return true;
    const int e = errno;
    set_error("%s: setsockopt(%s) failed (%s)", name, what, std::strerror(e));
    return false;
  };
  const int on = 1;
  if (options.fd && !setopt(SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on, "CAN_RAW_FD_FRAMES")) {
    return fail_open(SocketCanOpenStatus::fd_not_supported);
  }
  const int loop = options.loopback ? 1 : 0, own = options.receive_own ? 1 : 0;
  if (!setopt(SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loop, sizeof loop, "CAN_RAW_LOOPBACK") ||
      !setopt(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own, "CAN_RAW_RECV_OWN_MSGS")) {
    return fail_open(SocketCanOpenStatus::socket_option_failed);
  }
  const can_err_mask_t err_mask = options.error_frames ? CAN_ERR_MASK : 0;
  if (!setopt(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask, "CAN_RAW_ERR_FILTER")) {
    return fail_open(SocketCanOpenStatus::socket_option_failed);
  }
  if (!options.receive_frames) {
    if (!setopt(SOL_CAN_RAW, CAN_RAW_FILTER, nullptr, 0, "CAN_RAW_FILTER (none)")) {
      return fail_open(SocketCanOpenStatus::socket_option_failed);
    }
  } else if (options.filter_count > 0) {
    std::array<can_filter, SocketCanOptions::kMaxFilters> filters{};
    for (std::size_t i = 0; i < options.filter_count; ++i) {
      // Only 11-bit data frames match: the EFF and RTR bits are part of the compared mask.
      filters[i].can_id = options.filters[i].id & CAN_SFF_MASK;
      filters[i].can_mask = (options.filters[i].mask & CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    if (!setopt(SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                static_cast<socklen_t>(options.filter_count * sizeof(can_filter)), "CAN_RAW_FILTER")) {
      return fail_open(SocketCanOpenStatus::socket_option_failed);
    }
  }
  if (options.receive_buffer_bytes > 0) {
    const int size = options.receive_buffer_bytes;
    // SO_RCVBUFFORCE passes net.core.rmem_max with CAP_NET_ADMIN; otherwise SO_RCVBUF (clamped).
    if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &size, sizeof size) != 0 &&
        !setopt(SOL_SOCKET, SO_RCVBUF, &size, sizeof size, "SO_RCVBUF")) {
      return fail_open(SocketCanOpenStatus::socket_option_failed);
    }
  }
  if (!setopt(SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on, "SO_RXQ_OVFL")) {
    return fail_open(SocketCanOpenStatus::socket_option_failed);
  }
  kernel_timestamps_ = false;
  if (options.timestamps) {
    const int flags = SOF_TIMESTAMPING_RX_SOFTWARE | SOF_TIMESTAMPING_SOFTWARE | SOF_TIMESTAMPING_RX_HARDWARE |
                      SOF_TIMESTAMPING_RAW_HARDWARE;
    // Not fatal: without it every frame is stamped from the fallback clock (and counted so).
    kernel_timestamps_ = ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPING, &flags, sizeof flags) == 0;
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    const int e = errno;
    set_error("%s: bind failed (%s)", name, std::strerror(e));
    return fail_open(SocketCanOpenStatus::bind_failed);
  }
  fd_enabled_ = options.fd;
  brs_ = options.fd_bitrate_switch;
  last_overflow_count_ = 0;
  error_[0] = '\0';
  return SocketCanOpenStatus::ok;
}

void SocketCanPort::log(const LoggedFrame& f) {
  if (sink_ != nullptr && sink_->record(f) != LogStatus::ok) ++socket_counters_.log_not_recorded;
}

CanStatus SocketCanPort::send(const CanFrame& frame) {
  if (fd_ < 0) {
    ++socket_counters_.send_errors;
    set_error("CAN port not open");
    return CanStatus::error;
  }
  if (frame.id > kMaxStandardId || !is_valid_length(frame.len, frame.fd)) {
    ++socket_counters_.send_refused;
    return CanStatus::invalid_frame;
  }
  if (frame.fd && !fd_enabled_) {
    ++socket_counters_.send_refused;
    set_error("%s: CAN FD frame refused: the port was opened for classic CAN (SocketCanOptions::fd)", name_.data());
    return CanStatus::fd_unsupported;
  }
  canfd_frame out{};  // a classic frame is the first CAN_MTU bytes of the same layout
  out.can_id = frame.id;
  out.len = frame.len;
  if (frame.fd && brs_) out.flags = CANFD_BRS;
  std::memcpy(out.data, frame.data.data(), frame.len);
  const std::size_t size = frame.fd ? CANFD_MTU : CAN_MTU;
  const ssize_t n = ::send(fd_, &out, size, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(size)) {
    ++counters_.sent;
    if (sink_ != nullptr) {
      LoggedFrame f;
      f.timestamp_ns = LinuxMonotonicClock::realtime_ns();
      f.frame = frame;
      f.flags = (frame.fd && brs_) ? kLogBrs : 0;
      f.direction = Direction::tx;
      log(f);
    }
    return CanStatus::ok;
  }
  const int e = n < 0 ? errno : EIO;
  const bool off = errors_.state() == BusState::bus_off;
  if (off && (e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS || e == ENETDOWN)) {
    ++socket_counters_.send_bus_off;
    return CanStatus::bus_off;
  }
  if (e == EAGAIN || e == EWOULDBLOCK) {
    ++counters_.send_would_block;
    return CanStatus::would_block;
  }
  if (e == ENOBUFS) {
    ++counters_.send_no_buffer;
    return CanStatus::no_buffer;
  }
  if (e == EINVAL && frame.fd) {
    ++socket_counters_.send_refused;
    set_error("%s: CAN FD frame refused by the kernel (EINVAL): the interface MTU is no longer 72", name_.data());
    return CanStatus::fd_unsupported;
  }
  ++socket_counters_.send_errors;
  set_error("%s: send failed (%s)", name_.data(), n < 0 ? std::strerror(e) : "short write");
  return CanStatus::error;
}

CanStatus SocketCanPort::receive(ReceivedFrame& out) {
  if (fd_ < 0) {
    ++socket_counters_.receive_errors;
    set_error("CAN port not open");
    return CanStatus::error;
  }
  for (;;) {
    canfd_frame in{};
    alignas(cmsghdr) unsigned char control[kControlBytes];
    iovec iov{&in, sizeof in};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int e = errno;
      if (e == EAGAIN || e == EWOULDBLOCK) {
        ++counters_.receive_would_block;
        return CanStatus::would_block;
      }
      if (e == EINTR) continue;
      ++socket_counters_.receive_errors;
      set_error("%s: receive failed (%s)", name_.data(), std::strerror(e));
      return CanStatus::error;
    }
    if (n != static_cast<ssize_t>(CAN_MTU) && n != static_cast<ssize_t>(CANFD_MTU)) {
      ++socket_counters_.truncated_reads;
      continue;
    }
    const bool fd = n == static_cast<ssize_t>(CANFD_MTU);

    std::uint64_t sw_real = 0, hw = 0;
    bool have_overflow = false;
    std::uint32_t overflow = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SO_TIMESTAMPING && c->cmsg_len >= CMSG_LEN(3 * sizeof(timespec))) {
        timespec ts[3];
        std::memcpy(ts, CMSG_DATA(c), sizeof ts);
        sw_real = to_ns(ts[0]);
        hw = to_ns(ts[2]);
      } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
        std::memcpy(&overflow, CMSG_DATA(c), sizeof overflow);
        have_overflow = true;
      }
    }
    if (have_overflow && overflow != last_overflow_count_) {
      const std::uint32_t dropped = overflow - last_overflow_count_;  // the kernel counter wraps at 2^32
      last_overflow_count_ = overflow;
      counters_.receive_dropped += dropped;
      if (sink_ != nullptr && sink_->note_receive_dropped(dropped, counters_.receive_dropped) != LogStatus::ok) {
        ++socket_counters_.log_not_recorded;
      }
    }

    std::uint64_t mono = 0, real = 0;
    if (sw_real != 0) {
      real = sw_real;
      mono = static_cast<std::uint64_t>(static_cast<std::int64_t>(sw_real) + LinuxMonotonicClock::monotonic_minus_realtime_ns());
      ++socket_counters_.software_timestamps;
    } else {
      mono = clock_->now_ns();
      real = LinuxMonotonicClock::realtime_ns();
      ++socket_counters_.fallback_timestamps;
    }
    if (hw != 0) ++socket_counters_.hardware_timestamps;

    const bool own = (msg.msg_flags & MSG_CONFIRM) != 0;
    LoggedFrame logged;
    logged.timestamp_ns = real;
    logged.direction = Direction::rx;
    logged.frame.fd = fd;
    logged.frame.len = in.len > (fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN) ? static_cast<std::uint8_t>(fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN) : in.len;
    std::memcpy(logged.frame.data.data(), in.data, logged.frame.len);

    if (in.can_id & CAN_ERR_FLAG) {
      ++counters_.error_frames;
      errors_.apply(in.can_id & CAN_ERR_MASK, in.data, logged.frame.len);
      counters_.bus_off_events = errors_.counters().bus_off_events;
      logged.frame.id = in.can_id & CAN_ERR_MASK;
      logged.frame.fd = false;
      logged.flags = kLogError;
      if (logged.frame.len > CAN_MAX_DLEN) logged.frame.len = CAN_MAX_DLEN;
      log(logged);
      continue;
    }
    if (fd) {
      if (in.flags & CANFD_BRS) logged.flags |= kLogBrs;
      if (in.flags & CANFD_ESI) logged.flags |= kLogEsi;
    }
    if (in.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) {
      ++socket_counters_.non_standard_frames;
      if (in.can_id & CAN_EFF_FLAG) {
        logged.flags |= kLogExtended;
        logged.frame.id = in.can_id & CAN_EFF_MASK;
      } else {
        logged.frame.id = in.can_id & CAN_SFF_MASK;
      }
      if (in.can_id & CAN_RTR_FLAG) {
        logged.flags |= kLogRemote;
        std::memset(logged.frame.data.data(), 0, logged.frame.data.size());
      }
      if (!own) log(logged);
      continue;
    }
    logged.frame.id = in.can_id & CAN_SFF_MASK;
    if (!is_valid_length(logged.frame.len, fd)) {  // a driver bug; never seen from the kernel
      ++socket_counters_.truncated_reads;
      continue;
    }
    if (own) {
      ++socket_counters_.own_frames;
    } else {
      log(logged);
    }
    ++counters_.received;
    out.frame = logged.frame;
    out.timestamp_ns = mono;
    out.hardware_timestamp_ns = hw;
    out.own = own;
    return CanStatus::ok;
  }
}

}  // namespace rths::hal
