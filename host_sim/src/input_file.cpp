#include "input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace rths::sim {

namespace {

constexpr std::size_t kBufferSize = 1 << 16;

const char* file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a plain file";
}

}  // namespace

LineReader::LineReader(const std::string& path, std::size_t max_line) : max_line_(max_line) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw InputFileError(std::string("cannot open file: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    const std::string kind = file_kind(st.st_mode);
    ::close(fd_);
    throw InputFileError("not a regular file (" + kind + ")");
  }
  // A whole line, cut, must fit beside a partial one already buffered.
  buf_.resize(kBufferSize > 2 * (max_line + 2) ? kBufferSize : 2 * (max_line + 2));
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
    if (n < 0) throw InputFileError(std::string("read error: ") + std::strerror(errno));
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

}  // namespace rths::sim
