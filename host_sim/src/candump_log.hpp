#pragma once
// candump -L logs on the host (rths-log, the tests, the fuzz target): the rules for a whole log on
// top of the line parser hal/candump_format.hpp, and a reader that streams a file one line at a
// time, in memory that does not grow with its length. Host code: exceptions and std::function.
//
// A log's lines are frames, blank lines, and comments. A comment is a line whose first character
// is '#' (rths writes "# rths: ..." lines: the header, the log queue's drop records) or candump's
// own "DROPCOUNT: dropped ..." line. Anything else is refused with its position, a frame line
// indented by spaces included: canplayer would skip such a line silently, and its frame with it.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rths/hal/candump_format.hpp"

namespace rths::sim {

struct CandumpLogEntry {
  hal::CandumpLine line;  // kind == frame
  std::size_t line_no;    // 1-based
};

struct CandumpLogTotals {
  std::uint64_t frames = 0;
  std::uint64_t queue_drops = 0;   // "# rths: log queue full" lines: frames the logger could not queue
  std::uint64_t socket_drops = 0;  // DROPCOUNT lines: frames the kernel dropped on the socket
};

// A whole log in memory (the tests and the fuzz target; rths-log streams).
struct CandumpLog : CandumpLogTotals {
  std::vector<CandumpLogEntry> frames;
};

// The first bad line: what() is "SOURCE:LINE:COLUMN: reason" (1-based line and column), or
// "SOURCE: reason" when the file cannot be read at all.
class CandumpLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class CandumpOrder : std::uint8_t {
  any,        // decode, summary: frames as logged (candump's wall clock may step back)
  monotonic,  // replay: a frame earlier than the one before it is refused
};

// The rules for one log, line after line (the file reader and parse_candump_log share them).
class CandumpLogParser {
 public:
  CandumpLogParser(std::string source, CandumpOrder order) : source_(std::move(source)), order_(order) {}

  // Judges one line (without its '\n'); true when it is a frame, then in `out`. Throws
  // CandumpLogError for a line that is neither a frame, a blank line nor a comment, a malformed
  // frame, and (monotonic) a frame earlier than the previous one. Cost: O(length of the line).
  bool parse(std::string_view text, std::size_t line_no, CandumpLogEntry& out);
  // Throws CandumpLogError "SOURCE:LINE:COLUMN: reason".
  [[noreturn]] void fail(std::size_t line_no, std::size_t column, const std::string& reason) const;
  const CandumpLogTotals& totals() const { return totals_; }

 private:
  std::string source_;
  CandumpOrder order_;
  CandumpLogTotals totals_;
  std::uint64_t last_ns_ = 0;
  std::size_t last_line_ = 0;  // 0: no frame yet
};

// Parses a log's text; `source` names it in the errors. Lines end in "\n" or "\r\n"; a last line
// without a line end counts. Cost: O(size of text); memory: every frame.
CandumpLog parse_candump_log(std::string_view text, const std::string& source, CandumpOrder order = CandumpOrder::any);

// Streams the file at `path`: on_frame for every frame, in the file's order, one line in memory at
// a time. Refuses anything but a regular file (a FIFO, /dev/zero) without blocking on it.
// CandumpLogError ("PATH: cannot open log: ...", "PATH: cannot read log: it is a FIFO (named pipe), not a
// regular file", or a bad line)
// stops the scan; what on_frame has done by then is the caller's to discard.
CandumpLogTotals scan_candump_log(const std::string& path, CandumpOrder order,
                                  const std::function<void(const CandumpLogEntry&)>& on_frame);

}  // namespace rths::sim
