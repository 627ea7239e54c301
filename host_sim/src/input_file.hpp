#pragma once
// Input files read as a stream (logs, ground-motion records): one line at a time through a fixed
// buffer, so memory does not grow with the file, and only regular files, so a FIFO cannot block
// and /dev/zero cannot run forever. Host code: throws InputFileError.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rths::sim {

// what() is the reason alone ("not a regular file (a FIFO)", "cannot open file: No such file or
// directory"): each reader prefixes the path in its own error form.
class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Lines of a regular file. A line ends in '\n' (kept out of the view; a '\r' before it stays, for
// the parser to judge); a last line without a line end counts. Non-copyable: owns the descriptor.
class LineReader {
 public:
  // Refuses anything but a regular file, checked on the opened descriptor; the file is opened
  // with O_NONBLOCK so that a FIFO put in its place cannot block the open.
  // max_line: a longer line is returned cut to max_line + 1 characters with too_long set, and
  // reading stops there (the caller refuses the file at that line).
  LineReader(const std::string& path, std::size_t max_line);
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;
  ~LineReader();

  // The next line, valid until the next call; false at the end of the file (and after a line
  // that was too long). Throws InputFileError on a read error. Cost: O(length of the line).
  bool next(std::string_view& line, bool& too_long);
  std::uint64_t line_number() const { return line_no_; }  // of the line next() returned, 1-based

 private:
  bool fill();  // false at the end of the file

  int fd_ = -1;
  std::size_t max_line_;
  std::string buf_;  // fixed size, allocated once
  std::size_t begin_ = 0, end_ = 0;
  bool eof_ = false;
  bool stopped_ = false;
  std::uint64_t line_no_ = 0;
};

}  // namespace rths::sim
