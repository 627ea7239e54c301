#pragma once
// Reading a small input file whole (a model, a limit artifact): the one place that decides what
// may be read. Such files are a few kilobytes; anything that is not a regular file (a directory, a
// FIFO that would block the read, a device such as /dev/zero that never ends) or that is larger
// than the cap is refused before a byte of it is read into memory.

#include <cstddef>
#include <stdexcept>
#include <string>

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

}  // namespace rths::analysis
