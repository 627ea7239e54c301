#pragma once
// A CanPort over a CAN controller's registers, bxCAN style: three transmit mailboxes and a
// three-deep receive FIFO, each a block of 32-bit registers (identifier, length, 8 data bytes as
// two words, a request / pending flag). On a board `regs` is the peripheral's address; in the
// example (and its tests) it is a block in RAM that a peripheral model serves. Classic frames
// only, like the peripheral. No heap; every call O(1).

#include <cstdint>

#include "rths/hal/can_port.hpp"

namespace rths::bare_metal {

struct CanMailbox {
  volatile std::uint32_t id;       // 11-bit identifier
  volatile std::uint32_t length;   // 0..8
  volatile std::uint32_t data[2];  // bytes 0..3 in data[0] (byte 0 lowest), 4..7 in data[1]
  volatile std::uint32_t flag;     // TX: 1 = transmit requested (the peripheral clears it); RX: 1 = frame pending
};

struct CanRegisters {
  CanMailbox tx[3];
  CanMailbox rx_fifo[3];
  volatile std::uint32_t rx_head;      // next FIFO slot the port reads
  volatile std::uint32_t rx_overruns;  // frames the peripheral dropped on a full FIFO
};

class RegisterCan final : public hal::CanPort {
 public:
  explicit RegisterCan(CanRegisters& regs) : r_(regs) {}

  hal::CanStatus send(const hal::CanFrame& f) override {
    if (f.fd || f.len > hal::kClassicMaxLen || f.id > hal::kMaxStandardId) return hal::CanStatus::invalid_frame;
    for (CanMailbox& m : r_.tx) {
      if (m.flag != 0) continue;
      m.id = f.id;
      m.length = f.len;
      m.data[0] = pack(f, 0);
      m.data[1] = pack(f, 4);
      m.flag = 1;  // last: the request hands the mailbox to the peripheral
      ++c_.sent;
      return hal::CanStatus::ok;
    }
    ++c_.send_would_block;
    return hal::CanStatus::would_block;
  }

  hal::CanStatus receive(hal::ReceivedFrame& out) override {
    c_.receive_dropped = r_.rx_overruns;
    CanMailbox& m = r_.rx_fifo[r_.rx_head % 3];
    if (m.flag == 0) {
      ++c_.receive_would_block;
      return hal::CanStatus::would_block;
    }
    out.frame = hal::CanFrame{};
    out.frame.id = m.id;
    out.frame.len = static_cast<std::uint8_t>(m.length);
    for (int i = 0; i < 8; ++i) out.frame.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(m.data[i / 4] >> (8 * (i % 4)));
    out.timestamp_ns = 0;
    m.flag = 0;  // release the slot
    r_.rx_head = r_.rx_head + 1;
    ++c_.received;
    return hal::CanStatus::ok;
  }

  const hal::CanCounters& counters() const override { return c_; }

 private:
  static std::uint32_t pack(const hal::CanFrame& f, int from) {
    std::uint32_t w = 0;
    for (int i = 0; i < 4; ++i) w |= std::uint32_t{f.data[static_cast<std::size_t>(from + i)]} << (8 * i);
    return w;
  }
  CanRegisters& r_;
  hal::CanCounters c_{};
};

}  // namespace rths::bare_metal
