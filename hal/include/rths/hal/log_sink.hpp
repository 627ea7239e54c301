#pragma once
// Where logged CAN frames go: record() hands one frame over and returns at once, whatever the
// state of the file, disk or network behind the sink. It is called from the control thread (by a
// CanPort backend or by the application), so it must never block, allocate, lock or throw; the
// slow work (formatting, writing) belongs on another thread.
//
// A sink that cannot take a frame says so and counts it: the log then documents its own gaps
// (CandumpLogWriter writes the count into the file). The producer decides what a full or failed
// log means for the test; the controller keeps running either way.
//
// Backends: CandumpLogWriter (hal/linux: candump -L file, SPSC queue + writer thread).
// One producer thread per sink unless the backend says otherwise.

#include <cstdint>

#include "rths/hal/logged_frame.hpp"

namespace rths::hal {

enum class LogStatus : std::uint8_t {
  ok,          // queued; it will be written
  queue_full,  // not queued: the sink is behind; counted, and the count is written to the log
  closed,      // the sink is not open (or already shut down); counted
  failed,      // the sink's output has failed (e.g. a write error); frames are no longer written
};

class LogSink {
 public:
  LogSink() = default;
  LogSink(const LogSink&) = delete;
  LogSink& operator=(const LogSink&) = delete;
  virtual ~LogSink() = default;

  // Non-blocking, wait-free for the producer; O(1) copy of the frame.
  virtual LogStatus record(const LoggedFrame& frame) = 0;
  // Frames lost before they could be read (a CanPort's receive_dropped grew by `dropped`, to
  // `total`), so the log shows where it has a gap it could not see. Same rules as record().
  // Default: ignored.
  virtual LogStatus note_receive_dropped(std::uint32_t dropped, std::uint32_t total) {
    static_cast<void>(dropped);
    static_cast<void>(total);
    return LogStatus::ok;
  }
};

constexpr const char* to_string(LogStatus s) {
  switch (s) {
    case LogStatus::ok: return "ok";
    case LogStatus::queue_full: return "log queue full";
    case LogStatus::closed: return "log closed";
    case LogStatus::failed: return "log output failed";
  }
  return "unknown";
}

}  // namespace rths::hal
