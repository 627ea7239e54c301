#include "input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace rths::analysis {
namespace {

// Why st is not a file we read, or "" when it is a regular file.
std::string not_regular(const struct stat& st) {
  if (S_ISREG(st.st_mode)) return {};
  if (S_ISDIR(st.st_mode)) return "it is a directory, not a regular file";
  if (S_ISFIFO(st.st_mode)) return "it is a FIFO (named pipe), not a regular file";
  if (S_ISCHR(st.st_mode)) return "it is a character device, not a regular file";
  if (S_ISBLK(st.st_mode)) return "it is a block device, not a regular file";
  if (S_ISSOCK(st.st_mode)) return "it is a socket, not a regular file";
  return "it is not a regular file";
}

// size: "20000000 bytes", or "more than N bytes" for a file that grew while it was read.
std::string too_large(const std::string& size, std::size_t max_bytes) {
  return "it is " + size + ", over the limit of " + std::to_string(max_bytes) + " bytes";
}

// An open descriptor of the regular file at path. The type is checked with stat(2) before the
// open, so a FIFO never blocks; O_NONBLOCK covers a FIFO put in its place since, and the open
// descriptor is checked again.
int open_regular_file(const std::string& path, const std::string& kind, std::size_t max_bytes) {
  const std::string cannot_read = "cannot read " + kind + ": ";
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) throw InputFileError("cannot open " + kind + ": " + std::strerror(errno));
  if (std::string why = not_regular(st); !why.empty()) throw InputFileError(cannot_read + why);
  if (static_cast<std::size_t>(st.st_size) > max_bytes)
    throw InputFileError(cannot_read + too_large(std::to_string(st.st_size) + " bytes", max_bytes));
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw InputFileError("cannot open " + kind + ": " + std::strerror(errno));
  std::string why;
  if (::fstat(fd, &st) != 0) why = std::strerror(errno);
  else why = not_regular(st);
  if (!why.empty()) {
    ::close(fd);
    throw InputFileError(cannot_read + why);
  }
  return fd;
}

constexpr std::size_t kLineBufferBytes = std::size_t{1} << 16;

}  // namespace

std::string read_small_file(const std::string& path, const std::string& kind, std::size_t max_bytes) {
  const std::string cannot_read = "cannot read " + kind + ": ";
  const int fd = open_regular_file(path, kind, max_bytes);
  std::string text;
  const auto fail = [&](const std::string& why) {
    ::close(fd);
    throw InputFileError(cannot_read + why);
  };
  // Read to the cap and one byte more: a file that grew since the stat is refused, not cut.
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(std::strerror(errno));
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > max_bytes) fail(too_large("more than " + std::to_string(max_bytes) + " bytes", max_bytes));
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

LineReader::LineReader(const std::string& path, const std::string& kind, std::size_t max_line)
    : fd_(open_regular_file(path, kind, static_cast<std::size_t>(-1))), kind_(kind), max_line_(max_line) {
  // A whole line, cut, must fit beside a partial one already buffered.
  buf_.resize(kLineBufferBytes > 2 * (max_line + 2) ? kLineBufferBytes : 2 * (max_line + 2));
}

LineReader::~LineReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool LineReader::fill() {
  if (eof_) return false;
  if (begin_ > 0) {  // move the partial line to the front
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  for (;;) {
    const ssize_t n = ::read(fd_, buf_.data() + end_, buf_.size() - end_);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputFileError("cannot read " + kind_ + ": " + std::strerror(errno));
    if (n == 0) eof_ = true;
    end_ += static_cast<std::size_t>(n);
    return n > 0;
  }
}

bool LineReader::next(std::string_view& line, bool& too_long) {
  too_long = false;
  if (stopped_) return false;
  std::size_t scanned = 0;  // characters of the current line already searched for '\n'
  for (;;) {
    const char* start = buf_.data() + begin_;
    const std::size_t have = end_ - begin_;
    const void* nl = std::memchr(start + scanned, '\n', have - scanned);
    if (nl != nullptr) {
      const auto length = static_cast<std::size_t>(static_cast<const char*>(nl) - start);
      line = std::string_view(start, length);
      begin_ += length + 1;
      ++line_no_;
      return true;
    }
    if (have > max_line_) {
      // Enough to name the fault; the caller stops at it, so the rest is never read.
      line = std::string_view(start, max_line_ + 1);
      too_long = true;
      stopped_ = true;
      ++line_no_;
      return true;
    }
    scanned = have;
    if (!fill()) {
      if (have == 0) return false;
      line = std::string_view(buf_.data() + begin_, have);
      begin_ = end_;
      ++line_no_;
      return true;
    }
  }
}

}  // namespace rths::analysis
