#pragma once
// A controller's CAN log played back through the controller (SITL on a log): the firmware's
// ControllerNode, configured and armed as the run was, is given the frames the controller read,
// tick by tick in the order it read them, and must send the commands the log says it sent. Then
// everything the bus does not carry is known as the controller knew it: the target x_t, the
// numerical floors, the delay estimates and the energy indicator. rths-log evaluate uses it.
//
// The log is the controller's own (rths-controller --log, rths-sim's bus log): the port logs a
// received frame when the controller reads it and a command when it is sent, so the frames
// between two commands are what one tick drained. Its sidecar gives the protocol settings and
// the model's hash; both must be there and agree.
//
// Verified, tick by tick: the command the replay sends equals the logged one, byte for byte or
// within one displacement LSB (and in state); the first that differs stops the replay with
// LogReplayError naming the tick, both values and the settings to check. A trip the log shows
// and the replay does not reproduce (an operator stop, a deadline overrun, a bus-off: things of
// the rig, not of the frames) ends the record at that tick, with the logged reason.

#include <cstdint>
#include <stdexcept>
#include <string>

#include "controller_options.hpp"
#include "rths/protocol/messages.hpp"
#include "run_evaluation.hpp"

namespace rths::sim {

class LogReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LogReplay {
  RunRecord run;                     // from the first RUNNING tick to the log's last command
  std::uint64_t commands = 0;        // command frames replayed (the whole log)
  std::uint64_t exact = 0;           // ... equal byte for byte
  std::uint64_t within_lsb = 0;      // ... equal in state, displacements within one LSB
  double max_difference_m = 0.0;     // the largest displacement difference
  std::uint64_t feedback_frames = 0; // frames given to the controller
  bool ended_by_logged_trip = false; // a trip the replay does not reproduce ended the record
};

// The reference of a controller's run (no_delay_reference) on the record as the run used it
// (run_samples: cut to --duration-s), into run.reference_m.
void set_controller_reference(RunRecord& run, const ControllerSettings& settings);

// Throws LogReplayError (what(): "LOG: problem" or "LOG:LINE: problem"), CandumpLogError for a
// malformed line, std::invalid_argument for settings the controller refuses. Sizes: 1-3
// numerical floors with one actuator (rths-controller's). Cost: one controller tick per logged
// command and the reference run; memory O(ticks x (floors + 8)).
LogReplay replay_controller_log(const std::string& path, const ControllerSettings& settings);

}  // namespace rths::sim
