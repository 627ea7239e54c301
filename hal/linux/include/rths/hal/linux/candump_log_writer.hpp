#pragma once
// A LogSink that writes a candump -L log file (see candump_format.hpp) from a writer thread.
//
//   control thread                                writer thread (SCHED_OTHER)
//   record(frame) --> SPSC queue (fixed capacity) --> format --> 64 KiB buffer --> write(2)
//
// record() copies the frame into a lock-free single-producer queue: wait-free, no allocation, no
// lock, no system call (a few relaxed loads and one release store). The writer thread drains the
// queue whenever it is non-empty (it polls every poll_interval_us when idle) and writes whole lines
// with write(2).
//
// A full queue never blocks the producer: the frame is not logged, record() returns queue_full,
// dropped() counts it, and the log says so in place. The count of frames missing at a point is
// written as a comment line just before the first frame recorded after them:
//
//   # rths: log queue full: 12 CAN frames not logged here (total 40)
//
// Lines not starting with '(' are comments to can-utils: canplayer skips them ("read next
// non-comment frame"), log2asc skips them ("check for a comment line"), and candump itself writes
// its socket-drop lines ("DROPCOUNT: ...") the same way, so the file stays loadable by all three.
// Frames dropped at the very end (after the last frame recorded) are written by flush() / close().
// Receive drops a SocketCanPort reports (note_receive_dropped) are written as candump's own
// "DROPCOUNT: dropped N CAN frames on '<iface>' socket (total drops T)" line, in order (a full
// queue delays that line to the next entry queued, never loses it).
// With header_comment, the first line is a comment naming the interface and the opening time.
// can-utils' log2long does not skip comment lines: it reads a file only while it has none (no
// header, no drops), as it would a candump file with DROPCOUNT lines.
//
// Lines carry the direction (" R" / " T", as `candump -L -x`) unless with_direction is false.
// Timestamps are written in microseconds (canplayer reads 6 decimals only).
//
// Write errors (disk full, I/O error) are never silent: the writer stops writing, failed() turns
// true, last_error() says what failed, every later record() returns LogStatus::failed, and
// frames_lost() counts what was recorded but never reached the file.
//
// Threads: one producer calls record() / note_receive_dropped(); flush() may be called from any
// thread (it blocks up to its timeout, so call it on a trip or at exit, not every tick); open(),
// close() and the destructor are not concurrent with record(). Memory: allocated once in open()
// (queue_capacity * 104 bytes + 64 KiB); nothing afterwards.

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "rths/hal/candump_format.hpp"
#include "rths/hal/log_sink.hpp"
#include "rths/hal/spsc_queue.hpp"

namespace rths::hal {

struct CandumpLogWriterOptions {
  std::size_t queue_capacity = 8192;      // frames (>= 1); at 2 kHz x 3 frames, 1.3 s of backlog
  bool with_direction = true;             // " R" / " T" after each frame
  bool header_comment = false;            // "# rths candump log: ..." as the first line (log2long,
                                          // unlike canplayer and log2asc, stops at comment lines)
  std::uint32_t poll_interval_us = 2000;  // writer thread's idle sleep (>= 1)
  bool sync_on_flush = true;              // fdatasync(2) in flush() and close()
};

enum class LogOpenStatus : std::uint8_t {
  ok,
  already_open,
  invalid_interface,  // not a valid name for a log line (1..15 characters, no spaces)
  invalid_options,    // queue_capacity or poll_interval_us of 0
  file_error,         // open(2) or the header write failed; last_error() has the path and errno text
  thread_error,       // the writer thread could not be started
};

enum class LogFlushStatus : std::uint8_t {
  ok,         // everything recorded before the call is in the file (and synced, if configured)
  timed_out,  // the writer did not get there within the timeout; it keeps going
  failed,     // the output has failed (see last_error())
  closed,     // not open
};

class CandumpLogWriter : public LogSink {
 public:
  CandumpLogWriter();
  ~CandumpLogWriter() override;  // close()

  // Creates (truncates) `path`, writes the header, starts the writer thread. All allocation of the
  // writer happens here.
  LogOpenStatus open(const char* path, const char* interface_name,
                     const CandumpLogWriterOptions& options = CandumpLogWriterOptions{});

  LogStatus record(const LoggedFrame& frame) override;
  LogStatus note_receive_dropped(std::uint32_t dropped, std::uint32_t total) override;

  // Waits until everything recorded before the call has been written (and synced), the pending
  // drop count included. Blocks the caller, never the producer.
  LogFlushStatus flush(std::uint32_t timeout_ms = 5000);
  // Drains the queue, writes the final drop count, syncs and closes the file; joins the thread.
  // Precondition: no record() running concurrently.
  void close();

  bool is_open() const { return open_.load(std::memory_order_acquire); }
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  // The first write / open error, or "" (stable once failed() is true).
  const char* last_error() const { return error_.data(); }

  std::uint64_t recorded() const { return recorded_.load(std::memory_order_relaxed); }  // queued
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }    // queue full
  std::uint64_t rejected() const { return rejected_.load(std::memory_order_relaxed); }  // closed / failed
  std::uint64_t written() const { return written_.load(std::memory_order_relaxed); }    // in the file
  std::uint64_t frames_lost() const { return lost_.load(std::memory_order_relaxed); }   // write errors
  std::uint64_t invalid_frames() const { return invalid_.load(std::memory_order_relaxed); }

 private:
  enum class Kind : std::uint8_t { frame, socket_drop };
  struct Entry {
    LoggedFrame frame{};
    std::uint32_t dropped_before = 0;  // queue-full drops just before this entry
    std::uint32_t socket_dropped = 0;
    std::uint32_t socket_total = 0;
    Kind kind = Kind::frame;
  };

  LogStatus push(Entry& e, bool is_frame);
  void run();
  bool drain();                        // writer thread: true if anything was popped
  void emit(const char* text, std::size_t n, std::uint64_t frames);
  void write_out();
  void write_drop_comment(std::uint64_t n);
  void write_socket_drop_line(std::uint32_t n, std::uint32_t total);
  void fail(const char* what, int err);

  std::unique_ptr<Entry[]> storage_;
  std::unique_ptr<SpscQueue<Entry>> queue_;
  std::unique_ptr<char[]> buffer_;
  std::unique_ptr<char[]> path_;
  std::size_t buffer_used_ = 0;
  std::uint64_t buffer_frames_ = 0;   // frames in buffer_ not yet written
  std::uint64_t drops_written_ = 0;   // running total in the drop comments
  static constexpr std::size_t kBufferBytes = 64 * 1024;

  int file_ = -1;
  CandumpLogWriterOptions options_{};
  std::array<char, kInterfaceNameMax + 1> interface_{};
  std::array<char, 512> error_{};

  std::thread thread_;
  std::mutex mutex_;               // flush / close handshake and the writer's idle wait; never record()
  std::condition_variable wake_;   // writer: work or stop requested
  std::condition_variable flushed_;
  std::uint64_t flush_requested_ = 0;  // guarded by mutex_
  std::uint64_t flush_done_ = 0;       // guarded by mutex_
  bool stop_ = false;                  // guarded by mutex_

  std::atomic<bool> open_{false};
  std::atomic<bool> failed_{false};
  std::atomic<std::uint32_t> pending_drops_{0};         // queue-full drops not yet attached to an entry
  std::atomic<std::uint32_t> pending_socket_drops_{0};  // receive drops reported, not yet written
  std::atomic<std::uint32_t> socket_total_{0};          // the port's running total, as last reported
  std::atomic<std::uint64_t> recorded_{0}, dropped_{0}, rejected_{0}, written_{0}, lost_{0}, invalid_{0};
};

}  // namespace rths::hal
