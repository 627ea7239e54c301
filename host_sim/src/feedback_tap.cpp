#include "feedback_tap.hpp"

namespace rths::sim {

FeedbackTap::FeedbackTap(hal::CanPort& port, const protocol::Config& config)
    : port_(port), cfg_(config), displacement_m_(Eigen::VectorXd::Zero(config.actuator_count)),
      force_N_(Eigen::VectorXd::Zero(config.actuator_count)) {}

hal::CanStatus FeedbackTap::receive(hal::ReceivedFrame& out) {
  const hal::CanStatus s = port_.receive(out);
  if (s != hal::CanStatus::ok || out.frame.id != protocol::feedback_id(cfg_)) return s;
  protocol::Feedback fb;
  if (protocol::decode_feedback(out.frame, cfg_, fb) != protocol::DecodeResult::ok) return s;
  for (int j = 0; j < cfg_.actuator_count; ++j) {
    const auto i = static_cast<std::size_t>(j);
    force_N_(j) = fb.force_n[i];
    if (fb.displacement_mask & (1u << j)) displacement_m_(j) = fb.displacement_m[i];
  }
  return s;
}

}  // namespace rths::sim
