#include "rths/hal/linux/can_error_state.hpp"

#include <linux/can/error.h>

namespace rths::hal {

bool CanErrorState::apply(std::uint32_t error_class, const std::uint8_t* data, std::size_t len) {
  std::uint8_t d[CAN_ERR_DLC] = {};
  for (std::size_t i = 0; i < len && i < CAN_ERR_DLC; ++i) d[i] = data[i];
  const BusState before = state_;
  ++counters_.error_frames;

  if (error_class & CAN_ERR_TX_TIMEOUT) ++counters_.tx_timeouts;
  if (error_class & CAN_ERR_LOSTARB) ++counters_.lost_arbitration;
  if (error_class & CAN_ERR_PROT) ++counters_.protocol_violations;
  if (error_class & CAN_ERR_TRX) ++counters_.transceiver_problems;
  if (error_class & CAN_ERR_ACK) ++counters_.no_ack;
  if (error_class & CAN_ERR_BUSERROR) ++counters_.bus_errors;
  if (error_class & CAN_ERR_CNT) {
    counters_.tx_error_count = d[6];
    counters_.rx_error_count = d[7];
  }

  BusState next = state_;
  if (error_class & CAN_ERR_RESTARTED) {
    ++counters_.restarts;
    next = BusState::error_active;
  }
  if (error_class & CAN_ERR_CRTL) {
    ++counters_.controller_problems;
    const std::uint8_t c = d[1];
    if (c & CAN_ERR_CRTL_RX_OVERFLOW) ++counters_.controller_rx_overflows;
    if (c & CAN_ERR_CRTL_TX_OVERFLOW) ++counters_.controller_tx_overflows;
    if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      next = BusState::error_passive;
    } else if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
      next = BusState::error_warning;
    } else if (c & CAN_ERR_CRTL_ACTIVE) {
      next = BusState::error_active;
    }
  }
  if (error_class & CAN_ERR_BUSOFF) next = BusState::bus_off;

  if (next != before) {
    if (next == BusState::bus_off) ++counters_.bus_off_events;
    if (next == BusState::error_passive) ++counters_.passive_events;
    if (next == BusState::error_warning) ++counters_.warning_events;
  }
  state_ = next;
  return next != before;
}

}  // namespace rths::hal
