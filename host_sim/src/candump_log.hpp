#pragma once
// A whole candump -L log read into memory (rths-log, the tests, the fuzz target): every frame line
// with its line number, and the drop counts the log's comment lines record. Host code: vectors and
// exceptions; the line parser itself is hal/candump_format.hpp.

#include <cstddef>
#include <cstdint>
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

struct CandumpLog {
  std::vector<CandumpLogEntry> frames;
  std::uint64_t queue_drops = 0;   // "# rths: log queue full" lines: frames the logger could not queue
  std::uint64_t socket_drops = 0;  // DROPCOUNT lines: frames the kernel dropped on the socket
};

// The first malformed line: what() is "SOURCE:LINE:COLUMN: reason" (1-based line and column).
class CandumpLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses a log's text; `source` names it in the error. Lines end in "\n" or "\r\n"; a last line
// without a line end counts. Cost: O(size of text).
CandumpLog parse_candump_log(std::string_view text, const std::string& source);

// Reads and parses the file at `path`; CandumpLogError ("PATH: cannot open ...") when it cannot.
CandumpLog read_candump_log(const std::string& path);

}  // namespace rths::sim
