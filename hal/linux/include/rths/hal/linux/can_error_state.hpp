#pragma once
// Decoding of SocketCAN error frames (CAN_ERR_FLAG, linux/can/error.h) into counters and the
// controller's fault-confinement state. Pure and allocation-free: SocketCanPort feeds it every
// error frame it reads, and tests feed it frames directly.
//
// State rules (the driver's latest report wins):
//   CAN_ERR_BUSOFF                  -> bus_off (a new bus-off event when not already bus-off)
//   CAN_ERR_RESTARTED               -> error_active (the controller rejoined the bus)
//   CAN_ERR_CRTL, data[1]:  *_PASSIVE -> error_passive; else *_WARNING -> error_warning;
//                           CAN_ERR_CRTL_ACTIVE -> error_active; only overflow bits: no change
//   CAN_ERR_CNT, data[6] / data[7]: the transmit / receive error counters, kept as reported.
// BUSOFF dominates RESTARTED and CRTL in the same frame. Cost: O(1).

#include <cstddef>
#include <cstdint>

#include "rths/hal/can_port.hpp"

namespace rths::hal {

struct CanErrorCounters {
  std::uint32_t error_frames = 0;
  std::uint32_t bus_off_events = 0;
  std::uint32_t restarts = 0;              // CAN_ERR_RESTARTED
  std::uint32_t tx_timeouts = 0;           // CAN_ERR_TX_TIMEOUT
  std::uint32_t lost_arbitration = 0;      // CAN_ERR_LOSTARB
  std::uint32_t controller_problems = 0;   // CAN_ERR_CRTL
  std::uint32_t controller_rx_overflows = 0;
  std::uint32_t controller_tx_overflows = 0;
  std::uint32_t protocol_violations = 0;   // CAN_ERR_PROT
  std::uint32_t transceiver_problems = 0;  // CAN_ERR_TRX
  std::uint32_t no_ack = 0;                // CAN_ERR_ACK
  std::uint32_t bus_errors = 0;            // CAN_ERR_BUSERROR
  std::uint32_t warning_events = 0;        // transitions into error_warning
  std::uint32_t passive_events = 0;        // transitions into error_passive
  std::uint8_t tx_error_count = 0;         // last CAN_ERR_CNT report
  std::uint8_t rx_error_count = 0;
};

class CanErrorState {
 public:
  // One error frame: its class bits (can_id & CAN_ERR_MASK) and payload (bytes past len read as
  // 0). Returns true when the bus state changed.
  bool apply(std::uint32_t error_class, const std::uint8_t* data, std::size_t len);

  BusState state() const { return state_; }
  const CanErrorCounters& counters() const { return counters_; }

 private:
  BusState state_ = BusState::error_active;
  CanErrorCounters counters_{};
};

}  // namespace rths::hal
