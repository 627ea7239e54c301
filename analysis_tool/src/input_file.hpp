#pragma once
// The one place that decides what input file may be read, for every program:
//   - small files read whole (a model, a limit artifact): read_small_file, capped at 16 MiB;
//   - long files read as a stream (logs, ground-motion records): LineReader, one line at a time
//     through a fixed buffer, so memory does not grow with the file.
// Only regular files are read. A directory, a FIFO that would block the read, or a device such as
// /dev/zero that never ends is refused before a byte of it is read into memory.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rths::analysis {

inline constexpr std::size_t kMaxInputFileBytes = std::size_t{16} << 20;  // 16 MiB

// what() is the reason, in the words of the caller's `kind` ("cannot open model file: No such file
// or directory", "cannot read model file: it is a FIFO (named pipe), not a regular file"); the
// caller names the file in its own error type.
class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The contents of the regular file at path (symbolic links followed), at most max_bytes long.
// The file's type is checked with stat(2) before it is opened, so a FIFO never blocks; the open
// descriptor is checked again (the path may have changed in between). Throws InputFileError.
std::string read_small_file(const std::string& path, const std::string& kind,
                            std::size_t max_bytes = kMaxInputFileBytes);

// Lines of a regular file. A line ends in '\n' (kept out of the view; a '\r' before it stays, for
// the parser to judge); a last line without a line end counts. Non-copyable: owns the descriptor.
class LineReader {
 public:
  // Refuses anything but a regular file, as read_small_file does (what(): "cannot open <kind>: ...",
  // "cannot read <kind>: it is a FIFO (named pipe), not a regular file").
  // max_line: a longer line is returned cut to max_line + 1 characters with too_long set, and
  // reading stops there (the caller refuses the file at that line).
  LineReader(const std::string& path, const std::string& kind, std::size_t max_line);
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
  std::string kind_;
  std::size_t max_line_;
  std::string buf_;  // fixed size, allocated once
  std::size_t begin_ = 0, end_ = 0;
  bool eof_ = false;
  bool stopped_ = false;
  std::uint64_t line_no_ = 0;
};

}  // namespace rths::analysis
