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

}  // namespace

std::string read_small_file(const std::string& path, const std::string& kind, std::size_t max_bytes) {
  const std::string cannot_read = "cannot read " + kind + ": ";
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) throw InputFileError("cannot open " + kind + ": " + std::strerror(errno));
  if (std::string why = not_regular(st); !why.empty()) throw InputFileError(cannot_read + why);
  if (static_cast<std::size_t>(st.st_size) > max_bytes) throw InputFileError(cannot_read + too_large(std::to_string(st.st_size) + " bytes", max_bytes));

  // O_NONBLOCK: should a FIFO have taken the file's place since the stat, opening it returns at once.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw InputFileError("cannot open " + kind + ": " + std::strerror(errno));
  std::string text;
  const auto fail = [&](const std::string& why) {
    ::close(fd);
    throw InputFileError(cannot_read + why);
  };
  if (::fstat(fd, &st) != 0) fail(std::strerror(errno));
  if (std::string why = not_regular(st); !why.empty()) fail(why);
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

}  // namespace rths::analysis
