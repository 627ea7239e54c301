#pragma once
// A CAN port placed between the controller and its bus that reads the feedback frames on their
// way to the controller: the measured displacements and forces as they reached it, quantised by
// the protocol, for the bus mode's record (bus_loop.hpp). Everything else is the wrapped port's:
// sending, counters, bus state.
//
// It keeps, per actuator, the value of the newest feedback frame that decoded (a multiplexed
// classic layout carries some displacements only every few ticks: the last one carried). That
// is what ControllerNode feeds the controller, except for a frame whose counter repeats the
// previous one, which ControllerNode ignores and this tap does not look at counters for: the
// two differ only under a sender whose counter froze while its values moved.
// Cost: one feedback decode (a CRC pass over the frame) per feedback frame received; no heap
// after construction.

#include <Eigen/Dense>

#include "rths/hal/can_port.hpp"
#include "rths/protocol/messages.hpp"

namespace rths::sim {

class FeedbackTap final : public hal::CanPort {
 public:
  // Preconditions: protocol::is_valid(config); `port` outlives the tap.
  FeedbackTap(hal::CanPort& port, const protocol::Config& config);

  hal::CanStatus send(const hal::CanFrame& frame) override { return port_.send(frame); }
  hal::CanStatus receive(hal::ReceivedFrame& out) override;
  const hal::CanCounters& counters() const override { return port_.counters(); }
  hal::BusState bus_state() const override { return port_.bus_state(); }

  // Newest values received, one per actuator (0 before the first frame).
  const Eigen::VectorXd& displacement_m() const { return displacement_m_; }
  const Eigen::VectorXd& force_N() const { return force_N_; }

 private:
  hal::CanPort& port_;
  protocol::Config cfg_;
  Eigen::VectorXd displacement_m_, force_N_;
};

}  // namespace rths::sim
