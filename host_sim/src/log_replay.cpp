#include "log_replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <optional>

#include "candump_log.hpp"
#include "candump_sidecar.hpp"
#include "controller_record.hpp"
#include "controller_refusal.hpp"
#include "model_file.hpp"
#include "paper_emulator.hpp"
#include "rths/control/ground_source.hpp"
#include "rths/hal/logged_frame.hpp"

namespace rths::sim {
namespace {

// A record of up to 17 minutes at 2048 Hz (16 MiB): the replay preloads what rths-controller
// preloads or streams (the streamed values are the preloaded ones, GroundMotionBuffer::at).
constexpr int kReplayRecordCapacity = 1 << 21;

// The CAN port of the replay: receive() gives the frames the controller read in this tick,
// send() keeps the command it sent.
class ReplayPort final : public hal::CanPort {
 public:
  explicit ReplayPort(std::uint32_t command_id) : command_id_(command_id) {}
  void queue(const hal::ReceivedFrame& f) { pending_.push_back(f); }
  hal::CanStatus send(const hal::CanFrame& frame) override {
    ++counters_.sent;
    if (frame.id == command_id_) command_ = frame, sent_command_ = true;
    return hal::CanStatus::ok;
  }
  hal::CanStatus receive(hal::ReceivedFrame& out) override {
    if (pending_.empty()) return hal::CanStatus::would_block;
    out = pending_.front();
    pending_.pop_front();
    ++counters_.received;
    return hal::CanStatus::ok;
  }
  const hal::CanCounters& counters() const override { return counters_; }
  // The command of the last tick, once (false: the tick sent none).
  bool take_command(hal::CanFrame& out) {
    if (!sent_command_) return false;
    out = command_;
    sent_command_ = false;
    return true;
  }

 private:
  std::uint32_t command_id_;
  std::deque<hal::ReceivedFrame> pending_;
  hal::CanFrame command_{};
  bool sent_command_ = false;
  hal::CanCounters counters_{};
};

// The controller's reason for a protocol trip code (the inverse of control::to_protocol).
control::TripReason from_protocol(protocol::TripReason r) {
  for (int i = 0; i <= static_cast<int>(control::TripReason::frozen_sensor); ++i) {
    const auto c = static_cast<control::TripReason>(i);
    if (control::to_protocol(c) == r) return c;
  }
  return control::TripReason::deadline_overrun;
}

std::string number(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

template <int N>
LogReplay replay(const std::string& path, const ControllerSettings& s, const CandumpSidecar& sidecar) {
  constexpr int R = 1;
  const protocol::Config& pc = sidecar.protocol;
  ReplayPort port(protocol::command_id(pc));
  auto node = std::make_unique<control::ControllerNode<N, R, double>>(port, pc, s.dt);
  auto& ctl = node->controller();
  const auto cs = ctl.configure(s.model.stories.data(), s.model.stories.size(), s.dt, s.model.integration.lambda, s.controller);
  if (cs != control::ConfigureStatus::ok) throw std::invalid_argument(describe_configure_failure(ctl, cs));
  const limit::LimitArtifact* lim = s.limit ? &*s.limit : nullptr;
  if (const control::ArmStatus as = ctl.arm(lim); as != control::ArmStatus::ok)
    throw std::invalid_argument(describe_arm_failure(ctl, as, lim, s.dt));

  const std::vector<double> samples = run_samples(s);
  if (samples.size() > static_cast<std::size_t>(kReplayRecordCapacity))
    throw std::invalid_argument("the record has more than " + std::to_string(kReplayRecordCapacity) + " samples: longer than a replay takes");
  auto record = std::make_unique<control::GroundMotionBuffer<kReplayRecordCapacity>>();
  if (!record->load(samples.data(), static_cast<int>(samples.size()), s.ground.dt_s))
    throw std::invalid_argument("the ground motion has a bad sample or step");
  control::PreloadedGround<kReplayRecordCapacity> ground(*record);

  const double record_s = samples.size() > 1 ? static_cast<double>(samples.size() - 1) * s.ground.dt_s : 0.0;
  const auto expected = static_cast<std::size_t>(std::lround((record_s + s.controller.ramp_time_s) / s.dt)) + 64;
  ControllerRecorder recorder(s.model.stories, R, expected, s.dt);
  LogReplay out;
  std::optional<protocol::TripReason> logged_reason;  // the last trip reason the controller's status frames gave
  std::optional<double> logged_trip_time;
  bool recording = false, stopped = false;
  const double lsb = pc.scaling.displacement_lsb_m;
  const std::uint32_t status_id = protocol::ids::kStatusBase + protocol::kControllerNodeId + pc.id_offset;

  const CandumpLogTotals totals = scan_candump_log(path, CandumpOrder::any, [&](const CandumpLogEntry& e) {
    const hal::LoggedFrame& f = e.line.frame;
    const std::string at = path + ":" + std::to_string(e.line_no) + ": ";
    if (!e.line.has_direction)
      throw LogReplayError(at + "a frame without R/T: the replay needs the controller's own log (rths-controller --log), "
                                "which says what it sent and what it read");
    if (stopped) return;
    const bool data = (f.flags & (hal::kLogExtended | hal::kLogError | hal::kLogRemote)) == 0;
    if (f.direction == hal::Direction::rx) {
      if (!data) return;  // the port passes on data frames only
      hal::ReceivedFrame r;
      r.frame = f.frame;
      r.timestamp_ns = f.timestamp_ns;
      port.queue(r);
      ++out.feedback_frames;
      return;
    }
    if (!data) return;
    if (f.frame.id == status_id) {
      protocol::ControllerStatus st;
      if (protocol::decode_controller_status(f.frame, pc.id_offset, st) == protocol::DecodeResult::ok &&
          st.state == protocol::ControllerState::tripped)
        logged_reason = st.trip_reason;
      return;
    }
    if (f.frame.id != protocol::command_id(pc)) return;  // heartbeats
    protocol::Command logged;
    if (const auto d = protocol::decode_command(f.frame, pc, logged); d != protocol::DecodeResult::ok)
      throw LogReplayError(at + "the controller's command frame does not decode (" + protocol::describe(d) + ")");
    // The controller was started after the tick before this one (rths-controller: once the node
    // had answered; rths-sim: before the first tick).
    if (ctl.state() == control::State::armed && logged.controller_state == protocol::ControllerState::running) ctl.start();
    const double t = ctl.time_s();
    const control::TickOutput<R> o = node->tick(ground, 0.0);
    hal::CanFrame sent;
    if (!port.take_command(sent)) throw LogReplayError(at + "the replayed controller sent no command in this tick");
    protocol::Command replayed;
    protocol::decode_command(sent, pc, replayed);
    ++out.commands;
    const double diff = std::abs(replayed.displacement_m[0] - logged.displacement_m[0]);
    const bool same_state = replayed.controller_state == logged.controller_state;
    if (!same_state && logged.controller_state == protocol::ControllerState::tripped &&
        replayed.controller_state == protocol::ControllerState::running) {
      // A trip of the rig the frames do not show: the record ends here, with the logged reason.
      stopped = out.ended_by_logged_trip = true;
      logged_trip_time = t;
      return;
    }
    if (!same_state || diff > lsb * (1.0 + 1e-9)) {
      throw LogReplayError(
          at + "the replay disagrees with the log at run time " + number(t) + " s (command " + std::to_string(out.commands) +
          "): it sends " + number(replayed.displacement_m[0]) + " m in state " +
          control::to_string(static_cast<control::State>(replayed.controller_state)) + ", the log " + number(logged.displacement_m[0]) +
          " m in state " + control::to_string(static_cast<control::State>(logged.controller_state)) +
          ": the controller ran with other settings than these (--excitation, --scale-g, --dt, --duration-s, --limit, "
          "--interlock, --compensation, --actuator, the envelope and rate options, or another model)");
    }
    if (std::equal(sent.data.begin(), sent.data.begin() + sent.len, f.frame.data.begin()) && sent.len == f.frame.len) ++out.exact;
    else ++out.within_lsb;
    out.max_difference_m = std::max(out.max_difference_m, diff);
    if (o.state == control::State::running) recording = true;
    if (recording) {
      Eigen::Matrix<double, R, 1> c;
      c(0) = logged.displacement_m[0];
      recorder.record(*node, c);
    }
  });
  // A log its sidecar says was closed with more frames was cut: what is missing is not known.
  if (sidecar.complete && totals.frames != sidecar.frames_written)
    throw LogReplayError(path + ": " + std::to_string(totals.frames) + " frames, but " + candump_sidecar_path(path) + " says " +
                         std::to_string(sidecar.frames_written) + " were written: the log was cut or edited");
  if (out.commands == 0) throw LogReplayError(path + ": no command frame of the controller in the log");
  if (recorder.samples() < 4) throw LogReplayError(path + ": the controller never ran (fewer than 4 RUNNING ticks in the log)");

  out.run = std::move(recorder.run());
  if (out.ended_by_logged_trip) {
    out.run.trip_time_s = logged_trip_time;
    out.run.trip_reason = control::to_string(from_protocol(logged_reason.value_or(protocol::TripReason::internal)));
  } else if (ctl.state() == control::State::tripped) {
    out.run.trip_time_s = ctl.trip_time_s();
    out.run.trip_reason = control::to_string(ctl.trip_reason());
  }
  set_controller_reference(out.run, s);
  return out;
}

}  // namespace

void set_controller_reference(RunRecord& run, const ControllerSettings& settings) {
  GroundMotion cut = settings.ground;
  cut.accel_mps2 = run_samples(settings);
  set_reference(run, no_delay_reference(settings.model, cut, settings.dt).displacement_m);
}

LogReplay replay_controller_log(const std::string& path, const ControllerSettings& settings) {
  const std::optional<CandumpSidecar> sidecar = read_candump_sidecar(path);
  const std::string side = candump_sidecar_path(path);
  if (!sidecar)
    throw LogReplayError(path + ": no sidecar " + side + ": the replay needs the protocol settings and the model the controller ran with");
  if (sidecar->tool == "rths-actuator")
    throw LogReplayError(path + ": the actuator node's log (" + side + " says rths-actuator wrote it): the replay needs the "
                         "controller's, which says what the controller read and sent (rths-controller --log)");
  const std::string sha = analysis::model_sha256_hex(settings.model);
  if (sidecar->model_sha256 != sha)
    throw LogReplayError(side + ": the log is of model " + (sidecar->model_sha256.empty() ? "(none)" : sidecar->model_sha256.substr(0, 12)) +
                         "..., not of this one (" + sha.substr(0, 12) + "...): give the model the controller ran");
  if (sidecar->protocol.actuator_count != 1)
    throw LogReplayError(side + ": a log of " + std::to_string(sidecar->protocol.actuator_count) +
                         " actuators: the replay runs rths-controller's loop, one actuator");
  int n = 0;
  for (const auto& st : settings.model.stories) n += st.mass_from == model::Substructure::numerical;
  switch (n) {
    case 1: return replay<1>(path, settings, *sidecar);
    case 2: return replay<2>(path, settings, *sidecar);
    case 3: return replay<3>(path, settings, *sidecar);
    default:
      throw std::invalid_argument("the replay runs rths-controller's sizes, 1-3 numerical floors and one actuator (this model: " +
                                  std::to_string(n) + ")");
  }
}

}  // namespace rths::sim
